#pragma once
/// @file
/// One frame per slice of `evalt run --video`: the edge image with the flow vectors drawn on
/// it (thesis figure 4.7).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include <opencv2/core/mat.hpp>

#include "evalt/flow/flow_field.hpp"
#include "evalt/pipeline/slice_result.hpp"

namespace evalt {

/// The file name of slice `index` (1-based) in a video folder: `slice_000001.png`.
std::string flow_frame_name(std::size_t index);

/// Writes the edge image (CV_8UC1) with the kept flow vectors drawn from start to end,
/// coloured by length from green (short) to red (long), and the slice's time, window,
/// vector count and altitude as a caption, as a PNG (scaled up 2x below 480 px wide).
/// Throws `InputError` when the file cannot be written.
void write_flow_frame(const std::filesystem::path& path, const cv::Mat& edges, const FlowField& flow,
                      std::span<const std::uint32_t> kept, const SliceResult& result);

}  // namespace evalt
