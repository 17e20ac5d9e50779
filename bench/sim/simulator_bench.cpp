// The simulator's cost, on one core unless a case says: rendering one log-intensity image, turning one image into
// events, and whole flights in simulated seconds per wall second (the figure a study pays).
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "evalt/sim/event_camera.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "evalt/sim/keyframe_warp.hpp"
#include "evalt/sim/scene.hpp"
#include "evalt/sim/trajectory.hpp"
#include "support/opencv_threads.hpp"

namespace {

using namespace evalt;
using namespace evalt::sim;

/// One core, as a study's cell of one thread runs: OpenCV's pool off.
struct SingleThread : test::OpenCvThreads {
  SingleThread() : OpenCvThreads(1) {}
};

FlightSimulatorConfig flight(int width, int height) {
  FlightSimulatorConfig c;
  c.resolution = {width, height};
  c.duration_s = 3;
  return c;
}

/// The flight of a benchmark's arguments: width, height, EFPS, then the case's own.
FlightSimulatorConfig flight_of(const benchmark::State& state) {
  FlightSimulatorConfig c = flight(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  c.efps = static_cast<int>(state.range(2));
  return c;
}

/// A pose 20 m up on the mission's approach, looking 45 degrees down; the last argument 1: with
/// each pixel's time derivative, as the Hermite keyframes render.
void BM_SceneRender(benchmark::State& state) {
  SingleThread one;
  const FlightSimulatorConfig config = flight(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const CameraModel camera = simulated_camera(config);
  GroundTexture::Config texture_config;
  const GroundTexture texture(texture_config);
  const SceneRenderer renderer(camera, texture);
  const Trajectory trajectory(Trajectory::Config{});
  const FlightState s = trajectory.state(0.5 * trajectory.duration());
  const Eigen::Matrix3d R = s.R_world_body * camera.R_cam_imu.transpose();
  const CameraMotion motion{s.velocity, s.R_world_body * s.rate_body};
  const bool with_rate = state.range(2) != 0;
  cv::Mat image, rate;
  double t = 0;
  for (auto _ : state) {
    // Move a little each time so no cache of the last image could help.
    const Eigen::Vector3d position = s.position + Eigen::Vector3d(t, 0, 0);
    if (with_rate) {
      renderer.render(R, position, motion, image, rate);
    } else {
      renderer.render(R, position, image);
    }
    t += 0.01;
    benchmark::DoNotOptimize(image.data);
  }
  if (!cv::checkRange(image)) throw std::logic_error("rendered NaN or infinity");  // OpenCV's != finds no NaN
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(1));
  state.counters["pixels"] = static_cast<double>(state.range(0) * state.range(1));
}

/// One image between two renders 60 ms apart (4-8 px of image motion at these sizes), reprojected.
void BM_KeyframeWarp(benchmark::State& state) {
  SingleThread one;
  const FlightSimulatorConfig config = flight(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const CameraModel camera = simulated_camera(config);
  const GroundTexture texture(GroundTexture::Config{});
  const SceneRenderer renderer(camera, texture);
  KeyframeWarp warp(camera, renderer);
  const Trajectory trajectory(Trajectory::Config{});
  const auto pose = [&](double t) {
    const FlightState s = trajectory.state(t);
    return std::pair<Eigen::Matrix3d, Eigen::Vector3d>{s.R_world_body * camera.R_cam_imu.transpose(), s.position};
  };
  const auto [Ra, pa] = pose(5.0);
  const auto [Rb, pb] = pose(5.06);
  cv::Mat La, Lb, image;
  renderer.render(Ra, pa, La);
  renderer.render(Rb, pb, Lb);
  double s = 0.1;
  for (auto _ : state) {
    const auto [R, p] = pose(5.0 + 0.06 * s);
    warp.warp({La, Ra, pa}, {Lb, Rb, pb}, s, R, p, image);
    s = s > 0.8 ? 0.1 : s + 0.1;
    benchmark::DoNotOptimize(image.data);
  }
  if (warp.rendered_pixels() * 100 > warp.pixels()) throw std::logic_error("rendered, not reprojected");
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(1));
}

/// A flight from its start on `threads` threads, in simulated seconds per wall second; with
/// cpu_per_wall, the process' CPU time over the wall time (the cores it kept busy).
void run_flight(benchmark::State& state, const FlightSimulatorConfig& config, int threads = 1) {
  const test::OpenCvThreads pool(threads);
  double simulated_s = 0, warp_rendered = 0, band_rendered = 0;
  std::int64_t events = 0, steps = 0, renders = 0;
  const std::clock_t cpu_start = std::clock();
  const auto wall_start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    FlightSimulator sim(config);
    EventBuffer batch;
    while (sim.read(batch)) benchmark::DoNotOptimize(batch.data());
    simulated_s += sim.summary().simulated_s;
    events += sim.summary().events;
    steps += sim.summary().steps;
    renders += sim.summary().renders;
    warp_rendered = sim.summary().warp_rendered_fraction;
    band_rendered = sim.summary().band_rendered_fraction;
  }
  if (events == 0) throw std::logic_error("simulated no events");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  state.counters["cpu_per_wall"] = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC / wall_s;
  state.counters["sim_s_per_s"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
  state.counters["events_per_sim_s"] = static_cast<double>(events) / simulated_s;
  state.counters["images_per_sim_s"] = static_cast<double>(steps) / simulated_s;
  state.counters["renders_per_sim_s"] = static_cast<double>(renders) / simulated_s;
  if (config.interpolation == Interpolation::warp) state.counters["warp_rendered"] = warp_rendered;
  if (config.band_stride > 1) state.counters["band_rendered"] = band_rendered;
}

/// The event camera sees an image every (argument 3) quarters of a pixel of image motion, and one
/// is rendered every (argument 4) quarters, the others interpolated (Hermite): 2, 2 is the default.
void BM_FlightSimulator(benchmark::State& state) {
  FlightSimulatorConfig config = flight_of(state);
  config.max_step_px = 0.25 * static_cast<double>(state.range(3));
  config.keyframe_px = 0.25 * static_cast<double>(state.range(4));
  run_flight(state, config);
}

/// The default flight (argument 3: 0) or bands of 16 (1) on this many threads (argument 4): the
/// simulator's scaling.
void BM_FlightSimulatorThreads(benchmark::State& state) {
  FlightSimulatorConfig config = flight_of(state);
  if (state.range(3) != 0) config.band_stride = 16;
  run_flight(state, config, static_cast<int>(state.range(4)));
}

/// Rendered by bands of rows, each at most once per this many images.
void BM_FlightSimulatorBands(benchmark::State& state) {
  FlightSimulatorConfig config = flight_of(state);
  config.band_stride = static_cast<int>(state.range(3));
  run_flight(state, config);
}

/// The images between renders reprojected: every 0.5 px seen, one rendered per this many.
void BM_FlightSimulatorWarp(benchmark::State& state) {
  FlightSimulatorConfig config = flight_of(state);
  config.interpolation = Interpolation::warp;
  config.keyframe_px = config.max_step_px * static_cast<double>(state.range(3));
  run_flight(state, config);
}

}  // namespace

BENCHMARK(BM_SceneRender)
    ->Args({320, 240, 0})
    ->Args({320, 240, 1})
    ->Args({346, 260, 0})
    ->Args({640, 480, 0})
    ->Args({640, 480, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KeyframeWarp)->Args({320, 240})->Args({640, 480})->Unit(benchmark::kMillisecond);
// The default; the Hermite keyframes (0.25 px seen, 1 px rendered); coarser steps that trade the
// events' fidelity for speed (an image per pixel, a render per one, two and four).
BENCHMARK(BM_FlightSimulator)
    ->Args({320, 240, 1000, 2, 2})
    ->Args({320, 240, 1000, 1, 4})
    ->Args({320, 240, 1000, 4, 4})
    ->Args({320, 240, 1000, 4, 8})
    ->Args({320, 240, 1000, 4, 16})
    ->Args({346, 260, 1000, 2, 2})
    ->Args({346, 260, 1000, 1, 4})
    ->Args({640, 480, 1000, 2, 2})
    ->Args({640, 480, 1000, 1, 4})
    ->Args({640, 480, 1000, 4, 4})
    ->Args({640, 480, 1000, 4, 8})
    ->Args({640, 480, 1000, 4, 16})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK(BM_FlightSimulatorThreads)
    ->Args({320, 240, 1000, 0, 1})
    ->Args({320, 240, 1000, 0, 2})
    ->Args({320, 240, 1000, 1, 1})
    ->Args({320, 240, 1000, 1, 2})
    ->Args({640, 480, 1000, 0, 1})
    ->Args({640, 480, 1000, 0, 2})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_FlightSimulatorBands)
    ->Args({320, 240, 1000, 8})
    ->Args({320, 240, 1000, 16})
    ->Args({346, 260, 1000, 16})
    ->Args({640, 480, 1000, 16})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK(BM_FlightSimulatorWarp)
    ->Args({320, 240, 1000, 8})
    ->Args({346, 260, 1000, 8})
    ->Args({640, 480, 1000, 8})
    ->Args({640, 480, 1000, 16})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
