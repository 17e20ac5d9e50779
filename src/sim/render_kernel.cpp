// The renderer's vector kernel over flat ground: four pixels at a time in float, with OpenCV's
// universal intrinsics (SSE2 and NEON, or plain C++ where a CPU has neither), with each pixel's
// time derivative where asked. The per-pixel double arithmetic (scene_renderer.cpp) stays for
// buildings (their rates included) and depth_at.
#include "evalt/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

namespace evalt::sim {
namespace {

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

}  // namespace evalt::sim
