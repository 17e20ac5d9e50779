#pragma once
// Internal to the renderer: the ground texture's reads in double precision, defined here so that
// they inline into the loops that call them, SceneRenderer's shading (scene_renderer.cpp) as
// GroundTexture's public reads (ground_texture.cpp): a read called from another translation
// unit could not inline, and the renderer would slow down.

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <numbers>

#include "evalt/sim/scene.hpp"

// The texture reads are small and run three or four times per pixel and image: inlined into
// the pixel loop. The same arithmetic, so the same images.
#if defined(__GNUC__)
#define EVALT_HOT_INLINE [[gnu::always_inline]] inline
#else
#define EVALT_HOT_INLINE inline
#endif

namespace evalt::sim {
namespace detail {

/// Wraps texel coordinate i into [0, n): periodic, or mirrored (0 1 .. n-1 n-1 .. 1 0 0 1 ..).
inline int wrap(long long i, int n, bool mirror) {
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

/// Rounds down: truncation corrected, cheaper than std::floor without SSE4.1.
inline long long floor_to_int(double v) {
  const auto i = static_cast<long long>(v);
  return i - (static_cast<double>(i) > v ? 1 : 0);
}

}  // namespace detail

EVALT_HOT_INLINE float GroundTexture::Level::bilinear(const float* atlas, double x_m, double y_m,
                                                      float* gradient) const {
  // World (x = north, y = east) to texels: columns along east, rows along north; texel centres
  // at integer coordinates.
  const double u = y_m * texels_per_m - 0.5, v = x_m * texels_per_m - 0.5;
  const long long iu = detail::floor_to_int(u), iv = detail::floor_to_int(v);
  const auto a = static_cast<float>(u - static_cast<double>(iu)), b = static_cast<float>(v - static_cast<double>(iv));
  float t00, t10, t01, t11;
  if (power_of_two) {  // the texel's quad holds all four (Level::texel)
    const float* quad = atlas + texel(static_cast<int>(iu & (cols - 1)), static_cast<int>(iv & (rows - 1)));
    t00 = quad[0], t10 = quad[1], t01 = quad[2], t11 = quad[3];
  } else {
    const int x0 = detail::wrap(iu, cols, mirror), x1 = detail::wrap(iu + 1, cols, mirror);
    const int y0 = detail::wrap(iv, rows, mirror), y1 = detail::wrap(iv + 1, rows, mirror);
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

EVALT_HOT_INLINE float GroundTexture::sample(double x, double y, double footprint_m, float* gradient) const {
  // The level of detail: how many texels of the finest level one footprint covers, in octaves.
  return sample_octave(x, y, detail::fast_log2(std::max(footprint_m, 1e-9)), gradient);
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

}  // namespace evalt::sim
