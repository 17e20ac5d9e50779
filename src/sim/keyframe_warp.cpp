#include "evalt/sim/keyframe_warp.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>

#include "evalt/core/error.hpp"
#include "evalt/sim/scene.hpp"

namespace evalt::sim {
namespace {

constexpr float nan = std::numeric_limits<float>::quiet_NaN();

/// Grid lines every `step` pixels from 0, and the last pixel.
std::vector<int> grid_lines(int size, int step) {
  std::vector<int> lines;
  for (int v = 0; v < size - 1; v += step) lines.push_back(v);
  lines.push_back(size - 1);
  return lines;
}

/// A render read between its pixels: Catmull-Rom (bicubic, 4x4 pixels), bilinear in the
/// outermost ring. Bilinear reads blur more: on the mission at 320x240 they made 23 % fewer
/// events than rendering every image, these 15 %.
struct RenderImage {
  const float* data;
  std::size_t stride;  // floats per row
  int last_x, last_y;  // the last column and row
  explicit RenderImage(const cv::Mat& m)
      : data(m.ptr<float>()), stride(m.step1()), last_x(m.cols - 1), last_y(m.rows - 1) {}
  // Inside, give or take the rounding of positions computed in float (a render's own pose
  // reprojects its edge pixels a hair outside).
  static constexpr float margin = 1e-3f;
  bool contains(float u, float v) const {  // NaN: false
    return u >= -margin && v >= -margin && u <= static_cast<float>(last_x) + margin &&
           v <= static_cast<float>(last_y) + margin;
  }
  /// Where all 4x4 pixels of the bicubic read lie inside, by `margin` or more.
  bool interior(float u, float v, float margin = 0) const {  // NaN: false
    return u >= 1 + margin && v >= 1 + margin && u < static_cast<float>(last_x - 1) - margin &&
           v < static_cast<float>(last_y - 1) - margin;
  }
  static void catmull_rom(float t, float* w) {
    const float t2 = t * t, t3 = t2 * t;
    w[0] = 0.5f * (-t3 + 2 * t2 - t);
    w[1] = 0.5f * (3 * t3 - 5 * t2 + 2);
    w[2] = 0.5f * (-3 * t3 + 4 * t2 + t);
    w[3] = 0.5f * (t3 - t2);
  }
  float read_interior(float u, float v) const {  // interior(u, v)
    const int x0 = static_cast<int>(u), y0 = static_cast<int>(v);
    float wx[4], wy[4];
    catmull_rom(u - static_cast<float>(x0), wx);
    catmull_rom(v - static_cast<float>(y0), wy);
    const float* r = data + static_cast<std::size_t>(y0 - 1) * stride + static_cast<std::size_t>(x0 - 1);
    float sum = 0;
    for (int k = 0; k < 4; ++k, r += stride) sum += wy[k] * (wx[0] * r[0] + wx[1] * r[1] + wx[2] * r[2] + wx[3] * r[3]);
    return sum;
  }
  float read(float u, float v) const {  // contains(u, v)
    u = std::clamp(u, 0.0f, static_cast<float>(last_x));
    v = std::clamp(v, 0.0f, static_cast<float>(last_y));
    if (interior(u, v)) return read_interior(u, v);
    const int x0 = std::min(static_cast<int>(u), last_x - 1), y0 = std::min(static_cast<int>(v), last_y - 1);
    const float a = u - static_cast<float>(x0), b = v - static_cast<float>(y0);
    const float* r0 = data + static_cast<std::size_t>(y0) * stride + static_cast<std::size_t>(x0);
    const float* r1 = r0 + stride;
    const float top = r0[0] + a * (r0[1] - r0[0]), bottom = r1[0] + a * (r1[1] - r1[0]);
    return top + b * (bottom - top);
  }
};

}  // namespace

KeyframeWarp::KeyframeWarp(const CameraModel& camera, const SceneRenderer& renderer, Config config)
    : camera_(camera), renderer_(renderer), config_(config) {
  if (config_.grid_px < 1 || !(config_.max_grid_error_px > 0)) throw ConfigError("KeyframeWarp: bad grid");
  const cv::Size size = camera_.resolution;
  if (size.width < 2 || size.height < 2) throw ConfigError("KeyframeWarp: the image must be at least 2x2");
  node_x_ = grid_lines(size.width, config_.grid_px);
  node_y_ = grid_lines(size.height, config_.grid_px);
  for (const int y : node_y_) {
    for (const int x : node_x_) node_rays_.push_back(camera_.direction({x + 0.0, y + 0.0}));
  }
  for (std::size_t j = 0; j + 1 < node_y_.size(); ++j) {
    for (std::size_t i = 0; i + 1 < node_x_.size(); ++i) {
      centre_rays_.push_back(
          camera_.direction({0.5 * (node_x_[i] + node_x_[i + 1]), 0.5 * (node_y_[j] + node_y_[j + 1])}));
    }
  }
  map_a_.resize(node_rays_.size());
  map_b_.resize(node_rays_.size());
}

cv::Point2f KeyframeWarp::source(const Eigen::Vector3d& d, const Eigen::Vector3d& p, const RenderedView& view) const {
  // The renderer's test for the ground, so that what it draws as sky is never reprojected.
  if (!(d.z() > 1e-9)) return {nan, nan};
  const double t = -p.z() / d.z();
  if (!(t < SceneRenderer::max_distance_m)) return {nan, nan};
  const Eigen::Vector3d q = view.R_world_cam.transpose() * (p + t * d - view.position);
  // Behind that render's camera, or beyond the ground it drew (its sky).
  if (!(q.z() > 1e-6) || !(q.norm() < SceneRenderer::max_distance_m)) return {nan, nan};
  const cv::Point2d px = camera_.project(q);
  return {static_cast<float>(px.x), static_cast<float>(px.y)};
}

void KeyframeWarp::warp(const RenderedView& a, const RenderedView& b, double s, const Eigen::Matrix3d& R_world_cam,
                        const Eigen::Vector3d& position, cv::Mat& log_image) {
  const cv::Size size = camera_.resolution;
  CV_Assert(a.log_image.type() == CV_32F && a.log_image.size() == size && b.log_image.type() == CV_32F &&
            b.log_image.size() == size);
  log_image.create(size, CV_32F);
  for (std::size_t n = 0; n < node_rays_.size(); ++n) {
    const Eigen::Vector3d d = R_world_cam * node_rays_[n];
    map_a_[n] = source(d, position, a);
    map_b_[n] = source(d, position, b);
  }
  const auto wa = static_cast<float>(1 - s), wb = static_cast<float>(s);
  const auto cols = node_x_.size();
  const auto blocks_y = static_cast<int>(node_y_.size() - 1);
  const RenderImage image_a(a.log_image), image_b(b.log_image);
  std::atomic<std::int64_t> rendered{0};
  cv::parallel_for_(cv::Range(0, blocks_y), [&](const cv::Range& range) {
    std::int64_t rendered_here = 0;
    for (int j = range.start; j < range.end; ++j) {
      const int y_begin = node_y_[j], y_end = node_y_[j + 1] + (j + 1 == blocks_y ? 1 : 0);
      const auto y_span = static_cast<float>(node_y_[j + 1] - node_y_[j]);
      for (std::size_t i = 0; i + 1 < cols; ++i) {
        const int x_begin = node_x_[i], x_end = node_x_[i + 1] + (i + 2 == cols ? 1 : 0);
        const auto x_span = static_cast<float>(node_x_[i + 1] - node_x_[i]);
        const std::size_t n00 = static_cast<std::size_t>(j) * cols + i, n10 = n00 + 1, n01 = n00 + cols, n11 = n01 + 1;
        // Interpolable where the four corners and the centre meet the ground in both renders,
        // and the centre lies where the corners' bilinear blend puts it.
        bool interpolable = true;
        const Eigen::Vector3d centre = R_world_cam * centre_rays_[static_cast<std::size_t>(j) * (cols - 1) + i];
        for (const auto* map : {&map_a_, &map_b_}) {
          const std::vector<cv::Point2f>& m = *map;
          const cv::Point2f exact = source(centre, position, map == &map_a_ ? a : b);
          const cv::Point2f blend = 0.25f * (m[n00] + m[n10] + m[n01] + m[n11]);
          const float error = std::hypot(exact.x - blend.x, exact.y - blend.y);
          if (!(error <= static_cast<float>(config_.max_grid_error_px))) interpolable = false;  // NaN too
        }
        // A bilinear blend of the corners stays inside the quadrilateral they span, so the
        // block reads inside a render wherever its corners do.
        const auto all_corners = [&](const std::vector<cv::Point2f>& m, auto&& inside) {
          return interpolable && inside(m[n00]) && inside(m[n10]) && inside(m[n01]) && inside(m[n11]);
        };
        const auto in_a = [&](cv::Point2f p) { return image_a.contains(p.x, p.y); };
        const auto in_b = [&](cv::Point2f p) { return image_b.contains(p.x, p.y); };
        // With a margin: a position between corners exactly on the edge can round an ulp outside.
        const auto interior_a = [&](cv::Point2f p) { return image_a.interior(p.x, p.y, RenderImage::margin); };
        const auto interior_b = [&](cv::Point2f p) { return image_b.interior(p.x, p.y, RenderImage::margin); };
        const bool inside_a = all_corners(map_a_, in_a), inside_b = all_corners(map_b_, in_b);
        const bool interior = all_corners(map_a_, interior_a) && all_corners(map_b_, interior_b);
        for (int y = y_begin; y < y_end; ++y) {
          float* out = log_image.ptr<float>(y);
          if (!interpolable) {
            for (int x = x_begin; x < x_end; ++x) out[x] = renderer_.render_pixel(R_world_cam, position, x, y);
            rendered_here += x_end - x_begin;
            continue;
          }
          // This row's ends of the block in each render, then a constant step per pixel.
          const float fy = static_cast<float>(y - y_begin) / y_span;
          const cv::Point2f la = map_a_[n00] + fy * (map_a_[n01] - map_a_[n00]);
          const cv::Point2f lb = map_b_[n00] + fy * (map_b_[n01] - map_b_[n00]);
          const cv::Point2f da = (map_a_[n10] + fy * (map_a_[n11] - map_a_[n10]) - la) / x_span;
          const cv::Point2f db = (map_b_[n10] + fy * (map_b_[n11] - map_b_[n10]) - lb) / x_span;
          if (interior) {
            // The usual case: a blend of two bicubic reads, no test per pixel.
            for (int x = x_begin; x < x_end; ++x) {
              const auto k = static_cast<float>(x - x_begin);
              out[x] = wa * image_a.read_interior(la.x + k * da.x, la.y + k * da.y) +
                       wb * image_b.read_interior(lb.x + k * db.x, lb.y + k * db.y);
            }
            continue;
          }
          if (inside_a && inside_b) {
            for (int x = x_begin; x < x_end; ++x) {
              const auto k = static_cast<float>(x - x_begin);
              out[x] = wa * image_a.read(la.x + k * da.x, la.y + k * da.y) +
                       wb * image_b.read(lb.x + k * db.x, lb.y + k * db.y);
            }
            continue;
          }
          for (int x = x_begin; x < x_end; ++x) {
            const auto k = static_cast<float>(x - x_begin);
            const float ua = la.x + k * da.x, va = la.y + k * da.y, ub = lb.x + k * db.x, vb = lb.y + k * db.y;
            const bool in_a = image_a.contains(ua, va), in_b = image_b.contains(ub, vb);
            if (in_a && in_b) {
              out[x] = wa * image_a.read(ua, va) + wb * image_b.read(ub, vb);
            } else if (in_a || in_b) {
              out[x] = in_a ? image_a.read(ua, va) : image_b.read(ub, vb);
            } else {
              out[x] = renderer_.render_pixel(R_world_cam, position, x, y);
              ++rendered_here;
            }
          }
        }
      }
    }
    rendered += rendered_here;
  });
  pixels_ += static_cast<std::int64_t>(size.area());
  rendered_pixels_ += rendered.load();
}

}  // namespace evalt::sim
