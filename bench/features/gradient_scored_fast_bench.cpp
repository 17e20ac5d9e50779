// Corner detection on 640x480 edge images: FAST + gradient scoring against Shi-Tomasi
// (cv::goodFeaturesToTrack), both keeping 150 corners.
#include "evalt/features/gradient_scored_fast.hpp"

#include <benchmark/benchmark.h>

#include <map>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "support/synthetic_edges.hpp"

namespace {

const cv::Mat& edge_image(int fill_percent) {
  static std::map<int, cv::Mat> cache;
  auto& m = cache[fill_percent];
  if (m.empty())
    m = evalt::test::render(evalt::test::random_edge_scene({640, 480}, fill_percent / 100.0, 7), {640, 480});
  return m;
}

void BM_GradientScoredFast(benchmark::State& state) {
  const cv::Mat& image = edge_image(static_cast<int>(state.range(0)));
  evalt::GradientScoredFast fast;
  std::vector<cv::Point2f> corners;
  for (auto _ : state) {
    fast.detect(image, corners);
    benchmark::DoNotOptimize(corners.data());
  }
  if (corners.size() != 150) throw std::logic_error("degenerate benchmark: fewer than 150 corners");
}

void BM_GoodFeaturesToTrack(benchmark::State& state) {
  const cv::Mat& image = edge_image(static_cast<int>(state.range(0)));
  std::vector<cv::Point2f> corners;
  for (auto _ : state) {
    cv::goodFeaturesToTrack(image, corners, 150, 0.01, 1.0, image);
    benchmark::DoNotOptimize(corners.data());
  }
  if (corners.size() != 150) throw std::logic_error("degenerate benchmark: fewer than 150 corners");
}

}  // namespace

BENCHMARK(BM_GradientScoredFast)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GoodFeaturesToTrack)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);
