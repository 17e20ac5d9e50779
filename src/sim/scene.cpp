#include "evalt/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evalt/core/error.hpp"

namespace evalt::sim {
namespace {

constexpr double sky_intensity = 1.3;
constexpr double max_distance = 3000;

/// Seamless multi-scale noise on an n x n tile (n a power of two): white noise filtered in the
/// frequency domain, where convolution is periodic, by a sum of Gaussians of the given spatial
/// sigmas (texels) and amplitudes. Normalised to zero mean and unit deviation.
cv::Mat periodic_noise(std::mt19937_64& rng, int n, const std::vector<std::pair<double, double>>& octaves) {
  cv::Mat noise(n, n, CV_32F);
  std::normal_distribution<float> g(0, 1);
  for (int y = 0; y < n; ++y) {
    float* r = noise.ptr<float>(y);
    for (int x = 0; x < n; ++x) r[x] = g(rng);
  }
  cv::Mat spectrum;
  cv::dft(noise, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const double two_pi2 = 2 * std::numbers::pi * std::numbers::pi;
  for (int y = 0; y < n; ++y) {
    const double fy = (y <= n / 2 ? y : y - n) / static_cast<double>(n);
    auto* row = spectrum.ptr<cv::Vec2f>(y);
    for (int x = 0; x < n; ++x) {
      const double fx = (x <= n / 2 ? x : x - n) / static_cast<double>(n);
      const double f2 = fx * fx + fy * fy;
      double h = 0;
      for (const auto& [sigma, amplitude] : octaves) h += amplitude * sigma * std::exp(-two_pi2 * sigma * sigma * f2);
      row[x] *= static_cast<float>(h);
    }
  }
  cv::Mat tile;
  cv::dft(spectrum, tile, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  cv::Scalar mean, stddev;
  cv::meanStdDev(tile, mean, stddev);
  return (tile - mean[0]) / std::max(stddev[0], 1e-12);
}

/// Draws `draw(offset)` at the nine periodic copies a shape near the border can touch.
template <class Draw>
void draw_wrapped(int n, Draw&& draw) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) draw(cv::Point(dx * n, dy * n));
  }
}

std::vector<cv::Mat> mip_chain(const cv::Mat& base) {
  std::vector<cv::Mat> levels{base};
  while (levels.back().cols > 4 && levels.back().rows > 4) {
    cv::Mat next;
    cv::resize(levels.back(), next, cv::Size(levels.back().cols / 2, levels.back().rows / 2), 0, 0, cv::INTER_AREA);
    levels.push_back(next);
  }
  return levels;
}

/// Wraps texel coordinate i into [0, n): periodic, or mirrored (0 1 .. n-1 n-1 .. 1 0 0 1 ..).
int wrap(long long i, int n, bool mirror) {
  if (!mirror && (n & (n - 1)) == 0) return static_cast<int>(i & (n - 1));  // power of two
  if (!mirror) {
    const long long m = i % n;
    return static_cast<int>(m < 0 ? m + n : m);
  }
  const long long period = 2LL * n;
  long long m = i % period;
  if (m < 0) m += period;
  return static_cast<int>(m < n ? m : period - 1 - m);
}

float bilinear(const cv::Mat& img, double u, double v, bool mirror) {
  // u, v in texels of this level, texel centres at integers.
  const double fu = std::floor(u), fv = std::floor(v);
  const double a = u - fu, b = v - fv;
  const long long iu = static_cast<long long>(fu), iv = static_cast<long long>(fv);
  const int x0 = wrap(iu, img.cols, mirror), x1 = wrap(iu + 1, img.cols, mirror);
  const int y0 = wrap(iv, img.rows, mirror), y1 = wrap(iv + 1, img.rows, mirror);
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y1);
  return static_cast<float>((1 - b) * ((1 - a) * r0[x0] + a * r0[x1]) + b * ((1 - a) * r1[x0] + a * r1[x1]));
}

}  // namespace

float GroundTexture::Mip::sample(double x, double y, double footprint_m) const {
  const double lod =
      std::clamp(std::log2(std::max(footprint_m, 1e-9) / texel_m), 0.0, static_cast<double>(levels.size() - 1));
  const auto l0 = static_cast<std::size_t>(lod);
  const std::size_t l1 = std::min(l0 + 1, levels.size() - 1);
  const double f = lod - static_cast<double>(l0);
  // World (x = north, y = east) to texels: columns along east, rows along north.
  const double s0 = texel_m * static_cast<double>(1u << l0), s1 = texel_m * static_cast<double>(1u << l1);
  const float v0 = bilinear(levels[l0], y / s0 - 0.5, x / s0 - 0.5, mirror);
  if (f <= 0) return v0;
  const float v1 = bilinear(levels[l1], y / s1 - 0.5, x / s1 - 0.5, mirror);
  return static_cast<float>((1 - f) * v0 + f * v1);
}

GroundTexture::GroundTexture(Config config) {
  if (config.image) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*config.image, ec))
      throw InputError(config.image->string(), "cannot read the texture image: no such file");
    const cv::Mat img = cv::imread(config.image->string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) throw InputError(config.image->string(), "cannot read the texture image");
    if (!(config.image_metres_per_pixel > 0)) throw ConfigError("texture: metres per pixel must be > 0");
    cv::Mat f;
    img.convertTo(f, CV_32F, 1.0 / 255.0, 0.02);
    fine_.levels = mip_chain(f);
    fine_.texel_m = config.image_metres_per_pixel;
    fine_.mirror = true;
    has_coarse_ = false;
    return;
  }
  std::mt19937_64 rng(config.seed);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 1024;
  // Fine layer: 1024 texels of 2 cm (a 20.48 m tile); octaves from 4 cm to 2.5 m, then clumps
  // and pebbles, which give corners at every altitude.
  std::vector<std::pair<double, double>> octaves;
  double amplitude = 1.0;
  for (double sigma = 64; sigma >= 1; sigma /= 2) {
    octaves.emplace_back(sigma, amplitude / sigma);
    amplitude *= 0.75;
  }
  cv::Mat fine = periodic_noise(rng, n, octaves);
  for (int k = 0; k < 2500; ++k) {
    const cv::Point c(static_cast<int>(u(rng) * n), static_cast<int>(u(rng) * n));
    const float level = static_cast<float>((u(rng) - 0.5) * 8);
    const int r = 1 + static_cast<int>(u(rng) * 6);
    if (c.x > r && c.y > r && c.x < n - r && c.y < n - r) {
      cv::circle(fine, c, r, cv::Scalar(level), cv::FILLED, cv::LINE_AA);
    } else {
      draw_wrapped(n, [&](cv::Point o) { cv::circle(fine, c + o, r, cv::Scalar(level), cv::FILLED, cv::LINE_AA); });
    }
  }
  cv::Scalar mean, stddev;
  cv::meanStdDev(fine, mean, stddev);
  fine = (fine - mean[0]) / (4 * stddev[0]) + 0.5;  // ~[0, 1], mean 0.5
  cv::max(fine, 0.0, fine);
  cv::min(fine, 1.0, fine);
  fine_.levels = mip_chain(fine);
  fine_.texel_m = 0.02;

  // Coarse layer: 1024 texels of 0.5 m (a 512 m tile): fields of different brightness, roads,
  // soft variation.
  cv::Mat coarse(n, n, CV_32F, cv::Scalar(0.5));
  for (int k = 0; k < 60; ++k) {
    std::vector<cv::Point> quad;
    const cv::Point c(static_cast<int>(u(rng) * n), static_cast<int>(u(rng) * n));
    const double a0 = u(rng) * 6.28, size = 40 + u(rng) * 160;
    for (int j = 0; j < 4; ++j) {
      const double a = a0 + j * 1.5708 + (u(rng) - 0.5) * 0.5;
      quad.emplace_back(c + cv::Point(static_cast<int>(std::cos(a) * size), static_cast<int>(std::sin(a) * size)));
    }
    const float level = static_cast<float>(0.2 + 0.7 * u(rng));
    draw_wrapped(n, [&](cv::Point o) {
      std::vector<cv::Point> q = quad;
      for (auto& p : q) p += o;
      cv::fillConvexPoly(coarse, q, cv::Scalar(level), cv::LINE_AA);
    });
  }
  for (int k = 0; k < 6; ++k) {
    const cv::Point a(static_cast<int>(u(rng) * n), static_cast<int>(u(rng) * n));
    const double angle = u(rng) * 3.1416;
    const cv::Point d(static_cast<int>(std::cos(angle) * 3 * n), static_cast<int>(std::sin(angle) * 3 * n));
    draw_wrapped(n, [&](cv::Point o) {
      cv::line(coarse, a + o - d, a + o + d, cv::Scalar(0.85), 10, cv::LINE_AA);
    });  // 5 m roads
  }
  coarse += 0.08 * periodic_noise(rng, n, {{24.0, 1.0}});
  cv::max(coarse, 0.05, coarse);
  coarse_.levels = mip_chain(coarse);
  coarse_.texel_m = 0.5;
}

float GroundTexture::sample(double x, double y, double footprint_m) const {
  const float f = fine_.sample(x, y, footprint_m);
  if (!has_coarse_) return f;
  return coarse_.sample(x, y, footprint_m) * (0.35f + 1.3f * f);
}

SceneRenderer::SceneRenderer(const CameraModel& camera, const GroundTexture& texture, std::vector<Building> buildings)
    : camera_(camera), texture_(texture), buildings_(std::move(buildings)) {
  camera_.validate();
  const cv::Size size = camera_.resolution;
  rays_.resize(static_cast<std::size_t>(size.area()));
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      rays_[static_cast<std::size_t>(y * size.width + x)] = camera_.direction({x + 0.0, y + 0.0}).cast<float>();
    }
  }
  pixel_angle_ = 1.0 / std::sqrt(camera_.fx * camera_.fy);
}

float SceneRenderer::shade(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double& distance) const {
  distance = std::numeric_limits<double>::infinity();
  double t_ground = d.z() > 1e-9 ? -p.z() / d.z() : std::numeric_limits<double>::infinity();
  float intensity = static_cast<float>(sky_intensity);
  if (t_ground < max_distance) {
    const Eigen::Vector3d hit = p + t_ground * d;
    // The footprint of a pixel: its angular size at that distance, stretched by the slant.
    const double footprint = t_ground * pixel_angle_ / std::sqrt(std::max(d.z(), 0.02));
    intensity = texture_.sample(hit.x(), hit.y(), footprint);
    distance = t_ground;
  }
  for (const Building& b : buildings_) {
    // Slab test against the box [north] x [east] x [-height, 0].
    double t0 = 0, t1 = std::min(distance, max_distance);
    const double lo[3] = {b.north_min, b.east_min, -b.height}, hi[3] = {b.north_max, b.east_max, 0};
    int axis = -1;
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        if (p[k] < lo[k] || p[k] > hi[k]) miss = true;
        continue;
      }
      double a = (lo[k] - p[k]) / d[k], c = (hi[k] - p[k]) / d[k];
      if (a > c) std::swap(a, c);
      if (a > t0) {
        t0 = a;
        axis = k;
      }
      t1 = std::min(t1, c);
      if (t0 > t1) miss = true;
    }
    if (miss || axis < 0 || t0 >= distance) continue;
    const Eigen::Vector3d hit = p + t0 * d;
    // Walls show the detail texture in (along-wall, height) coordinates, the roof in (n, e).
    const double footprint = t0 * pixel_angle_ / std::sqrt(std::max(std::abs(d[axis]), 0.02));
    const double s = axis == 0 ? hit.y() : hit.x();
    const double r = axis == 2 ? hit.y() : hit.z();
    intensity = b.brightness * texture_.sample(axis == 2 ? hit.x() : s, r + 1000.0, footprint);
    distance = t0;
  }
  return intensity;
}

void SceneRenderer::render(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position,
                           cv::Mat& log_image) const {
  const cv::Size size = camera_.resolution;
  log_image.create(size, CV_32F);
  const Eigen::Matrix3f R = R_world_cam.cast<float>();
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* out = log_image.ptr<float>(y);
      for (int x = 0; x < size.width; ++x) {
        const Eigen::Vector3d d = (R * rays_[static_cast<std::size_t>(y * size.width + x)]).cast<double>();
        double distance;
        out[x] = std::log(shade(position, d, distance) + 1e-3f);
      }
    }
  });
}

double SceneRenderer::depth_at(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, double u,
                               double v) const {
  const cv::Size size = camera_.resolution;
  const int x = std::clamp(static_cast<int>(u * (size.width - 1)), 0, size.width - 1);
  const int y = std::clamp(static_cast<int>(v * (size.height - 1)), 0, size.height - 1);
  const Eigen::Vector3d d = R_world_cam * rays_[static_cast<std::size_t>(y * size.width + x)].cast<double>();
  double distance;
  shade(position, d, distance);
  return distance;
}

}  // namespace evalt::sim
