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
#include <opencv2/core/hal/intrin.hpp>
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

/// Halved down to one texel, the mean: a footprint beyond the coarsest level then sees the
/// average, and the kernel's coordinates at that level stay small whatever the texel size.
std::vector<cv::Mat> mip_chain(const cv::Mat& base) {
  std::vector<cv::Mat> levels{base};
  while (levels.back().cols > 1 || levels.back().rows > 1) {
    const cv::Mat& last = levels.back();
    cv::Mat next;
    cv::resize(last, next, cv::Size(std::max(1, last.cols / 2), std::max(1, last.rows / 2)), 0, 0, cv::INTER_AREA);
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

// The renderer's vector kernel over flat ground: four pixels at a time in float, with OpenCV's
// universal intrinsics (SSE2 and NEON, or plain C++ where a CPU has neither), with each pixel's
// time derivative where asked. The per-pixel double arithmetic above stays for buildings (their
// rates included) and depth_at.
using cv::v_float32x4;
using cv::v_int32x4;

/// A level's tables for each of four lanes.
struct LevelLanes {
  v_float32x4 scale, origin_u, origin_v, inv_period_u, inv_period_v;
  v_int32x4 period_u, period_v, fold_u, fold_v, offset, stride;
};

/// One mip seen from one position: its level tables and, per level, the position's own texel
/// coordinates reduced to the tile's period, so that a ground point's coordinates stay small
/// and float resolves a thousandth of a texel wherever the flight goes.
struct MipPose {
  const float* atlas = nullptr;
  const float *scale = nullptr, *inv_period_u = nullptr, *inv_period_v = nullptr;
  const int *period_u = nullptr, *period_v = nullptr, *fold_u = nullptr, *fold_v = nullptr, *offset = nullptr,
            *stride = nullptr;
  float top = 0;  // the coarsest level
  int top_level = 0;
  float log2_texel_m = 0;
  bool power_of_two = false;  // every level
  alignas(16) float origin_u[32] = {}, origin_v[32] = {};
  LevelLanes level[32];  // the same, per level, in every lane
};

/// `Mip` is GroundTexture's (private: deduced, not named).
template <class Mip>
MipPose mip_pose(const Mip& mip, double north, double east) {
  static_assert(Mip::max_levels == 32, "MipPose holds 32 levels");
  MipPose m;
  const auto& t = mip.tables;
  m.atlas = mip.atlas.data();
  m.scale = t.scale.data();
  m.inv_period_u = t.inv_period_u.data();
  m.inv_period_v = t.inv_period_v.data();
  m.period_u = t.period_u.data();
  m.period_v = t.period_v.data();
  m.fold_u = t.fold_u.data();
  m.fold_v = t.fold_v.data();
  m.offset = t.offset.data();
  m.stride = t.stride.data();
  m.top_level = static_cast<int>(mip.levels.size()) - 1;
  m.top = static_cast<float>(m.top_level);
  m.log2_texel_m = static_cast<float>(mip.log2_texel_m);
  m.power_of_two = mip.levels.front().power_of_two;  // every level's (Mip::build)
  const auto reduce = [](double texel, double period) {
    const double r = texel - period * std::floor(texel / period);
    return std::isfinite(r) ? static_cast<float>(r) : 0.0f;  // r is within the period
  };
  for (std::size_t l = 0; l < mip.levels.size(); ++l) {
    // Texel centres at integer coordinates: columns along east, rows along north.
    m.origin_u[l] = reduce(east * mip.levels[l].texels_per_m - 0.5, t.period_u[l]);
    m.origin_v[l] = reduce(north * mip.levels[l].texels_per_m - 0.5, t.period_v[l]);
    LevelLanes& lanes = m.level[l];
    lanes.scale = cv::v_setall_f32(t.scale[l]);
    lanes.origin_u = cv::v_setall_f32(m.origin_u[l]);
    lanes.origin_v = cv::v_setall_f32(m.origin_v[l]);
    lanes.inv_period_u = cv::v_setall_f32(t.inv_period_u[l]);
    lanes.inv_period_v = cv::v_setall_f32(t.inv_period_v[l]);
    lanes.period_u = cv::v_setall_s32(t.period_u[l]);
    lanes.period_v = cv::v_setall_s32(t.period_v[l]);
    lanes.fold_u = cv::v_setall_s32(t.fold_u[l]);
    lanes.fold_v = cv::v_setall_s32(t.fold_v[l]);
    lanes.offset = cv::v_setall_s32(t.offset[l]);
    lanes.stride = cv::v_setall_s32(t.stride[l]);
  }
  return m;
}

/// i modulo `period`, in [0, period), for |i| < 2^24.
inline v_int32x4 reduce_lanes(const v_int32x4& i, const v_int32x4& period, const v_float32x4& inv_period) {
  v_int32x4 m = i - cv::v_floor(cv::v_cvt_f32(i) * inv_period) * period;
  m += period & (m < cv::v_setzero_s32());
  m -= period & (m >= period);
  return m;
}

/// A mirrored tile runs 0 1 .. n-1 n-1 .. 1 0 over its period of 2n: folded at n.
inline v_int32x4 fold_lanes(const v_int32x4& m, const v_int32x4& period, const v_int32x4& fold) {
  return cv::v_select(m < fold, m, period - cv::v_setall_s32(1) - m);
}

/// Neighbouring pixels mostly share a level: its tables broadcast, else gathered per lane.
/// The same values either way.
inline LevelLanes level_lanes(const MipPose& m, const v_int32x4& l) {
  const int first = l.get0();
  if (cv::v_check_all(l == cv::v_setall_s32(first))) return m.level[first];
  LevelLanes t;
  t.scale = cv::v_lut(m.scale, l);
  t.origin_u = cv::v_lut(m.origin_u, l);
  t.origin_v = cv::v_lut(m.origin_v, l);
  t.inv_period_u = cv::v_lut(m.inv_period_u, l);
  t.inv_period_v = cv::v_lut(m.inv_period_v, l);
  t.period_u = cv::v_lut(m.period_u, l);
  t.period_v = cv::v_lut(m.period_v, l);
  t.fold_u = cv::v_lut(m.fold_u, l);
  t.fold_v = cv::v_lut(m.fold_v, l);
  t.offset = cv::v_lut(m.offset, l);
  t.stride = cv::v_lut(m.stride, l);
  return t;
}

/// Where Level::bilinear reads for four ground points (metres from the camera), each at its
/// own level `l`: the atlas indices of the texels (t00, t10, t01, t11, `corner_stride` apart)
/// and the weights along u and v. `power_of_two`: a periodic tile of 2^n texels, wrapped with
/// masks.
template <bool power_of_two>
inline void bilinear_taps(const MipPose& m, const v_int32x4& l, const v_float32x4& north, const v_float32x4& east,
                          int* index, int corner_stride, float* a_out, float* b_out, float* scale_out) {
  const LevelLanes t = level_lanes(m, l);
  if (scale_out) cv::v_store(scale_out, t.scale);
  // Within reduce_lanes' reach whatever the pose (ground points are within 3 km and levels
  // coarse enough to keep coordinates small; only a pose not a rotation goes beyond).
  const v_float32x4 reach = cv::v_setall_f32(16777216.0f), no_reach = cv::v_setall_f32(-16777216.0f);
  const v_float32x4 u = cv::v_min(cv::v_max(cv::v_fma(east, t.scale, t.origin_u), no_reach), reach);
  const v_float32x4 v = cv::v_min(cv::v_max(cv::v_fma(north, t.scale, t.origin_v), no_reach), reach);
  const v_int32x4 iu = cv::v_floor(u), iv = cv::v_floor(v);
  cv::v_store(a_out, u - cv::v_cvt_f32(iu));
  cv::v_store(b_out, v - cv::v_cvt_f32(iv));
  if constexpr (power_of_two) {  // the texel's quad holds all four (Level::texel)
    const v_int32x4 x0 = iu & (t.period_u - cv::v_setall_s32(1)), y0 = iv & (t.period_v - cv::v_setall_s32(1));
    cv::v_store(index, t.offset + y0 * t.stride + (x0 << 2));
    return;
  }
  const v_int32x4 one = cv::v_setall_s32(1), zero = cv::v_setzero_s32();
  const v_int32x4 u0 = reduce_lanes(iu, t.period_u, t.inv_period_u), v0 = reduce_lanes(iv, t.period_v, t.inv_period_v);
  v_int32x4 u1 = u0 + one, v1 = v0 + one;
  u1 = cv::v_select(u1 == t.period_u, zero, u1);
  v1 = cv::v_select(v1 == t.period_v, zero, v1);
  const v_int32x4 x0 = fold_lanes(u0, t.period_u, t.fold_u), x1 = fold_lanes(u1, t.period_u, t.fold_u);
  const v_int32x4 r0 = t.offset + fold_lanes(v0, t.period_v, t.fold_v) * t.stride;
  const v_int32x4 r1 = t.offset + fold_lanes(v1, t.period_v, t.fold_v) * t.stride;
  cv::v_store(index, r0 + x0);
  cv::v_store(index + corner_stride, r0 + x1);
  cv::v_store(index + 2 * corner_stride, r1 + x0);
  cv::v_store(index + 3 * corner_stride, r1 + x1);
}

/// fast_log2 for four positive normal floats (within 4e-6 of log2 for |log2 x| < 32).
inline v_float32x4 fast_log2_lanes(const v_float32x4& x) {
  const v_int32x4 bits = cv::v_reinterpret_as_s32(x);
  v_int32x4 exponent = (bits >> 23) - cv::v_setall_s32(127);
  v_float32x4 m = cv::v_reinterpret_as_f32((bits & cv::v_setall_s32(0x007fffff)) | cv::v_setall_s32(0x3f800000));
  const v_float32x4 one = cv::v_setall_f32(1.0f);
  const v_float32x4 high = m > cv::v_setall_f32(std::numbers::sqrt2_v<float>);
  m = cv::v_select(high, m * cv::v_setall_f32(0.5f), m);
  exponent -= cv::v_reinterpret_as_s32(high);  // a true mask is -1
  const v_float32x4 s = (m - one) / (m + one), s2 = s * s;
  const v_float32x4 series =
      one + s2 * (cv::v_setall_f32(1.0f / 3) + s2 * (cv::v_setall_f32(1.0f / 5) + s2 * cv::v_setall_f32(1.0f / 7)));
  return cv::v_cvt_f32(exponent) + s * cv::v_setall_f32(static_cast<float>(2 / std::numbers::ln2)) * series;
}

/// One pose over flat ground, as the kernel reads it.
struct GroundPose {
  float R[9];         // world from camera, row-major
  float height_down;  // the camera's z (NED): minus its height above the ground
  float velocity[3];  // NED, m/s, and the angular velocity in the world, rad/s: for the rate
  float angular_velocity[3];
  float pixel_angle;
  float sky;
  float max_distance;
  MipPose fine, coarse;
  bool has_coarse;
};

/// The kernel's scratch for one run of up to 64 pixels of a row: per layer and level (two
/// levels, for the trilinear blend), the texels to read and their weights.
struct GroundRun {
  static constexpr int pixels = 64;
  alignas(16) int index[4][4][pixels];  // [2 layer + level][corner][pixel]; corner 0 of a quad
  alignas(16) float a[4][pixels], b[4][pixels];
  alignas(16) float blend[2][pixels];                              // per layer: the weight of its second level
  alignas(16) float ground[pixels];                                // a mask
  alignas(16) float north[pixels], east[pixels], octaves[pixels];  // the ground point; log2 of the footprint
  bool second[2][pixels / 4];                                      // per layer and group of four: a lane blends
  // With the rate only: how fast the ground point and its footprint move; per layer and level,
  // texels per metre; per layer, a mask of the lanes whose level of detail is not clamped.
  alignas(16) float north_dot[pixels], east_dot[pixels], octaves_dot[pixels];
  alignas(16) float scale[4][pixels];
  alignas(16) float unclamped[2][pixels];
};

/// log(intensity + 1e-3) of n <= 64 pixels whose camera-frame rays are `rays` (x, y, z packed
/// per pixel), in three passes, as each pixel's work is one long chain of dependent steps ending
/// in reads from anywhere in the texture: the ground points and footprints, where each layer
/// reads, then the reads and blends (each pass's groups independent of one another, so that
/// the core overlaps many). Each lane's value depends on
/// that lane alone: one pixel alone is the same to the bit. `with_rate`: also the time derivative
/// of each log intensity into `rate` (as render_rows' double shading has it), the image the same.
template <bool with_rate>
void ground_run(const GroundPose& g, const float* rays, int n, float* out, float* rate, GroundRun& s) {
  const int groups = (n + 3) / 4, layers = g.has_coarse ? 2 : 1;
  const MipPose* mips[2] = {&g.fine, &g.coarse};
  const v_float32x4 zero = cv::v_setzero_f32();
  for (int q = 0; q < groups; ++q) {
    const int k = 4 * q;
    v_float32x4 rx, ry, rz;
    if (k + 4 <= n) {
      cv::v_load_deinterleave(rays + 3 * k, rx, ry, rz);
    } else {  // the last pixel repeated
      alignas(16) float tail[12];
      for (int j = 0; j < 4; ++j) std::copy_n(rays + 3 * std::min(k + j, n - 1), 3, tail + 3 * j);
      cv::v_load_deinterleave(tail, rx, ry, rz);
    }
    const auto world = [&](int i) {
      return cv::v_fma(cv::v_setall_f32(g.R[i]), rx,
                       cv::v_fma(cv::v_setall_f32(g.R[i + 1]), ry, cv::v_setall_f32(g.R[i + 2]) * rz));
    };
    const v_float32x4 dx = world(0), dy = world(3), dz = world(6);
    const v_float32x4 t = cv::v_setall_f32(-g.height_down) / dz;
    // Ground ahead of the camera and nearer than the horizon cut; whatever else (the sky, a ray
    // not finite) reads texel 0 of each layer and shows the sky.
    const v_float32x4 ground =
        (dz > cv::v_setall_f32(1e-9f)) & (t >= zero) & (t < cv::v_setall_f32(g.max_distance)) & (dx == dx) & (dy == dy);
    cv::v_store(s.ground + k, ground);
    const v_float32x4 distance = cv::v_select(ground, t, zero);
    // Not ground: 0 (a ray not finite would give NaN, and a NaN no index).
    cv::v_store(s.north + k, cv::v_select(ground, distance * dx, zero));
    cv::v_store(s.east + k, cv::v_select(ground, distance * dy, zero));
    // The footprint of a pixel: its angular size at that distance, stretched by the slant.
    const v_float32x4 slant = cv::v_select(ground, cv::v_max(dz, cv::v_setall_f32(0.02f)), cv::v_setall_f32(1.0f));
    const v_float32x4 footprint = distance * cv::v_setall_f32(g.pixel_angle) / cv::v_sqrt(slant);
    cv::v_store(s.octaves + k, fast_log2_lanes(cv::v_max(footprint, cv::v_setall_f32(1e-9f))));
    if constexpr (with_rate) {
      // The ground point X = p + t d moves as the camera does: with d' = w x d and
      // t = -p_z / d_z, t' = (-v_z - t d'_z) / d_z and X' = v + t' d + t d'; the footprint
      // t angle / sqrt(d_z) drifts too, and with it the level of detail.
      const auto w = [&](int i) { return cv::v_setall_f32(g.angular_velocity[i]); };
      const auto v = [&](int i) { return cv::v_setall_f32(g.velocity[i]); };
      const v_float32x4 ddx = w(1) * dz - w(2) * dy, ddy = w(2) * dx - w(0) * dz, ddz = w(0) * dy - w(1) * dx;
      const v_float32x4 dz_ground = cv::v_select(ground, dz, cv::v_setall_f32(1.0f));
      const v_float32x4 t_dot = (zero - v(2) - distance * ddz) / dz_ground;
      cv::v_store(s.north_dot + k, cv::v_select(ground, v(0) + t_dot * dx + distance * ddx, zero));
      cv::v_store(s.east_dot + k, cv::v_select(ground, v(1) + t_dot * dy + distance * ddy, zero));
      const v_float32x4 steep = dz > cv::v_setall_f32(0.02f);
      const v_float32x4 tilt_dot = cv::v_select(steep, cv::v_setall_f32(0.5f) * ddz / dz_ground, zero);
      const v_float32x4 octaves_dot = (t_dot / cv::v_select(ground, distance, cv::v_setall_f32(1.0f)) - tilt_dot) *
                                      cv::v_setall_f32(static_cast<float>(1 / std::numbers::ln2));
      // A camera at the ground's level sees it at distance 0, where the level of detail is clamped
      // (off the ground the distance is 0 too).
      cv::v_store(s.octaves_dot + k, cv::v_select(distance > zero, octaves_dot, zero));
    }
  }
  for (int layer = 0; layer < layers; ++layer) {
    const MipPose& m = *mips[layer];
    const auto taps = m.power_of_two ? bilinear_taps<true> : bilinear_taps<false>;
    for (int q = 0; q < groups; ++q) {
      const int k = 4 * q;
      const v_float32x4 north = cv::v_load(s.north + k), east = cv::v_load(s.east + k);
      // Trilinear: the two levels around the level of detail (octaves above level 0).
      const v_float32x4 top = cv::v_setall_f32(m.top);
      const v_float32x4 unclamped_lod = cv::v_load(s.octaves + k) - cv::v_setall_f32(m.log2_texel_m);
      const v_float32x4 lod = cv::v_min(cv::v_max(unclamped_lod, zero), top);
      const v_int32x4 l0 = cv::v_trunc(lod);
      const v_float32x4 f = lod - cv::v_cvt_f32(l0);
      cv::v_store(s.blend[layer] + k, f);
      taps(m, l0, north, east, &s.index[2 * layer][0][k], GroundRun::pixels, s.a[2 * layer] + k, s.b[2 * layer] + k,
           with_rate ? s.scale[2 * layer] + k : nullptr);
      s.second[layer][q] = cv::v_check_any(f > zero);
      if constexpr (with_rate) {
        // Within the mip the value changes per octave by the difference of the two levels.
        const v_float32x4 inside = (unclamped_lod > zero) & (unclamped_lod < top);
        cv::v_store(s.unclamped[layer] + k, inside);
        s.second[layer][q] = s.second[layer][q] || cv::v_check_any(inside);
      }
      if (s.second[layer][q]) {
        const v_int32x4 l1 = cv::v_min(l0 + cv::v_setall_s32(1), cv::v_setall_s32(m.top_level));
        taps(m, l1, north, east, &s.index[2 * layer + 1][0][k], GroundRun::pixels, s.a[2 * layer + 1] + k,
             s.b[2 * layer + 1] + k, with_rate ? s.scale[2 * layer + 1] + k : nullptr);
      }
    }
  }
  for (int q = 0; q < groups; ++q) {
    const int k = 4 * q;
    // A level's value, and with the rate its slopes along north and east, per metre.
    struct Sample {
      v_float32x4 value, north, east;
    };
    const auto bilinear = [&](int slot) {
      const MipPose& m = *mips[slot / 2];
      const int* index = s.index[slot][0] + k;
      v_float32x4 t00, t10, t01, t11;
      if (m.power_of_two) {
        // Named: OpenCV's plain C++ fallback takes the first by non-const reference.
        v_float32x4 q0 = cv::v_load(m.atlas + index[0]), q1 = cv::v_load(m.atlas + index[1]);
        v_float32x4 q2 = cv::v_load(m.atlas + index[2]), q3 = cv::v_load(m.atlas + index[3]);
        cv::v_transpose4x4(q0, q1, q2, q3, t00, t10, t01, t11);
      } else {
        t00 = cv::v_lut(m.atlas, index);
        t10 = cv::v_lut(m.atlas, index + GroundRun::pixels);
        t01 = cv::v_lut(m.atlas, index + 2 * GroundRun::pixels);
        t11 = cv::v_lut(m.atlas, index + 3 * GroundRun::pixels);
      }
      const v_float32x4 a = cv::v_load(s.a[slot] + k), b = cv::v_load(s.b[slot] + k);
      const v_float32x4 top = t00 + a * (t10 - t00), bottom = t01 + a * (t11 - t01);
      Sample sample{top + b * (bottom - top), zero, zero};
      if constexpr (with_rate) {  // as Level::bilinear's gradient
        const v_float32x4 scale = cv::v_load(s.scale[slot] + k);
        sample.north = (bottom - top) * scale;
        sample.east = ((t10 - t00) + b * ((t11 - t01) - (t10 - t00))) * scale;
      }
      return sample;
    };
    // As Mip::sample, with the change per octave of footprint in `octave` (with the rate).
    const auto trilinear = [&](int layer, v_float32x4& octave) {
      const Sample s0 = bilinear(2 * layer);
      octave = zero;
      if (!s.second[layer][q]) return s0;
      const v_float32x4 f = cv::v_load(s.blend[layer] + k), blends = f > zero;
      const Sample s1 = bilinear(2 * layer + 1);
      Sample out{cv::v_select(blends, s0.value + f * (s1.value - s0.value), s0.value), zero, zero};
      if constexpr (with_rate) {
        out.north = cv::v_select(blends, s0.north + f * (s1.north - s0.north), s0.north);
        out.east = cv::v_select(blends, s0.east + f * (s1.east - s0.east), s0.east);
        octave = cv::v_select(cv::v_load(s.unclamped[layer] + k), s1.value - s0.value, zero);
      }
      return out;
    };
    v_float32x4 octave = zero, coarse_octave = zero;
    Sample texture = trilinear(0, octave);
    if (g.has_coarse) {
      // The product c (0.35 + 1.3 f) of the coarse and fine layers.
      const Sample c = trilinear(1, coarse_octave);
      const v_float32x4 fine_factor = cv::v_setall_f32(0.35f) + cv::v_setall_f32(1.3f) * texture.value;
      if constexpr (with_rate) {
        const v_float32x4 c13 = c.value * cv::v_setall_f32(1.3f);
        texture.north = c.north * fine_factor + c13 * texture.north;
        texture.east = c.east * fine_factor + c13 * texture.east;
        octave = coarse_octave * fine_factor + c13 * octave;
      }
      texture.value = c.value * fine_factor;
    }
    const v_float32x4 ground = cv::v_load(s.ground + k);
    const v_float32x4 intensity =
        cv::v_select(ground, texture.value, cv::v_setall_f32(g.sky)) + cv::v_setall_f32(1e-3f);
    const v_float32x4 log_intensity = fast_log2_lanes(intensity) * cv::v_setall_f32(std::numbers::ln2_v<float>);
    const auto store = [&](float* to, const v_float32x4& value) {
      if (k + 4 <= n) {
        cv::v_store(to + k, value);
      } else {
        alignas(16) float last[4];
        cv::v_store(last, value);
        std::copy_n(last, n - k, to + k);
      }
    };
    store(out, log_intensity);
    if constexpr (with_rate) {  // d ln(I + eps) / dt; the sky's is zero
      const v_float32x4 change = texture.north * cv::v_load(s.north_dot + k) +
                                 texture.east * cv::v_load(s.east_dot + k) + octave * cv::v_load(s.octaves_dot + k);
      store(rate, cv::v_select(ground, change / intensity, zero));
    }
  }
}

}  // namespace

/// Texel centres at integer coordinates.
/// Rounds down: truncation corrected, cheaper than std::floor without SSE4.1.
inline long long floor_to_int(double v) {
  const auto i = static_cast<long long>(v);
  return i - (static_cast<double>(i) > v ? 1 : 0);
}

EVALT_HOT_INLINE float GroundTexture::Level::bilinear(const float* atlas, double x_m, double y_m,
                                                      float* gradient) const {
  // World (x = north, y = east) to texels: columns along east, rows along north; texel centres
  // at integer coordinates.
  const double u = y_m * texels_per_m - 0.5, v = x_m * texels_per_m - 0.5;
  const long long iu = floor_to_int(u), iv = floor_to_int(v);
  const auto a = static_cast<float>(u - static_cast<double>(iu)), b = static_cast<float>(v - static_cast<double>(iv));
  float t00, t10, t01, t11;
  if (power_of_two) {  // the texel's quad holds all four (Level::texel)
    const float* quad = atlas + texel(static_cast<int>(iu & (cols - 1)), static_cast<int>(iv & (rows - 1)));
    t00 = quad[0], t10 = quad[1], t01 = quad[2], t11 = quad[3];
  } else {
    const int x0 = wrap(iu, cols, mirror), x1 = wrap(iu + 1, cols, mirror);
    const int y0 = wrap(iv, rows, mirror), y1 = wrap(iv + 1, rows, mirror);
    t00 = atlas[texel(x0, y0)], t10 = atlas[texel(x1, y0)], t01 = atlas[texel(x0, y1)], t11 = atlas[texel(x1, y1)];
  }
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
  const float v0 = levels[l0].bilinear(atlas.data(), x, y, gradient);
  const auto f = static_cast<float>(lod - static_cast<double>(l0));
  if (!gradient) return f <= 0 ? v0 : v0 + f * (levels[l0 + 1].bilinear(atlas.data(), x, y, nullptr) - v0);
  // With the gradient, also the change per octave of footprint (0 where the level is clamped).
  if (clamped) {
    gradient[2] = 0;
    return v0;
  }
  float g1[3];
  const float v1 = levels[l0 + 1].bilinear(atlas.data(), x, y, g1);
  gradient[0] += f * (g1[0] - gradient[0]);
  gradient[1] += f * (g1[1] - gradient[1]);
  gradient[2] = v1 - v0;
  return v0 + f * (v1 - v0);
}

void GroundTexture::Mip::build(std::vector<cv::Mat> chain, double texel_m, bool mirror_tile) {
  if (chain.size() > static_cast<std::size_t>(max_levels)) chain.resize(static_cast<std::size_t>(max_levels));
  const auto power_of_two = [&](const cv::Mat& m) {
    return !mirror_tile && (m.cols & (m.cols - 1)) == 0 && (m.rows & (m.rows - 1)) == 0;
  };
  std::size_t total = 0;
  for (const cv::Mat& m : chain) total += m.total() * (power_of_two(m) ? 4 : 1);
  // The vector kernel indexes texels with 32-bit integers.
  if (total > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw ConfigError("texture: the image is too large (over 2^31 texels with its mip levels)");
  mirror = mirror_tile;
  atlas.assign(total, 0.0f);
  levels.clear();
  tables = {};
  std::size_t offset = 0;
  for (std::size_t l = 0; l < chain.size(); ++l) {
    const cv::Mat& m = chain[l];
    CV_Assert(m.type() == CV_32F);
    const bool pow2 = power_of_two(m);
    CV_Assert(pow2 == power_of_two(chain.front()));  // the kernel takes one way for the whole mip
    const double texels_per_m = 1.0 / (texel_m * static_cast<double>(1u << l));
    const Level level{offset, m.cols, m.rows, texels_per_m, pow2, mirror};
    for (int y = 0; y < m.rows; ++y) {
      for (int x = 0; x < m.cols; ++x) {
        float* texel = &atlas[level.texel(x, y)];
        texel[0] = m.at<float>(y, x);
        if (!pow2) continue;
        const int x1 = (x + 1) & (m.cols - 1), y1 = (y + 1) & (m.rows - 1);
        texel[1] = m.at<float>(y, x1), texel[2] = m.at<float>(y1, x), texel[3] = m.at<float>(y1, x1);
      }
    }
    levels.push_back(level);
    const int period_u = mirror ? 2 * m.cols : m.cols, period_v = mirror ? 2 * m.rows : m.rows;
    tables.scale[l] = static_cast<float>(texels_per_m);
    tables.period_u[l] = period_u;
    tables.period_v[l] = period_v;
    tables.inv_period_u[l] = 1.0f / static_cast<float>(period_u);
    tables.inv_period_v[l] = 1.0f / static_cast<float>(period_v);
    tables.fold_u[l] = mirror ? m.cols : period_u;
    tables.fold_v[l] = mirror ? m.rows : period_v;
    tables.offset[l] = static_cast<int>(offset);
    tables.stride[l] = pow2 ? 4 * m.cols : m.cols;
    offset += m.total() * (pow2 ? 4 : 1);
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

float GroundTexture::sample(double x, double y, double footprint_m) const { return sample(x, y, footprint_m, nullptr); }

float GroundTexture::sample(double x, double y, double footprint_m, Eigen::Vector3f& gradient) const {
  return sample(x, y, footprint_m, gradient.data());
}

SceneRenderer::SceneRenderer(const CameraModel& camera, const GroundTexture& texture, std::vector<Building> buildings)
    : camera_(camera), texture_(texture), buildings_(std::move(buildings)) {
  camera_.validate();
  const cv::Size size = camera_.resolution;
  rays_.resize(3 * static_cast<std::size_t>(size.area()));
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const Eigen::Vector3f r = camera_.direction({x + 0.0, y + 0.0}).cast<float>();
      std::copy_n(r.data(), 3, &rays_[3 * static_cast<std::size_t>(y * size.width + x)]);
    }
  }
  pixel_angle_ = 1.0 / std::sqrt(camera_.fx * camera_.fy);
}

EVALT_HOT_INLINE SceneRenderer::Hit SceneRenderer::shade(const Eigen::Vector3d& p, const Eigen::Vector3d& d,
                                                         bool gradient) const {
  Hit hit;
  if (!p.allFinite() || !d.allFinite()) return hit;  // the sky, as the kernel has it
  const double t_ground = d.z() > 1e-9 ? -p.z() / d.z() : std::numeric_limits<double>::infinity();
  if (t_ground >= 0 && t_ground < max_distance_m) {  // ahead (a camera below the ground sees sky)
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
  if (buildings_.empty()) return render_ground(R_world_cam, position, nullptr, cv::Range(), cv::Point(x, y));
  const Eigen::Matrix3f R = R_world_cam.cast<float>();
  const Eigen::Vector3d d = (R * ray(x, y)).cast<double>();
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
  render_rows(R_world_cam, position, nullptr, log_image, nullptr, rows);
}

float SceneRenderer::render_ground(const Eigen::Matrix3d& R_world_cam, const Eigen::Vector3d& position,
                                   cv::Mat* log_image, cv::Range rows, cv::Point pixel, const CameraMotion* motion,
                                   cv::Mat* log_rate) const {
  GroundPose g;
  // In float's range (a double beyond it has no float: undefined), NaN passing through.
  const auto narrow = [](double v) {
    constexpr double most = std::numeric_limits<float>::max();
    return static_cast<float>(v > most ? most : v < -most ? -most : v);
  };
  for (int i = 0; i < 9; ++i) g.R[i] = narrow(R_world_cam(i / 3, i % 3));
  g.height_down = narrow(position.z());
  for (int i = 0; i < 3; ++i) {
    g.velocity[i] = motion ? narrow(motion->velocity[i]) : 0.0f;
    g.angular_velocity[i] = motion ? narrow(motion->angular_velocity[i]) : 0.0f;
  }
  g.pixel_angle = static_cast<float>(pixel_angle_);
  g.sky = Hit{}.intensity;
  g.max_distance = static_cast<float>(max_distance_m);
  g.fine = mip_pose(texture_.fine_, position.x(), position.y());
  g.has_coarse = texture_.has_coarse_;
  if (g.has_coarse) g.coarse = mip_pose(texture_.coarse_, position.x(), position.y());
  const int width = camera_.resolution.width;
  if (!log_image) {
    GroundRun scratch;
    float value = 0;
    ground_run<false>(g, ray(pixel.x, pixel.y).data(), 1, &value, nullptr, scratch);
    return value;
  }
  cv::parallel_for_(rows, [&](const cv::Range& rows) {
    GroundRun scratch;
    for (int y = rows.start; y < rows.end; ++y) {
      float* out = log_image->ptr<float>(y);
      float* rate = log_rate ? log_rate->ptr<float>(y) : nullptr;
      const float* row_rays = ray(0, y).data();
      for (int x = 0; x < width; x += GroundRun::pixels) {
        const int n = std::min(GroundRun::pixels, width - x);
        if (rate) {
          ground_run<true>(g, row_rays + 3 * x, n, out + x, rate + x, scratch);
        } else {
          ground_run<false>(g, row_rays + 3 * x, n, out + x, nullptr, scratch);
        }
      }
    }
  });
  return 0;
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
  // Over flat ground the image and its rate are the kernel's.
  if (buildings_.empty()) {
    render_ground(R_world_cam, position, &log_image, rows, cv::Point(), motion, log_rate);
    return;
  }
  cv::parallel_for_(rows, [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* out = log_image.ptr<float>(y);
      float* rate = log_rate ? log_rate->ptr<float>(y) : nullptr;
      for (int x = 0; x < size.width; ++x) {
        const Eigen::Vector3d d = (R * ray(x, y)).cast<double>();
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
          const double octaves_dot =
              t > 0 ? (t_dot / t - (d.z() > 0.02 ? 0.5 * d_dot.z() / d.z() : 0.0)) / std::numbers::ln2 : 0.0;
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
  const Eigen::Vector3d d = R_world_cam * ray(x, y).cast<double>();
  return shade(position, d, false).distance;
}

}  // namespace evalt::sim
