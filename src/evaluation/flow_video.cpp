#include "evalt/evaluation/flow_video.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evalt/core/atomic_file.hpp"

namespace evalt {

std::string flow_frame_name(std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "slice_%06zu.png", index);
  return buf;
}

void write_flow_frame(const std::filesystem::path& path, const cv::Mat& edges, const FlowField& flow,
                      std::span<const std::uint32_t> kept, const SliceResult& r) {
  cv::Mat frame;
  cv::cvtColor(edges, frame, cv::COLOR_GRAY2BGR);
  const int scale = frame.cols < 480 ? 2 : 1;
  if (scale > 1) cv::resize(frame, frame, cv::Size(), scale, scale, cv::INTER_NEAREST);
  float longest = 1;
  for (const auto i : kept) longest = std::max(longest, flow.vectors[i].magnitude());
  for (const auto i : kept) {
    const FlowVector& v = flow.vectors[i];
    const float f = v.magnitude() / longest;
    const cv::Scalar colour(0, 255 * (1 - f), 255 * f);
    cv::arrowedLine(frame, v.start * scale, v.end * scale, colour, 1, cv::LINE_AA, 0, 0.2);
  }
  char text[160];
  char altitude[32] = "-";
  if (r.altitude_m) std::snprintf(altitude, sizeof altitude, "%.2f m", *r.altitude_m);
  std::snprintf(text, sizeof text, "%.3f s  %.0f ms  %zu vectors  %s", static_cast<double>(r.t_us) * 1e-6,
                static_cast<double>(r.window_us) * 1e-3, r.vectors, altitude);
  cv::putText(frame, text, {6, 16}, cv::FONT_HERSHEY_SIMPLEX, frame.cols < 500 ? 0.4 : 0.55, cv::Scalar(255, 255, 0), 1,
              cv::LINE_AA);
  std::vector<unsigned char> png;
  cv::imencode(".png", frame, png);
  AtomicOutputFile file(path);
  file.write({reinterpret_cast<const char*>(png.data()), png.size()});
  file.commit();
}

}  // namespace evalt
