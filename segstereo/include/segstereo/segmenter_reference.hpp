// The segmenter's test oracle: the rules of docs/SEGMENTER.md written for
// clarity over a whole image (all runs first, a plain union-find over all runs
// without label reuse, then segments, emission order, descriptors, edges and
// adjacency derived from the final labels). Slow; for tests only.
#pragma once

#include "segstereo/image.hpp"
#include "segstereo/segmenter.hpp"

namespace segstereo {

// The work image the segmenter sees: grey or colour reduction plus smoothing,
// computed directly as a 2-D convolution. channels() is 1 or 3.
Image<std::uint16_t> FilterImageReference(const ImageView& image, bool colour, int smoothing);

// Same segments (ids, every descriptor field, neighbours, spans when
// options.keep_spans) and labels as SegmentImage(image, options, true).
// stats are not filled.
Segmentation SegmentImageReference(const ImageView& image, const SegmenterOptions& options);

}  // namespace segstereo
