// The renderer against what its images must be: a checkerboard's squares seen from above, the
// float kernel against the double shading, and the log rate against the images' change.
#include "evalt/sim/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evalt/core/error.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "sim/sim_test_fixtures.hpp"
#include "test_util.hpp"

namespace evalt::sim {
namespace {

using fixtures::deg;
using fixtures::pose_at;
using fixtures::Pose;
using fixtures::Scene160;
using fixtures::small;

TEST(SceneRenderer, ACheckerboardSeenFromAboveHasThePredictedSquareSize) {
  test::TempDir dir;
  // 8 px squares of 0.25 m. Half squares at the borders, so that the mirrored tiling continues
  // the checkerboard without a seam.
  cv::Mat board(64, 64, CV_8U);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) board.at<std::uint8_t>(y, x) = (((x + 4) / 8 + (y + 4) / 8) % 2) ? 230 : 25;
  }
  cv::imwrite((dir / "board.png").string(), board);
  CameraModel cam;
  cam.resolution = {320, 240};
  cam.fx = cam.fy = 200;
  cam.cx = 159.5;
  cam.cy = 119.5;
  cam.tilt_deg = 90;
  const GroundTexture texture({1, dir / "board.png", 0.25 / 8});
  const SceneRenderer renderer(cam, texture);
  const double h = 10;  // camera 10 m above the ground, looking straight down
  cv::Mat L;
  renderer.render(R_body_cam(90 * deg), {0.3, 0.2, -h}, L);
  // One square is 0.25 m: at 10 m and f = 200 px, 5 px. Count light/dark changes along the
  // centre row: 320 px / 5 px = 64 transitions.
  int transitions = 0;
  const float* row = L.ptr<float>(120);
  for (int x = 1; x < 320; ++x) transitions += (row[x] > -0.8f) != (row[x - 1] > -0.8f);
  EXPECT_NEAR(transitions, 64, 1);
  EXPECT_NEAR(renderer.depth_at(R_body_cam(90 * deg), {0, 0, -h}, 0.5, 0.5), h, 0.1);
}

/// The camera's pose and motion at time t of a trajectory, as the simulator mounts it.
TEST(SceneRenderer, ItsFloatKernelMatchesTheDoubleShadingAndOnePixelAlone) {
  // render() over flat ground runs a vector kernel in float, four pixels at a time, and so
  // does render_pixel for its one pixel, and render() with the log rate for the image. With a
  // building anywhere, every pixel is shaded one at a time in double: a building far out of
  // sight gives that reference. Poses: the mission's, low and level, looking ahead (sky in the
  // upper half), and 40 km out, where the kernel's coordinates still resolve the texels; 170 px
  // wide, so a row ends in a partial group.
  // Over the procedural ground (power-of-two tiles), and over an image of odd size, mirrored.
  test::TempDir dir;
  cv::Mat noise(61, 97, CV_8U);
  cv::randu(noise, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(5, 5), 1.2);
  cv::imwrite((dir / "noise.png").string(), noise);
  cv::imwrite((dir / "tiny.png").string(), noise(cv::Rect(3, 7, 5, 5)));
  FlightSimulatorConfig config;
  config.resolution = {170, 96};
  const CameraModel camera = simulated_camera(config);
  // A 5 px image of 0.1 mm texels: the ground 3 km out lies 3e7 texels away.
  const GroundTexture procedural(GroundTexture::Config{}), image({1, dir / "noise.png", 0.05}),
      tiny({1, dir / "tiny.png", 1e-4});
  const Trajectory mission({Scenario::mission}), landing({Scenario::landing});
  Pose far = pose_at(mission, 30);
  far.position += Eigen::Vector3d(40e3, -25e3, 0);
  // Low in the descent, the fine layer's finest level begins within the view.
  const Pose poses[] = {pose_at(mission, 2),
                        pose_at(mission, 30),
                        pose_at(landing, landing.duration() - 0.5),
                        pose_at(landing, landing.duration() - 5),
                        pose_at(mission, 10, 0),
                        far};
  for (const GroundTexture* texture : {&procedural, &image, &tiny}) {
    const SceneRenderer renderer(camera, *texture);
    const SceneRenderer reference(camera, *texture, {Building{1e6, 1e6 + 1, 1e6, 1e6 + 1, 1, 1.0f}});
    for (const Pose& m : poses) {
      cv::Mat plain, with_rate, rate, shaded;
      renderer.render(m.R_world_cam, m.position, plain);
      renderer.render(m.R_world_cam, m.position, m.motion, with_rate, rate);
      reference.render(m.R_world_cam, m.position, shaded);
      EXPECT_EQ(std::memcmp(plain.data, with_rate.data, plain.total() * sizeof(float)), 0);
      int differ = 0;
      double worst = 0, sum = 0;
      for (int y = 0; y < plain.rows; ++y) {
        for (int x = 0; x < plain.cols; ++x) {
          const float one = renderer.render_pixel(m.R_world_cam, m.position, x, y);
          differ += std::memcmp(&one, &plain.at<float>(y, x), sizeof one) != 0;
          const double error = std::abs(plain.at<float>(y, x) - shaded.at<float>(y, x));
          worst = std::max(worst, error);
          sum += error;
        }
      }
      EXPECT_EQ(differ, 0) << "at " << m.position.transpose();
      // In log intensity, against contrast thresholds of 0.06 and more.
      EXPECT_LT(worst, 2e-4) << "at " << m.position.transpose();
      EXPECT_LT(sum / static_cast<double>(plain.total()), 1e-5) << "at " << m.position.transpose();
      // The rate, against the double shading's: the same to float's resolution of the texel
      // coordinates (about 1e-4 of a texel, amplified where the slopes' terms nearly cancel),
      // and rarely far off where float and double put a point on either side of a texel's edge,
      // where a bilinear slope jumps.
      cv::Mat shaded_with_rate, shaded_rate;
      reference.render(m.R_world_cam, m.position, m.motion, shaded_with_rate, shaded_rate);
      int off = 0, far_off = 0;
      double scale = 0;
      for (int y = 0; y < rate.rows; ++y) {
        for (int x = 0; x < rate.cols; ++x) {
          const double r = rate.at<float>(y, x), expected = shaded_rate.at<float>(y, x);
          ASSERT_TRUE(std::isfinite(r)) << x << "," << y;
          off += std::abs(r - expected) > 1e-3 * (1 + std::abs(expected));
          far_off += std::abs(r - expected) > 1e-2 * (1 + std::abs(expected));
          scale += std::abs(expected);
        }
      }
      EXPECT_LE(off, static_cast<int>(rate.total() / 200)) << "at " << m.position.transpose();
      EXPECT_LE(far_off, 4) << "at " << m.position.transpose();
      if (texture != &tiny) {  // the tiny image is seen at its one-texel level, where nothing changes
        EXPECT_GT(scale, 0.0);
      }
    }
  }
  const SceneRenderer renderer(camera, procedural);
  // Looking ahead, some of it is sky.
  cv::Mat ahead;
  renderer.render(poses[4].R_world_cam, poses[4].position, ahead);
  const float sky = ahead.at<float>(0, 0);
  EXPECT_GT(cv::countNonZero(ahead == sky), 1000);
  // A camera below the ground, and a pose not finite, see sky in both ways (and read nothing
  // beyond the texture: the sanitizer build checks).
  Pose below = poses[1], broken = poses[1];
  below.position.z() = 10;
  broken.R_world_cam(0, 0) = std::numeric_limits<double>::quiet_NaN();
  broken.R_world_cam(1, 2) = std::numeric_limits<double>::infinity();
  for (const Pose& m : {below, broken}) {
    cv::Mat seen, seen_with_rate, rate;
    renderer.render(m.R_world_cam, m.position, seen);
    EXPECT_EQ(cv::countNonZero(seen == sky), static_cast<int>(seen.total()));
    renderer.render(m.R_world_cam, m.position, m.motion, seen_with_rate, rate);
    EXPECT_EQ(cv::countNonZero(rate), 0);
  }
  // A camera at the ground's level: a rate for every pixel (distance 0, no drift of the level
  // of detail), in both ways.
  Pose level = poses[1];
  level.position.z() = 0;
  const SceneRenderer reference(camera, procedural, {Building{1e6, 1e6 + 1, 1e6, 1e6 + 1, 1, 1.0f}});
  for (const SceneRenderer* r : {&renderer, &reference}) {
    cv::Mat seen, rate;
    r->render(level.R_world_cam, level.position, level.motion, seen, rate);
    EXPECT_TRUE(cv::checkRange(rate));  // neither NaN nor infinite
  }
  cv::Mat shaded;
  reference.render(below.R_world_cam, below.position, shaded);
  EXPECT_EQ(cv::countNonZero(shaded == sky), static_cast<int>(shaded.total()));
}

TEST(SceneRenderer, TheLogRateIsTheTimeDerivativeOfTheRenderedImage) {
  const Scene160 scene;
  const SceneRenderer& renderer = scene.renderer;
  // Level flight, a descent and the turn (rotation as well as translation).
  for (const Scenario scenario : {Scenario::cruise, Scenario::mission, Scenario::turn}) {
    const Trajectory trajectory({scenario});
    const double t = scenario == Scenario::mission ? 40 : 3;
    const Pose now = pose_at(trajectory, t), before = pose_at(trajectory, t - 1e-4),
               after = pose_at(trajectory, t + 1e-4);
    cv::Mat L, rate, L_before, L_after;
    renderer.render(now.R_world_cam, now.position, now.motion, L, rate);
    renderer.render(before.R_world_cam, before.position, L_before);
    renderer.render(after.R_world_cam, after.position, L_after);
    cv::Mat L_again;
    renderer.render(now.R_world_cam, now.position, L_again);
    EXPECT_EQ(cv::norm(L, L_again, cv::NORM_INF), 0) << "the image must not depend on asking for its rate";
    // Against the central difference over 0.2 ms: the same up to the texture's kinks between
    // texels.
    // Where the ground is beyond 500 m (toward the horizon in the turn's bank) the image is not
    // smooth: the footprint's slant clamps, and the ground ends at 3 km.
    const cv::Mat central = (L_after - L_before) / 2e-4;
    cv::Mat near(L.size(), CV_8U);
    for (int y = 0; y < L.rows; ++y) {
      for (int x = 0; x < L.cols; ++x) {
        const double depth = renderer.depth_at(now.R_world_cam, now.position, x / (L.cols - 1.0), y / (L.rows - 1.0));
        near.at<std::uint8_t>(y, x) = depth < 500 ? 255 : 0;
      }
    }
    EXPECT_GT(cv::countNonZero(near), 0.9 * static_cast<double>(L.total()));
    const double error = cv::norm(rate, central, cv::NORM_L2, near) / cv::norm(central, cv::NORM_L2, near);
    EXPECT_LT(error, 0.1) << to_string(scenario);
    EXPECT_GT(cv::norm(central) / std::sqrt(static_cast<double>(L.total())), 1.0) << "the image must move";
  }
}

TEST(SceneRenderer, TheLogRateIsZeroForTheSkyAndUnknownOnBuildings) {
  FlightSimulatorConfig config = small(Scenario::cruise, 0);
  config.tilt_deg = 0;  // looking ahead: the upper half is sky
  const CameraModel camera = simulated_camera(config);
  const GroundTexture texture(GroundTexture::Config{});
  const Trajectory trajectory({Scenario::cruise});
  const Pose now = pose_at(trajectory, 1, 0);
  // A building ahead of the aircraft, filling the lower middle of the view.
  const Eigen::Vector3d ahead = now.position + now.R_world_cam.col(2) * 60;
  const SceneRenderer renderer(camera, texture,
                               {{ahead.x() - 5, ahead.x() + 5, ahead.y() - 10, ahead.y() + 10, 15, 1.0f}});
  cv::Mat L, rate;
  renderer.render(now.R_world_cam, now.position, now.motion, L, rate);
  int sky = 0, building = 0;
  for (int y = 0; y < rate.rows; ++y) {
    for (int x = 0; x < rate.cols; ++x) {
      const double u = x / (rate.cols - 1.0), v = y / (rate.rows - 1.0);
      const double depth = renderer.depth_at(now.R_world_cam, now.position, u, v);
      const float r = rate.at<float>(y, x);
      if (!std::isfinite(depth)) {
        ++sky;
        EXPECT_EQ(r, 0.0f);
      } else if (std::isnan(r)) {
        ++building;
        EXPECT_LT(depth, 70) << "only the building's pixels lack a rate";
      }
    }
  }
  EXPECT_GT(sky, 1000);
  EXPECT_GT(building, 100);
}

TEST(SceneRenderer, ItsLogRateMakesACubicThatFollowsTheImageBetweenTwoRenders) {
  // The simulator's interpolation between keyframes: cubic Hermite on the two images and their
  // rates, against rendering the time between, and against a linear blend.
  const Scene160 scene;
  const SceneRenderer& renderer = scene.renderer;
  const Trajectory trajectory({Scenario::mission});
  const double t0 = 1, dt = 5e-3;  // about 1.5 px of image motion
  const Pose a = pose_at(trajectory, t0), b = pose_at(trajectory, t0 + dt);
  cv::Mat L0, D0, L1, D1;
  renderer.render(a.R_world_cam, a.position, a.motion, L0, D0);
  renderer.render(b.R_world_cam, b.position, b.motion, L1, D1);
  for (const double s : {0.25, 0.5, 0.75}) {
    const Pose m = pose_at(trajectory, t0 + s * dt);
    cv::Mat L;
    renderer.render(m.R_world_cam, m.position, L);
    const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s) * dt, h11 = s * s * (s - 1) * dt;
    const cv::Mat cubic = h00 * L0 + (1 - h00) * L1 + h10 * D0 + h11 * D1, linear = (1 - s) * L0 + s * L1;
    EXPECT_LT(cv::norm(cubic, L), 0.6 * cv::norm(linear, L)) << s;
  }
}

}  // namespace
}  // namespace evalt::sim
