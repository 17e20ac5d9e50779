// The ground texture: the procedural tiles or a photograph, each as a mip chain in one atlas,
// with the tables the renderer's vector kernel reads; and its public reads.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <system_error>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evalt/core/error.hpp"
#include "evalt/sim/scene.hpp"
#include "sim/ground_texture_sampling.hpp"

namespace evalt::sim {
namespace {

/// White noise on an n x n tile, drawn row by row.
cv::Mat white_noise(std::mt19937_64& rng, int n) {
  cv::Mat noise(n, n, CV_32F);
  std::normal_distribution<float> g(0, 1);
  for (int y = 0; y < n; ++y) {
    float* r = noise.ptr<float>(y);
    for (int x = 0; x < n; ++x) r[x] = g(rng);
  }
  return noise;
}

/// Seamless multi-scale noise on the n x n tile `noise` (white, n a power of two): filtered in the
/// frequency domain, where convolution is periodic, by a sum of Gaussians of the given spatial
/// sigmas (texels) and amplitudes. Normalised to zero mean and unit deviation.
cv::Mat periodic_noise(const cv::Mat& noise, const std::vector<std::pair<double, double>>& octaves) {
  const int n = noise.rows;
  cv::Mat spectrum;
  cv::dft(noise, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const double two_pi2 = 2 * std::numbers::pi * std::numbers::pi;
  // The gain depends on the frequencies' squares, the same for +f and -f: computed once per
  // (|fx|, |fy|), a quarter of the exponentials, then spread over the spectrum.
  const int half = n / 2;
  std::vector<double> gain(static_cast<std::size_t>((half + 1) * (half + 1)));
  for (int b = 0; b <= half; ++b) {
    const double fy = b / static_cast<double>(n);
    for (int a = 0; a <= half; ++a) {
      const double fx = a / static_cast<double>(n);
      const double f2 = fx * fx + fy * fy;
      double h = 0;
      for (const auto& [sigma, amplitude] : octaves) h += amplitude * sigma * std::exp(-two_pi2 * sigma * sigma * f2);
      gain[static_cast<std::size_t>(b * (half + 1) + a)] = h;
    }
  }
  for (int y = 0; y < n; ++y) {
    const double* gain_row = &gain[static_cast<std::size_t>((y <= half ? y : n - y) * (half + 1))];
    auto* row = spectrum.ptr<cv::Vec2f>(y);
    for (int x = 0; x < n; ++x) row[x] *= static_cast<float>(gain_row[x <= half ? x : n - x]);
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

}  // namespace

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
    cv::parallel_for_(cv::Range(0, m.rows), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        for (int x = 0; x < m.cols; ++x) {
          float* texel = &atlas[level.texel(x, y)];
          texel[0] = m.at<float>(y, x);
          if (!pow2) continue;
          const int x1 = (x + 1) & (m.cols - 1), y1 = (y + 1) & (m.rows - 1);
          texel[1] = m.at<float>(y, x1), texel[2] = m.at<float>(y1, x), texel[3] = m.at<float>(y1, x1);
        }
      }
    });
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
  // Every random draw first, in the one stream's order; then the two layers are made side by
  // side, from what was drawn.
  std::mt19937_64 rng(config.seed);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 1024;
  const cv::Mat fine_white = white_noise(rng, n);
  struct Clump {
    cv::Point centre;
    float level;
    int radius;
  };
  std::vector<Clump> clumps;
  for (int k = 0; k < 2500; ++k) {
    // One draw per statement, y before x: the order of a constructor's arguments is the compiler's.
    const int cy = static_cast<int>(u(rng) * n), cx = static_cast<int>(u(rng) * n);
    const float level = static_cast<float>((u(rng) - 0.5) * 8);
    const int r = 1 + static_cast<int>(u(rng) * 6);
    clumps.push_back({cv::Point(cx, cy), level, r});
  }
  std::vector<std::pair<std::vector<cv::Point>, float>> fields;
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
    fields.emplace_back(std::move(quad), level);
  }
  std::vector<std::pair<cv::Point, cv::Point>> roads;  // a point on each, and its half-length along it
  for (int k = 0; k < 6; ++k) {
    const int ay = static_cast<int>(u(rng) * n), ax = static_cast<int>(u(rng) * n);
    const double angle = u(rng) * 3.1416;
    roads.emplace_back(cv::Point(ax, ay),
                       cv::Point(static_cast<int>(std::cos(angle) * 3 * n), static_cast<int>(std::sin(angle) * 3 * n)));
  }
  const cv::Mat coarse_white = white_noise(rng, n);

  // Fine layer: 1024 texels of 2 cm (a 20.48 m tile); octaves from 4 cm to 2.5 m, then clumps
  // and pebbles, which give corners at every altitude.
  const auto make_fine = [&] {
    std::vector<std::pair<double, double>> octaves;
    double amplitude = 1.0;
    for (double sigma = 64; sigma >= 1; sigma /= 2) {
      octaves.emplace_back(sigma, amplitude / sigma);
      amplitude *= 0.75;
    }
    cv::Mat fine = periodic_noise(fine_white, octaves);
    for (const Clump& clump : clumps) {
      const cv::Point c = clump.centre;
      const int r = clump.radius;
      const cv::Scalar level(clump.level);
      if (c.x > r && c.y > r && c.x < n - r && c.y < n - r) {
        cv::circle(fine, c, r, level, cv::FILLED, cv::LINE_AA);
      } else {
        draw_wrapped(n, [&](cv::Point o) { cv::circle(fine, c + o, r, level, cv::FILLED, cv::LINE_AA); });
      }
    }
    cv::Scalar mean, stddev;
    cv::meanStdDev(fine, mean, stddev);
    fine = (fine - mean[0]) / (4 * stddev[0]) + 0.5;  // ~[0, 1], mean 0.5
    cv::max(fine, 0.0, fine);
    cv::min(fine, 1.0, fine);
    fine_.build(mip_chain(fine), 0.02, false);
  };
  // Coarse layer: 1024 texels of 0.5 m (a 512 m tile): fields of different brightness, roads,
  // soft variation.
  const auto make_coarse = [&] {
    cv::Mat coarse(n, n, CV_32F, cv::Scalar(0.5));
    // No structured bindings here: clang 14 does not let a lambda capture them.
    for (const auto& field : fields) {
      draw_wrapped(n, [&](cv::Point o) {
        std::vector<cv::Point> q = field.first;
        for (auto& p : q) p += o;
        cv::fillConvexPoly(coarse, q, cv::Scalar(field.second), cv::LINE_AA);
      });
    }
    for (const auto& road : roads) {
      const cv::Point a = road.first, d = road.second;
      draw_wrapped(n, [&](cv::Point o) {
        cv::line(coarse, a + o - d, a + o + d, cv::Scalar(0.85), 10, cv::LINE_AA);
      });  // 5 m roads
    }
    coarse += 0.08 * periodic_noise(coarse_white, {{24.0, 1.0}});
    cv::max(coarse, 0.05, coarse);
    coarse_.build(mip_chain(coarse), 0.5, false);
  };
  cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& layers) {
    for (int layer = layers.start; layer < layers.end; ++layer) layer == 0 ? make_fine() : make_coarse();
  });
}

float GroundTexture::sample(double x, double y, double footprint_m) const { return sample(x, y, footprint_m, nullptr); }

float GroundTexture::sample(double x, double y, double footprint_m, Eigen::Vector3f& gradient) const {
  return sample(x, y, footprint_m, gradient.data());
}

}  // namespace evalt::sim
