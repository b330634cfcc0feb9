// Groups of segments: every small segment (area below a threshold) joins
// the neighbour most like it in colour, transitively, so each group holds at
// most one matchable segment and the texture specks around it. Later stages
// (planes, graph, selection) work on groups, whose number follows the
// matchable segments rather than the pixel count.
#pragma once

#include <cstdint>
#include <vector>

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

// min_area: segments with area < min_area join a neighbour; 0 keeps every
// segment in a group of its own. Group ids follow the smallest member id.
// describe = false fills group_of only (groups and members stay empty).
SegmentGroups GroupSmallSegments(const std::vector<Segment>& segments, std::int64_t min_area,
                                 bool describe = true);

}  // namespace segstereo
