#include "segstereo/span_table.hpp"

#include <algorithm>
#include <string>

#include "segstereo/errors.hpp"

namespace segstereo {

void SpanTable::Check() const {
  if (offset.empty()) {
    if (!spans.empty() || !y0.empty() || !y1.empty())
      throw InvalidArgument("SpanTable: spans or rows without offsets");
    return;
  }
  const std::size_t n = offset.size() - 1;
  if (y0.size() != n || y1.size() != n)
    throw InvalidArgument("SpanTable: " + std::to_string(n) + " entries but " + std::to_string(y0.size()) + " y0 and " +
                          std::to_string(y1.size()) + " y1 values");
  if (offset.front() != 0) throw InvalidArgument("SpanTable: the first offset must be 0");
  for (std::size_t i = 0; i < n; ++i)
    if (offset[i + 1] < offset[i])
      throw InvalidArgument("SpanTable: offset " + std::to_string(i + 1) + " is below offset " + std::to_string(i));
  if (offset.back() != static_cast<std::int64_t>(spans.size()))
    throw InvalidArgument("SpanTable: the last offset is " + std::to_string(offset.back()) + ", the table holds " +
                          std::to_string(spans.size()) + " spans");
}

void AppendSpans(const Segment& s, SpanTable* t) {
  if (t->offset.empty()) t->offset.push_back(0);
  t->spans.insert(t->spans.end(), s.spans.begin(), s.spans.end());
  t->offset.push_back(static_cast<std::int64_t>(t->spans.size()));
  // Rows from the spans themselves (what the painter's band test needs).
  std::int32_t lo = 1, hi = 0;
  if (!s.spans.empty()) {
    lo = hi = s.spans.front().y;
    for (const Span& sp : s.spans) {
      lo = std::min(lo, sp.y);
      hi = std::max(hi, sp.y);
    }
  }
  t->y0.push_back(lo);
  t->y1.push_back(hi);
}

SpanTable MakeSpanTable(const std::vector<Segment>& segments) {
  SpanTable t;
  std::size_t total = 0;
  for (const Segment& s : segments) total += s.spans.size();
  t.spans.reserve(total);
  t.offset.reserve(segments.size() + 1);
  t.y0.reserve(segments.size());
  t.y1.reserve(segments.size());
  t.offset.push_back(0);
  for (const Segment& s : segments) AppendSpans(s, &t);
  return t;
}

}  // namespace segstereo
