// Derotation, altitude estimation (its model-error budget included) and the direction of travel
// for 150 features of a 640x480 camera, per slice pair.
#include "evalt/geometry/derotation.hpp"

#include <benchmark/benchmark.h>

#include <numeric>
#include <stdexcept>

#include "evalt/altitude/altitude_estimator.hpp"
#include "evalt/altitude/focus_of_expansion.hpp"
#include "support/exact_camera.hpp"

namespace {

struct Input {
  evalt::CameraModel camera;
  evalt::test::ExactFlow exact;
  std::vector<std::uint32_t> kept;
  evalt::CameraRotation rotation;
};

const Input& input() {
  static const Input in = [] {
    Input i;
    evalt::test::ExactFlight f;
    f.w_cam = Eigen::Vector3d(0.5, -1.0, 0.3);
    f.dist = {-0.25, 0.07, 0.001, -0.0005, -0.01};
    i.exact = evalt::test::make_exact_flow(f, 0.3);
    const std::size_t distinct = i.exact.flow.vectors.size();
    for (std::size_t k = 0; i.exact.flow.vectors.size() < 150; ++k)
      i.exact.flow.vectors.push_back(i.exact.flow.vectors[k % distinct]);
    i.exact.flow.vectors.resize(150);
    i.kept.resize(150);
    std::iota(i.kept.begin(), i.kept.end(), 0u);
    i.camera = evalt::test::camera_of(f);
    i.rotation = *evalt::GyroIntegrator().rotation(i.exact.imu, f.t_from, f.t_to);
    return i;
  }();
  return in;
}

void BM_Derotate(benchmark::State& state, evalt::DerotationMethod method) {
  const auto derotator = evalt::make_derotator(method, input().camera);
  evalt::DerotatedFlow out;
  for (auto _ : state) {
    derotator->derotate(input().exact.flow, input().kept, input().rotation, out);
    benchmark::DoNotOptimize(out.vectors.data());
  }
  if (out.vectors.size() != 150) throw std::logic_error("degenerate benchmark");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 150);
}

void BM_GyroIntegrate(benchmark::State& state) {
  std::optional<evalt::CameraRotation> r;
  for (auto _ : state) {
    r = evalt::GyroIntegrator().rotation(input().exact.imu, 1'000'000, 1'010'000);
    benchmark::DoNotOptimize(r);
  }
  if (!r) throw std::logic_error("degenerate benchmark");
}

void BM_AltitudeEstimate(benchmark::State& state, evalt::AltitudeAggregation mode) {
  evalt::DerotatedFlow derotated;
  evalt::SphericalDerotator(input().camera).derotate(input().exact.flow, input().kept, input().rotation, derotated);
  evalt::AltitudeEstimator estimator({.aggregation = mode});
  evalt::AltitudeEstimate e;
  // Along the nose, with the priors' sigmas: every term of the model-error budget is computed.
  evalt::FlightState nose{15, 0, 0};
  nose.angle_of_attack_sigma_deg = 3;
  nose.sideslip_sigma_deg = 10;
  for (auto _ : state) {
    e = estimator.estimate(derotated, nose);
    benchmark::DoNotOptimize(e);
  }
  if (!e.valid()) throw std::logic_error("degenerate benchmark: no altitude");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 150);
}

/// With a known direction (a ground velocity's sigmas): the weighed median, or with
/// `min_feature_flow_px` 0 the plain one, for the cost of the weights.
void BM_AltitudeEstimateKnownDirection(benchmark::State& state, double min_feature_flow_px) {
  evalt::DerotatedFlow derotated;
  evalt::SphericalDerotator(input().camera).derotate(input().exact.flow, input().kept, input().rotation, derotated);
  evalt::AltitudeEstimator estimator({.min_feature_flow_px = min_feature_flow_px});
  evalt::AltitudeEstimate e;
  evalt::FlightState known{15, 0, 0, Eigen::Vector3d(15, 0, 0), 0.0067};
  known.angle_of_attack_sigma_deg = known.sideslip_sigma_deg = 0.4;
  for (auto _ : state) {
    e = estimator.estimate(derotated, known);
    benchmark::DoNotOptimize(e);
  }
  if (!e.valid()) throw std::logic_error("degenerate benchmark: no altitude");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 150);
}

/// A slice's own direction of travel: on every slice with the ground velocity (it is fused with
/// the GPS's) and on every slice without.
void BM_FocusOfExpansion(benchmark::State& state) {
  evalt::DerotatedFlow derotated;
  evalt::SphericalDerotator(input().camera).derotate(input().exact.flow, input().kept, input().rotation, derotated);
  evalt::FocusOfExpansion fit;
  evalt::TravelDirection t;
  for (auto _ : state) {
    t = fit.estimate(derotated);
    benchmark::DoNotOptimize(t);
  }
  if (!t.valid) throw std::logic_error("degenerate benchmark: no direction");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 150);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Derotate, planar, evalt::DerotationMethod::planar)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Derotate, quaternion, evalt::DerotationMethod::quaternion)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Derotate, spherical, evalt::DerotationMethod::spherical)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GyroIntegrate)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_AltitudeEstimate, thesis_mean, evalt::AltitudeAggregation::thesis_mean)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_AltitudeEstimate, median, evalt::AltitudeAggregation::median)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_AltitudeEstimate, ground_plane_ls, evalt::AltitudeAggregation::ground_plane_ls)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_AltitudeEstimateKnownDirection, weighed, 1.5)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_AltitudeEstimateKnownDirection, plain, 0.0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FocusOfExpansion)->Unit(benchmark::kMicrosecond);
