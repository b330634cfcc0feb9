// Every segment's spans in one flat table: what painting and plane selection
// read of the left view's segments once they are grouped. A Segment costs
// about 190 bytes plus three heap blocks; the table costs 12 bytes per span
// and 16 per segment, and is read front to back instead of through 100k
// pointers (at 6 MP: ~4 MB instead of ~30 MB).
#pragma once

#include <cstdint>
#include <vector>

#include "segstereo/segment.hpp"

namespace segstereo {

struct SpanTable {
  std::vector<Span> spans;           // segment 0's spans, then segment 1's, ...
  std::vector<std::int64_t> offset;  // segment i's spans are [offset[i], offset[i + 1]); size() + 1 entries
  std::vector<std::int32_t> y0, y1;  // first and last row of segment i (no spans: y0 > y1)

  std::size_t size() const { return offset.empty() ? 0 : offset.size() - 1; }
  // Throws InvalidArgument unless the offsets start at 0, never decrease and
  // end at spans.size(), with one y0/y1 per entry (an empty table is fine).
  void Check() const;
  const Span* begin(std::size_t i) const { return spans.data() + offset[i]; }
  const Span* end(std::size_t i) const { return spans.data() + offset[i + 1]; }
};

// The table of `segments` (entry i: segments[i], its spans in their order).
SpanTable MakeSpanTable(const std::vector<Segment>& segments);

// Appends one segment as the next entry (a view segmented as a stream).
void AppendSpans(const Segment& segment, SpanTable* table);

}  // namespace segstereo
