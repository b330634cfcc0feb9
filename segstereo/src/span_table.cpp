#include "segstereo/span_table.hpp"

#include <algorithm>

namespace segstereo {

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
