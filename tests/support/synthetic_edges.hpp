#pragma once
// Synthetic edge images with exactly known motion, for the flow tests and benchmarks.
//
// A scene of line segments and blobs lives in continuous pixel coordinates; an image is the
// scene seen through an affine warp (translation, rotation, scale), rendered anti-aliased with
// sub-pixel precision on a zero background, the way an edge image looks after accumulation.
// Warping the geometry, not the pixels, makes the true displacement of every point exact.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace evalt::test {

struct EdgeScene {
  struct Segment {
    cv::Point2d a, b;
    int intensity, thickness;
  };
  struct Blob {
    cv::Point2d c;
    double radius;
    int intensity;
  };
  std::vector<Segment> segments;
  std::vector<Blob> blobs;
};

/// Maps a point of the reference image to the warped image: about `centre`, rotate by
/// `angle_deg`, scale by `scale`, then translate by `shift`.
inline cv::Matx23d make_warp(cv::Point2d shift, double angle_deg = 0, double scale = 1,
                             cv::Point2d centre = {320, 240}) {
  const double a = angle_deg * std::numbers::pi / 180.0, c = std::cos(a) * scale, s = std::sin(a) * scale;
  return {c, -s, centre.x - c * centre.x + s * centre.y + shift.x,
          s, c,  centre.y - s * centre.x - c * centre.y + shift.y};
}

inline cv::Point2d apply(const cv::Matx23d& w, cv::Point2d p) {
  return {w(0, 0) * p.x + w(0, 1) * p.y + w(0, 2), w(1, 0) * p.x + w(1, 1) * p.y + w(1, 2)};
}

/// Renders `scene` through `warp` into a CV_8UC1 image of `size`.
inline cv::Mat render(const EdgeScene& scene, cv::Size size, const cv::Matx23d& warp = make_warp({0, 0})) {
  constexpr int bits = 8;  // sub-pixel precision of cv::line: 1/256 px
  const auto fixed = [&](cv::Point2d p) {
    const cv::Point2d q = apply(warp, p);
    return cv::Point(static_cast<int>(std::lround(q.x * (1 << bits))),
                     static_cast<int>(std::lround(q.y * (1 << bits))));
  };
  const double scale = std::sqrt(std::abs(warp(0, 0) * warp(1, 1) - warp(0, 1) * warp(1, 0)));
  cv::Mat image(size, CV_8UC1, cv::Scalar(0));
  for (const auto& s : scene.segments) {
    cv::line(image, fixed(s.a), fixed(s.b), cv::Scalar(s.intensity), s.thickness, cv::LINE_AA, bits);
  }
  for (const auto& b : scene.blobs) {
    cv::circle(image, fixed(b.c), static_cast<int>(std::lround(b.radius * scale * (1 << bits))),
               cv::Scalar(b.intensity), cv::FILLED, cv::LINE_AA, bits);
  }
  return image;
}

/// Random segments (5..40 px) and blobs over `size` plus a margin, added until the rendered
/// reference image has `fill` of its pixels non-zero (0.05..0.20 is what slices look like).
inline EdgeScene random_edge_scene(cv::Size size, double fill, unsigned seed, double margin = 60) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-margin, size.width + margin), uy(-margin, size.height + margin);
  std::uniform_real_distribution<double> angle(0, 2 * std::numbers::pi), length(5, 40), unit(0, 1);
  EdgeScene scene;
  const double pixels = static_cast<double>(size.area());
  for (;;) {
    for (int k = 0; k < 40; ++k) {
      const cv::Point2d a(ux(rng), uy(rng));
      const double l = length(rng), t = angle(rng);
      scene.segments.push_back({a, a + cv::Point2d(std::cos(t) * l, std::sin(t) * l),
                                100 + static_cast<int>(rng() % 156), 1 + static_cast<int>(rng() % 2)});
      if (k % 4 == 0) {
        scene.blobs.push_back({{ux(rng), uy(rng)}, 1.0 + 2.0 * unit(rng), 100 + static_cast<int>(rng() % 156)});
      }
    }
    if (cv::countNonZero(render(scene, size)) >= fill * pixels) return scene;
  }
}

}  // namespace evalt::test
