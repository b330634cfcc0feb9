// Groups of segments: every small segment (area below a threshold) joins
// the neighbour most like it in colour, transitively, so each group holds at
// most one matchable segment and the texture specks around it. Later stages
// (planes, graph, selection) work on groups, whose number follows the
// matchable segments rather than the pixel count.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "segstereo/page_allocator.hpp"
#include "segstereo/segment.hpp"

namespace segstereo {

struct SegmentGroups {
  std::vector<std::int32_t> group_of;  // per segment id: its group id (0 .. groups-1)
  // Group descriptors: id, y0/y1, bounding box, area, channels, sums, sum_x/y
  // and earlier_neighbours (neighbour groups with a smaller id) are filled;
  // edges and spans are not (the members keep theirs).
  std::vector<Segment> groups;
  // Members of group g: members[member_begin[g] .. member_begin[g + 1]), in id order.
  std::vector<std::int32_t> member_begin;
  std::vector<std::int32_t> members;
};

// What the grouping needs of a segment (a view that is only streamed past
// keeps just this).
struct SegmentSummary {
  std::int64_t area = 0;
  std::array<std::int64_t, kMaxChannels> sum{};  // per-channel sums, as Segment::sum
  std::int32_t channels = 1;
};
SegmentSummary Summarise(const Segment& segment);

// The groups (group id per segment, ids following the smallest member) of
// segments given by summaries and their adjacent pairs (any order, duplicates
// allowed); the same rule as GroupSmallSegments. pool: where the working
// arrays' large blocks come from (page_allocator.hpp; null: fresh mappings).
std::vector<std::int32_t> GroupMembership(const SegmentSummary* segments, std::size_t count,
                                          std::vector<std::pair<std::int32_t, std::int32_t>> adjacency,
                                          std::int64_t min_area, BlockPool* pool = nullptr);
inline std::vector<std::int32_t> GroupMembership(const std::vector<SegmentSummary>& segments,
                                                 std::vector<std::pair<std::int32_t, std::int32_t>> adjacency,
                                                 std::int64_t min_area) {
  return GroupMembership(segments.data(), segments.size(), std::move(adjacency), min_area);
}

// min_area: segments with area < min_area join a neighbour; 0 keeps every
// segment in a group of its own. Group ids follow the smallest member id.
// describe = false fills group_of only (groups and members stay empty).
SegmentGroups GroupSmallSegments(const std::vector<Segment>& segments, std::int64_t min_area,
                                 bool describe = true);

// The same for segments whose vectors were not kept (a view segmented as a
// stream keeps their descriptors and collects the adjacency as segments
// close): `adjacency` holds (earlier, later) id pairs, any order, duplicates
// allowed. Identical groups. pool: as for GroupMembership.
SegmentGroups GroupSmallSegments(const SegmentDescriptor* segments, std::size_t count,
                                 std::vector<std::pair<std::int32_t, std::int32_t>> adjacency, std::int64_t min_area,
                                 bool describe = true, BlockPool* pool = nullptr);
inline SegmentGroups GroupSmallSegments(const std::vector<SegmentDescriptor>& segments,
                                        std::vector<std::pair<std::int32_t, std::int32_t>> adjacency,
                                        std::int64_t min_area, bool describe = true) {
  return GroupSmallSegments(segments.data(), segments.size(), std::move(adjacency), min_area, describe);
}

}  // namespace segstereo
