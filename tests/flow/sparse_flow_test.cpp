#include "evalt/flow/sparse_flow.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <thread>

#include "evalt/core/error.hpp"
#include "support/synthetic_edges.hpp"

namespace evalt {
namespace {

/// A recorded sequence: the scene drifting and turning slowly, with one blank slice.
std::vector<cv::Mat> sequence() {
  const cv::Size size{640, 480};
  const auto scene = test::random_edge_scene(size, 0.1, 21);
  std::vector<cv::Mat> images;
  for (int i = 0; i < 8; ++i) {
    if (i == 5) {
      images.emplace_back(size, CV_8UC1, cv::Scalar(0));
      continue;
    }
    images.push_back(test::render(scene, size, test::make_warp({3.0 * i, -1.5 * i}, 0.2 * i, 1.0 + 0.004 * i)));
  }
  return images;
}

struct Recorded {
  std::vector<FlowField> flows;
  std::vector<std::vector<std::uint32_t>> kept;
  std::vector<bool> returned;
};

/// Runs `beside` on a thread of its own while `here` runs on the caller's, as the pipeline's
/// scheduler does with its FAST-beside-LK worker.
class ThreadJobRunner final : public JobRunner {
public:
  void run_both(FunctionRef<void()> beside, FunctionRef<void()> here) override {
    std::exception_ptr error;
    std::thread thread([&] {
      try {
        beside();
      } catch (...) {
        error = std::current_exception();
      }
    });
    try {
      here();
    } catch (...) {
      thread.join();
      throw;
    }
    thread.join();
    if (error) std::rethrow_exception(error);
  }
};

/// Runs `beside` first: the opposite order of the sequential schedule.
class BesideFirstJobRunner final : public JobRunner {
public:
  void run_both(FunctionRef<void()> beside, FunctionRef<void()> here) override {
    beside();
    here();
  }
};

Recorded run(JobRunner* runner) {
  SparseFlow flow;
  Recorded r;
  std::int64_t t = 0;
  FlowField f;
  std::vector<std::uint32_t> kept;
  for (const cv::Mat& image : sequence()) {
    t += 20'000;
    r.returned.push_back(flow.process(image, t, f, kept, runner));
    r.flows.push_back(f);
    r.kept.push_back(kept);
  }
  return r;
}

bool bitwise_equal(const FlowField& a, const FlowField& b) {
  if (a.t_from != b.t_from || a.t_to != b.t_to || a.vectors.size() != b.vectors.size()) return false;
  for (std::size_t i = 0; i < a.vectors.size(); ++i) {
    const auto &u = a.vectors[i], &v = b.vectors[i];
    if (std::memcmp(&u.start, &v.start, sizeof u.start) || std::memcmp(&u.end, &v.end, sizeof u.end) ||
        std::memcmp(&u.error, &v.error, sizeof u.error) || u.tracked != v.tracked) {
      return false;
    }
  }
  return true;
}

TEST(SparseFlow, DetectionBesideTrackingGivesIdenticalVectorsWhateverTheSchedule) {
  const Recorded seq = run(nullptr);
  ThreadJobRunner threaded;
  BesideFirstJobRunner reversed;
  for (JobRunner* runner : {static_cast<JobRunner*>(&threaded), static_cast<JobRunner*>(&reversed)}) {
    const Recorded par = run(runner);
    ASSERT_EQ(seq.flows.size(), par.flows.size());
    EXPECT_EQ(seq.returned, par.returned);
    for (std::size_t i = 0; i < seq.flows.size(); ++i) {
      EXPECT_TRUE(bitwise_equal(seq.flows[i], par.flows[i])) << "slice " << i;
      EXPECT_EQ(seq.kept[i], par.kept[i]) << "slice " << i;
    }
  }
}

TEST(SparseFlow, TracksTheCornersOfThePreviousSliceAndSkipsBlanks) {
  const Recorded r = run(nullptr);
  // Slice 0: nothing to track from. Slice 5 is blank: its pair (4, 5) loses the features,
  // and slice 6 has no corners from 5 to track; 7 tracks again.
  EXPECT_EQ(r.returned, (std::vector<bool>{false, true, true, true, true, true, false, true}));
  EXPECT_TRUE(r.flows[0].vectors.empty());
  EXPECT_TRUE(r.flows[6].vectors.empty());
  EXPECT_LT(r.kept[5].size(), 10u);
  for (const std::size_t i : {1u, 2u, 3u, 4u}) {
    EXPECT_EQ(r.flows[i].t_from, static_cast<std::int64_t>(20'000 * i));
    EXPECT_EQ(r.flows[i].t_to, static_cast<std::int64_t>(20'000 * (i + 1)));
    EXPECT_GE(r.kept[i].size(), 100u) << i;
    // Displacement per slice is about (3, -1.5) plus the slow turn: all under 10 px.
    for (const auto k : r.kept[i]) EXPECT_LT(r.flows[i].vectors[k].magnitude(), 10.0f);
  }
}

TEST(SparseFlow, ResetForgetsThePreviousSlice) {
  const auto images = sequence();
  SparseFlow flow;
  FlowField f;
  std::vector<std::uint32_t> kept;
  flow.process(images[0], 1, f, kept);
  flow.reset();
  EXPECT_FALSE(flow.process(images[1], 2, f, kept));
  EXPECT_TRUE(flow.process(images[2], 3, f, kept));
}

TEST(SparseFlow, BinningSumsEachFourPixelsAndKeepsTheBackground) {
  // Count encoding: 0 background, one event 100, saturating at 255.
  cv::Mat image = (cv::Mat_<std::uint8_t>(3, 5) << 0, 100, 200, 255, 7,  //
                   100, 0, 100, 0, 7,                                    //
                   9, 9, 9, 9, 9);
  cv::Mat binned;
  bin_edge_image(image, binned);
  ASSERT_EQ(binned.size(), cv::Size(2, 1));  // the odd row and column left out
  EXPECT_EQ(binned.at<std::uint8_t>(0, 0), 200);
  EXPECT_EQ(binned.at<std::uint8_t>(0, 1), 255);
  // Polarity encoding around 128: the four's differences from it add up.
  image = (cv::Mat_<std::uint8_t>(2, 4) << 228, 128, 28, 28,  //
           128, 228, 128, 28);
  bin_edge_image(image, binned, 128);
  EXPECT_EQ(binned.at<std::uint8_t>(0, 0), 255);  // 128 + 200, clamped
  EXPECT_EQ(binned.at<std::uint8_t>(0, 1), 0);    // 128 - 300, clamped
  image = (cv::Mat_<std::uint8_t>(2, 2) << 138, 128, 118, 148);
  bin_edge_image(image, binned, 128);
  EXPECT_EQ(binned.at<std::uint8_t>(0, 0), 148);
  EXPECT_THROW(bin_edge_image(cv::Mat(4, 4, CV_16UC1), binned), ConfigError);
}

EventBuffer events_at(const cv::Mat& image, std::int64_t t) {
  // One event on each lit pixel, all at `t`: a slice whose events all came at one moment.
  EventBuffer events;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      if (image.at<std::uint8_t>(y, x) != 0)
        events.push_back({t, static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), 1});
    }
  }
  return events;
}

TEST(SparseFlow, AVectorIsRescaledToTheMidTimesByWhenTheEventsAboutItsEndsCame) {
  // Mid-times 10 and 30 ms, 20 ms apart; each vector 8 px down, the events about its ends seen
  // `spanned` apart, 6 about each end (3 about the last one's start: too few for 5). Decoys
  // lie in each image where the other end is: only the start counts in the previous slice and
  // only the end in this one.
  const struct {
    double spanned_us;
    double expected_length;
  } cases[] = {{10'000, 16},
               {20'000, 8},
               {40'000, 4},
               {8'000, 16 /* 2.5 held to 2 */},
               {80'000, 4 /* 0.25 held to 0.5 */},
               {5'000, 8 /* under 0.3 of the interval: as tracked */},
               {10'000, 8 /* not tracked */},
               {10'000, 8 /* too few events */}};
  const int n = static_cast<int>(std::size(cases));
  FlowField f;
  f.t_from = 10'000;
  f.t_to = 30'000;
  EventTimeImage from, to;
  from.reset({40 * n + 40, 40}, 0);
  to.reset({40 * n + 40, 40}, 15'000);
  const auto add = [](EventTimeImage& image, cv::Point2f p, std::int64_t t, int count) {
    for (int k = 0; k < count; ++k)
      image.add(EventBuffer{{t, static_cast<std::uint16_t>(p.x), static_cast<std::uint16_t>(p.y), 1}});
  };
  for (int i = 0; i < n; ++i) {
    FlowVector v;
    v.start = {20.0f + 40.0f * static_cast<float>(i), 12};
    v.end = v.start + cv::Point2f(0, 8);
    v.tracked = i != 6;
    f.vectors.push_back(v);
    const std::int64_t seen_from = 12'000, seen_to = seen_from + static_cast<std::int64_t>(cases[i].spanned_us);
    add(from, v.start, seen_from, i == 7 ? 3 : 6);
    add(to, v.end, seen_to, 6);
    add(from, v.end, 0, 6);
    add(to, v.start, 15'000, 6);
  }
  // Scaled by 2, the last vector would end below the image: it stays as tracked.
  FlowVector near_edge;
  near_edge.start = {20.0f + 40.0f * static_cast<float>(n), 30};
  near_edge.end = near_edge.start + cv::Point2f(0, 8);
  near_edge.tracked = true;
  f.vectors.push_back(near_edge);
  add(from, near_edge.start, 12'000, 6);
  add(to, near_edge.end, 22'000, 6);

  rescale_to_mid_times(f, from, to, 3, 5);
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(f.vectors[static_cast<std::size_t>(i)].start, cv::Point2f(20.0f + 40.0f * static_cast<float>(i), 12));
    EXPECT_NEAR(f.vectors[static_cast<std::size_t>(i)].displacement().y, cases[i].expected_length, 1e-5);
    EXPECT_EQ(f.vectors[static_cast<std::size_t>(i)].displacement().x, 0.0f);
  }
  EXPECT_EQ(f.vectors.back().displacement(), cv::Point2f(0, 8));
}

TEST(SparseFlow, WithTheSlicesEventTimesAKnownShiftIsMeasuredOverTheMidTimes) {
  // The scene moves 6 px right and 4 up between images seen 12 ms apart (4 ms after the first
  // slice's mid-time, 4 ms before the second's): over the 20 ms between the mid-times it moves
  // 20 / 12 of that.
  const cv::Size size{640, 480};
  const auto scene = test::random_edge_scene(size, 0.1, 21);
  const cv::Point2d shift(6, -4);
  const cv::Mat first = test::render(scene, size), second = test::render(scene, size, test::make_warp(shift));
  const auto measured_shift = [&](bool local_event_times) {
    SparseFlow flow({.local_event_times = local_event_times});
    FlowField f;
    std::vector<std::uint32_t> kept;
    EventTimeImage times;
    times.reset(size, 0);
    times.add(events_at(first, 14'000));
    EXPECT_FALSE(flow.process(first, 10'000, f, kept, nullptr, &times));
    times.reset(size, 20'000);
    times.add(events_at(second, 26'000));
    EXPECT_TRUE(flow.process(second, 30'000, f, kept, nullptr, &times));
    // Rescaling, the call kept the second slice's times and handed back the first's; off, it
    // leaves them alone.
    EXPECT_DOUBLE_EQ(times.mean_time_us({320, 240}, 400, 1).value_or(0), local_event_times ? 14'000 : 26'000);
    EXPECT_GE(kept.size(), 100u);
    std::vector<float> dx, dy;
    for (const auto k : kept) {
      dx.push_back(f.vectors[k].displacement().x);
      dy.push_back(f.vectors[k].displacement().y);
    }
    std::nth_element(dx.begin(), dx.begin() + static_cast<std::ptrdiff_t>(dx.size() / 2), dx.end());
    std::nth_element(dy.begin(), dy.begin() + static_cast<std::ptrdiff_t>(dy.size() / 2), dy.end());
    return cv::Point2d(dx[dx.size() / 2], dy[dy.size() / 2]);
  };
  const cv::Point2d rescaled = measured_shift(true), tracked = measured_shift(false);
  EXPECT_NEAR(rescaled.x, shift.x * 20 / 12, 0.1);
  EXPECT_NEAR(rescaled.y, shift.y * 20 / 12, 0.1);
  EXPECT_NEAR(tracked.x, shift.x, 0.1);
  EXPECT_NEAR(tracked.y, shift.y, 0.1);
  EXPECT_THROW(SparseFlow({.min_local_events = 0}), ConfigError);
}

TEST(SparseFlow, BinnedFlowOfAKnownShiftComesBackInTheSensorsPixels) {
  const cv::Size size{640, 480};
  const auto scene = test::random_edge_scene(size, 0.1, 21);
  const cv::Point2d shift(6, -4);
  SparseFlow flow({.binning = 2});
  FlowField f;
  std::vector<std::uint32_t> kept;
  EXPECT_FALSE(flow.process(test::render(scene, size), 10'000, f, kept));
  ASSERT_TRUE(flow.process(test::render(scene, size, test::make_warp(shift)), 30'000, f, kept));
  ASSERT_GE(kept.size(), 100u);
  int near = 0;
  for (const auto k : kept) {
    const cv::Point2f d = f.vectors[k].displacement();
    near += std::hypot(d.x - shift.x, d.y - shift.y) < 0.5 ? 1 : 0;
    // Sensor pixels: inside the sensor, and past the binned image's own size somewhere.
    EXPECT_LT(f.vectors[k].end.x, 640.0f);
  }
  EXPECT_GE(near, static_cast<int>(0.9 * static_cast<double>(kept.size())));
  float right_most = 0;
  for (const auto k : kept) right_most = std::max(right_most, f.vectors[k].start.x);
  EXPECT_GT(right_most, 400.0f);
  // The corners it keeps for the next slice are the binned image's.
  for (const cv::Point2f& c : flow.corners()) EXPECT_LT(c.x, 320.0f);
  // Unbinning starts afresh: the previous corners and pyramid were a quarter the size.
  flow.set_binning(1);
  EXPECT_FALSE(flow.process(test::render(scene, size), 50'000, f, kept));
  EXPECT_TRUE(flow.process(test::render(scene, size, test::make_warp(shift)), 70'000, f, kept));
  EXPECT_THROW(flow.set_binning(3), ConfigError);
  EXPECT_THROW(SparseFlow({.binning = 4}), ConfigError);
}

}  // namespace
}  // namespace evalt
