#include "evalt/sim/scene.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evalt/core/error.hpp"

// The texture reads are small and run three or four times per pixel and image: inlined into
// the pixel loop. The same arithmetic, so the same images.
#if defined(__GNUC__)
#define EVALT_HOT_INLINE [[gnu::always_inline]] inline
#else
#define EVALT_HOT_INLINE inline
#endif

namespace evalt::sim {
namespace {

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
  if (!mirror) {
    const long long m = i % n;
    return static_cast<int>(m < 0 ? m + n : m);
  }
  const long long period = 2LL * n;
  long long m = i % period;
  if (m < 0) m += period;
  return static_cast<int>(m < n ? m : period - 1 - m);
}

/// log2 of a positive normal number, within 1e-7 of std::log2 and continuous: the exponent,
/// then atanh's series on the mantissa taken into [1/sqrt 2, sqrt 2). Four times cheaper than
/// the library's, which matters at two calls per pixel and image.
inline double fast_log2(double x) {
  auto bits = std::bit_cast<std::uint64_t>(x);
  int exponent = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  bits = (bits & 0x000f'ffff'ffff'ffffull) | 0x3ff0'0000'0000'0000ull;  // mantissa in [1, 2)
  double m = std::bit_cast<double>(bits);
  if (m > std::numbers::sqrt2) {
    m *= 0.5;
    ++exponent;
  }
  const double s = (m - 1) / (m + 1), s2 = s * s;  // |s| <= 0.172
  constexpr double k = 2 / std::numbers::ln2;
  return exponent + s * k * (1 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7))));
}

}  // namespace

/// Texel centres at integer coordinates.
/// Rounds down: truncation corrected, cheaper than std::floor without SSE4.1.
inline long long floor_to_int(double v) {
  const auto i = static_cast<long long>(v);
  return i - (static_cast<double>(i) > v ? 1 : 0);
}

EVALT_HOT_INLINE float GroundTexture::Level::bilinear(double x_m, double y_m, float* gradient) const {
  // World (x = north, y = east) to texels: columns along east, rows along north; texel centres
  // at integer coordinates.
  const double u = y_m * texels_per_m - 0.5, v = x_m * texels_per_m - 0.5;
  const long long iu = floor_to_int(u), iv = floor_to_int(v);
  const auto a = static_cast<float>(u - static_cast<double>(iu)), b = static_cast<float>(v - static_cast<double>(iv));
  int x0, x1, y0, y1;
  if (power_of_two) {
    x0 = static_cast<int>(iu & (cols - 1)), x1 = static_cast<int>((iu + 1) & (cols - 1));
    y0 = static_cast<int>(iv & (rows - 1)), y1 = static_cast<int>((iv + 1) & (rows - 1));
  } else {
    x0 = wrap(iu, cols, mirror), x1 = wrap(iu + 1, cols, mirror);
    y0 = wrap(iv, rows, mirror), y1 = wrap(iv + 1, rows, mirror);
  }
  const float* r0 = texels + static_cast<std::size_t>(y0) * stride;
  const float* r1 = texels + static_cast<std::size_t>(y1) * stride;
  const float t00 = r0[x0], t10 = r0[x1], t01 = r1[x0], t11 = r1[x1];
  const float top = t00 + a * (t10 - t00), bottom = t01 + a * (t11 - t01);
  if (gradient) {
    // The bilinear surface's own slopes, per metre: d/dx along rows (v), d/dy along columns (u).
    const auto scale = static_cast<float>(texels_per_m);
    gradient[0] = (bottom - top) * scale;
    gradient[1] = ((t10 - t00) + b * ((t11 - t01) - (t10 - t00))) * scale;
  }
  return top + b * (bottom - top);
}

EVALT_HOT_INLINE float GroundTexture::Mip::sample(double x, double y, double lod, float* gradient) const {
  const double top = static_cast<double>(levels.size() - 1);
  const bool clamped = !(lod > 0 && lod < top);
  lod = std::clamp(lod, 0.0, top);
  const auto l0 = static_cast<std::size_t>(lod);
  const float v0 = levels[l0].bilinear(x, y, gradient);
  const auto f = static_cast<float>(lod - static_cast<double>(l0));
  if (!gradient) return f <= 0 ? v0 : v0 + f * (levels[l0 + 1].bilinear(x, y, nullptr) - v0);
  // With the gradient, also the change per octave of footprint (0 where the level is clamped).
  if (clamped) {
    gradient[2] = 0;
    return v0;
  }
  float g1[3];
  const float v1 = levels[l0 + 1].bilinear(x, y, g1);
  gradient[0] += f * (g1[0] - gradient[0]);
  gradient[1] += f * (g1[1] - gradient[1]);
  gradient[2] = v1 - v0;
  return v0 + f * (v1 - v0);
}

void GroundTexture::Mip::build(std::vector<cv::Mat> chain, double texel_m, bool mirror) {
  images = std::move(chain);
  levels.clear();
  for (std::size_t l = 0; l < images.size(); ++l) {
    const cv::Mat& m = images[l];
    const bool pow2 = !mirror && (m.cols & (m.cols - 1)) == 0 && (m.rows & (m.rows - 1)) == 0;
    levels.push_back(
        {m.ptr<float>(0), m.cols, m.rows, m.step1(), 1.0 / (texel_m * static_cast<double>(1u << l)), pow2, mirror});
  }
  log2_texel_m = std::log2(texel_m);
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
    fine_.build(mip_chain(f), config.image_metres_per_pixel, true);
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
    // One draw per statement, y before x: the order of a constructor's arguments is the compiler's.
    const int cy = static_cast<int>(u(rng) * n), cx = static_cast<int>(u(rng) * n);
    const cv::Point c(cx, cy);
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
  fine_.build(mip_chain(fine), 0.02, false);

  // Coarse layer: 1024 texels of 0.5 m (a 512 m tile): fields of different brightness, roads,
  // soft variation.
  cv::Mat coarse(n, n, CV_32F, cv::Scalar(0.5));
  for (int k = 0; k < 60; ++k) {
    std::vector<cv::Point> quad;
    const int cy = static_cast<int>(u(rng) * n), cx = static_cast<int>(u(rng) * n);
    const cv::Point c(cx, cy);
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
    const int ay = static_cast<int>(u(rng) * n), ax = static_cast<int>(u(rng) * n);
    const cv::Point a(ax, ay);
    const double angle = u(rng) * 3.1416;
    const cv::Point d(static_cast<int>(std::cos(angle) * 3 * n), static_cast<int>(std::sin(angle) * 3 * n));
    draw_wrapped(n, [&](cv::Point o) {
      cv::line(coarse, a + o - d, a + o + d, cv::Scalar(0.85), 10, cv::LINE_AA);
    });  // 5 m roads
  }
  coarse += 0.08 * periodic_noise(rng, n, {{24.0, 1.0}});
  cv::max(coarse, 0.05, coarse);
  coarse_.build(mip_chain(coarse), 0.5, false);
}

EVALT_HOT_INLINE float GroundTexture::sample(double x, double y, double footprint_m, float* gradient) const {
  // The level of detail: how many texels of the finest level one footprint covers, in octaves.
  return sample_octave(x, y, fast_log2(std::max(footprint_m, 1e-9)), gradient);
}

EVALT_HOT_INLINE float GroundTexture::sample_octave(double x, double y, double log2_footprint, float* gradient) const {
  const float f = fine_.sample(x, y, log2_footprint - fine_.log2_texel_m, gradient);
  if (!has_coarse_) return f;
  float gc[3];
  const float c = coarse_.sample(x, y, log2_footprint - coarse_.log2_texel_m, gradient ? gc : nullptr);
  if (gradient) {  // of the product c (0.35 + 1.3 f)
    for (int k = 0; k < 3; ++k) gradient[k] = gc[k] * (0.35f + 1.3f * f) + c * 1.3f * gradient[k];
  }
  return c * (0.35f + 1.3f * f);
}

void GroundTexture::sample_run(int n, const double* x, const double* y, const double* log2_footprint,
                               const bool* ground, float sky, float* intensity) const {
  // sample_octave's arithmetic, one layer after the other.
  for (int k = 0; k < n; ++k) {
    intensity[k] = ground[k] ? fine_.sample(x[k], y[k], log2_footprint[k] - fine_.log2_texel_m, nullptr) : sky;
  }
  if (!has_coarse_) return;
  for (int k = 0; k < n; ++k) {
    if (!ground[k]) continue;
    const float c = coarse_.sample(x[k], y[k], log2_footprint[k] - coarse_.log2_texel_m, nullptr);
    intensity[k] = c * (0.35f + 1.3f * intensity[k]);
  }
}

float GroundTexture::sample(double x, double y, double footprint_m) const { return sample(x, y, footprint_m, nullptr); }

float GroundTexture::sample(double x, double y, double footprint_m, Eigen::Vector3f& gradient) const {
  return sample(x, y, footprint_m, gradient.data());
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

EVALT_HOT_INLINE SceneRenderer::Hit SceneRenderer::shade(const Eigen::Vector3d& p, const Eigen::Vector3d& d,
                                                         bool gradient) const {
  Hit hit;
  const double t_ground = d.z() > 1e-9 ? -p.z() / d.z() : std::numeric_limits<double>::infinity();
  if (t_ground < max_distance_m) {
    const double x = p.x() + t_ground * d.x(), y = p.y() + t_ground * d.y();
    // The footprint of a pixel: its angular size at that distance, stretched by the slant.
    const double footprint = t_ground * pixel_angle_ / std::sqrt(std::max(d.z(), 0.02));
    hit.intensity = texture_.sample(x, y, footprint, gradient ? hit.gradient : nullptr);
    hit.distance = t_ground;
    hit.what = Hit::ground;
  }
  for (const Building& b : buildings_) {
    // Slab test against the box [north] x [east] x [-height, 0].
    double t0 = 0, t1 = std::min(hit.distance, max_distance_m);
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
    if (miss || axis < 0 || t0 >= hit.distance) continue;
    const Eigen::Vector3d at = p + t0 * d;
    // Walls show the detail texture in (along-wall, height) coordinates, the roof in (n, e).
    const double footprint = t0 * pixel_angle_ / std::sqrt(std::max(std::abs(d[axis]), 0.02));
    const double s = axis == 0 ? at.y() : at.x();
    const double r = axis == 2 ? at.y() : at.z();
    hit.intensity = b.brightness * texture_.sample(axis == 2 ? at.x() : s, r + 1000.0, footprint);
    hit.distance = t0;
    hit.what = Hit::building;
  }
  return hit;
}

/// ln x for the positive normal floats that shading gives, from fast_log2.
inline float fast_log(float x) { return static_cast<float>(std::numbers::ln2 * fast_log2(x)); }

float SceneRenderer::render_pixel(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, int x,
                                  int y) const {
  // The same arithmetic as render_rows', to the bit.
  const Eigen::Matrix3f R = R_world_cam.cast<float>();
  const Eigen::Vector3d d = (R * rays_[static_cast<std::size_t>(y * camera_.resolution.width + x)]).cast<double>();
  return fast_log(shade(position, d, false).intensity + 1e-3f);
}

void SceneRenderer::render(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position,
                           cv::Mat& log_image) const {
  log_image.create(camera_.resolution, CV_32F);
  render_rows(R_world_cam, position, log_image, cv::Range(0, camera_.resolution.height));
}

void SceneRenderer::render_rows(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position, cv::Mat& log_image,
                                cv::Range rows) const {
  const cv::Size size = camera_.resolution;
  CV_Assert(log_image.type() == CV_32F && log_image.size() == size && rows.start >= 0 && rows.end <= size.height);
  if (!buildings_.empty()) {
    render_rows(R_world_cam, position, nullptr, log_image, nullptr, rows);
    return;
  }
  // Over flat ground, shade's arithmetic in three passes over runs of a row: the ray's ground
  // point and footprint, the texture, the log. Per pixel, that work is one long chain of
  // divisions, a square root and dependent reads, which the core could overlap for hardly
  // two pixels at a time; in passes, each loop's pixels are independent. The same operations
  // in the same order: the same image, to the bit.
  const Eigen::Matrix3f R = R_world_cam.cast<float>();
  const Eigen::Vector3d p = position;
  const float sky = Hit{}.intensity;
  cv::parallel_for_(rows, [&](const cv::Range& rows) {
    constexpr int run = 64;
    double ground_x[run], ground_y[run], log2_footprint[run];
    bool ground[run];
    float intensity[run];
    for (int y = rows.start; y < rows.end; ++y) {
      float* out = log_image.ptr<float>(y);
      const Eigen::Vector3f* ray = &rays_[static_cast<std::size_t>(y) * static_cast<std::size_t>(size.width)];
      for (int x0 = 0; x0 < size.width; x0 += run) {
        const int n = std::min(run, size.width - x0);
        for (int k = 0; k < n; ++k) {
          const Eigen::Vector3d d = (R * ray[x0 + k]).cast<double>();
          const double t = d.z() > 1e-9 ? -p.z() / d.z() : std::numeric_limits<double>::infinity();
          ground[k] = t < max_distance_m;
          ground_x[k] = p.x() + t * d.x();
          ground_y[k] = p.y() + t * d.y();
          log2_footprint[k] = fast_log2(std::max(t * pixel_angle_ / std::sqrt(std::max(d.z(), 0.02)), 1e-9));
        }
        texture_.sample_run(n, ground_x, ground_y, log2_footprint, ground, sky, intensity);
        for (int k = 0; k < n; ++k) out[x0 + k] = fast_log(intensity[k] + 1e-3f);
      }
    }
  });
}

void SceneRenderer::render(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position,
                           const CameraMotion& motion, cv::Mat& log_image, cv::Mat& log_rate) const {
  log_image.create(camera_.resolution, CV_32F);
  log_rate.create(camera_.resolution, CV_32F);
  render_rows(R_world_cam, position, &motion, log_image, &log_rate, cv::Range(0, camera_.resolution.height));
}

void SceneRenderer::render_rows(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position,
                                const CameraMotion* motion, cv::Mat& log_image, cv::Mat* log_rate,
                                cv::Range rows) const {
  const cv::Size size = camera_.resolution;
  const Eigen::Matrix3f R = R_world_cam.cast<float>();
  cv::parallel_for_(rows, [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* out = log_image.ptr<float>(y);
      float* rate = log_rate ? log_rate->ptr<float>(y) : nullptr;
      for (int x = 0; x < size.width; ++x) {
        const Eigen::Vector3d d = (R * rays_[static_cast<std::size_t>(y * size.width + x)]).cast<double>();
        const Hit hit = shade(position, d, rate != nullptr);
        const float intensity = hit.intensity + 1e-3f;
        out[x] = fast_log(intensity);
        if (!rate) continue;
        if (hit.what == Hit::sky) {
          rate[x] = 0;  // uniform
        } else if (hit.what == Hit::building) {
          rate[x] = std::numeric_limits<float>::quiet_NaN();  // not modelled: interpolate linearly
        } else {
          // The ground point X = p + t d that the pixel sees moves as the camera does: with
          // d' = w x d and t = -p_z / d_z, t' = (-v_z - t d'_z) / d_z and X' = v + t' d + t d'.
          const Eigen::Vector3d d_dot = motion->angular_velocity.cross(d);
          const double t = hit.distance, t_dot = (-motion->velocity.z() - t * d_dot.z()) / d.z();
          const double x_dot = motion->velocity.x() + t_dot * d.x() + t * d_dot.x();
          const double y_dot = motion->velocity.y() + t_dot * d.y() + t * d_dot.y();
          // The footprint t angle / sqrt(d_z) drifts too, and with it the level of detail.
          const double octaves_dot = (t_dot / t - (d.z() > 0.02 ? 0.5 * d_dot.z() / d.z() : 0.0)) / std::numbers::ln2;
          // d ln(I + eps) / dt
          rate[x] = static_cast<float>(
              (hit.gradient[0] * x_dot + hit.gradient[1] * y_dot + hit.gradient[2] * octaves_dot) / intensity);
        }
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
  return shade(position, d, false).distance;
}

}  // namespace evalt::sim
