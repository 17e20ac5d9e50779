#include "evalt/evaluation/plot.hpp"

// OpenCV drawing into a PNG: no plotting dependency for one figure.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"

namespace evalt {
namespace {

const cv::Scalar black(0, 0, 0), grey(200, 200, 200), dark(90, 90, 90);
const cv::Scalar raw_colour(230, 160, 60), filtered_colour(30, 30, 220), truth_colour(20, 20, 20);
constexpr int font = cv::FONT_HERSHEY_SIMPLEX;

/// A step of 1, 2 or 5 times a power of ten giving about `n` ticks over `span`.
double nice_step(double span, int n) {
  const double raw = span / std::max(n, 1);
  const double p = std::pow(10.0, std::floor(std::log10(std::max(raw, 1e-12))));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

std::string label(double v) {
  if (std::abs(v) < 1e-9) v = 0.0;  // no "-0" from accumulated ticks
  char buf[32];
  std::snprintf(buf, sizeof buf, std::abs(v) >= 100 || v == std::floor(v) ? "%.0f" : "%.1f", v);
  return buf;
}

struct Panel {
  cv::Rect area;
  double x0, x1, y0, y1;

  cv::Point at(double x, double y) const {
    const double fx = (x - x0) / (x1 - x0), fy = (y - y0) / (y1 - y0);
    return {area.x + static_cast<int>(std::lround(fx * area.width)),
            area.y + area.height - static_cast<int>(std::lround(fy * area.height))};
  }

  void axes(cv::Mat& img, const std::string& y_label, bool x_labels) const {
    cv::rectangle(img, area, black, 1);
    const double ys = nice_step(y1 - y0, 5);
    for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9; y += ys) {
      const cv::Point p = at(x0, y);
      cv::line(img, {area.x, p.y}, {area.x + area.width, p.y}, grey, 1);
      cv::putText(img, label(y), {area.x - 50, p.y + 5}, font, 0.45, black, 1, cv::LINE_AA);
    }
    const double xs = nice_step(x1 - x0, 10);
    for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9; x += xs) {
      const cv::Point p = at(x, y0);
      cv::line(img, {p.x, area.y}, {p.x, area.y + area.height}, grey, 1);
      if (x_labels)
        cv::putText(img, label(x), {p.x - 10, area.y + area.height + 20}, font, 0.45, black, 1, cv::LINE_AA);
    }
    cv::rectangle(img, area, black, 1);
    // The y label, written vertically.
    int baseline = 0;
    const cv::Size extent = cv::getTextSize(y_label, font, 0.5, 1, &baseline);
    cv::Mat text(30, extent.width + 10, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(text, y_label, {5, 20}, font, 0.5, black, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(text, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int top = std::max(0, area.y + area.height / 2 - rotated.rows / 2);
    const int h = std::min(rotated.rows, img.rows - top);
    if (area.x - 85 >= 0 && h > 0)
      rotated(cv::Rect(0, 0, rotated.cols, h)).copyTo(img(cv::Rect(area.x - 85, top, rotated.cols, h)));
  }

  void polyline(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Scalar& c, int thickness) const {
    cv::Mat roi = img(area);
    std::vector<cv::Point> run;
    for (const auto& p : pts) {
      if (!std::isfinite(p.y)) {
        if (run.size() > 1) cv::polylines(img, run, false, c, thickness, cv::LINE_AA);
        run.clear();
        continue;
      }
      run.push_back(at(p.x, std::clamp(p.y, y0, y1)));
    }
    if (run.size() > 1) cv::polylines(img, run, false, c, thickness, cv::LINE_AA);
    (void)roi;
  }
};

void write_png(const std::filesystem::path& path, const cv::Mat& img) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) throw InputError(path.string(), "PNG encoding failed");
  AtomicOutputFile file(path);
  file.write({reinterpret_cast<const char*>(png.data()), png.size()});
  file.commit();
}

}  // namespace

PlotRows::PlotRows(std::size_t capacity) : capacity_(std::max<std::size_t>(capacity, 2)) { kept_.reserve(capacity_); }

void PlotRows::add(const TraceRow& row) {
  last_ = row;
  if (seen_++ % static_cast<std::int64_t>(stride_) != 0) return;
  if (kept_.size() == capacity_) {
    // Keep every second row: those at multiples of the doubled stride.
    for (std::size_t i = 0; 2 * i < kept_.size(); ++i) kept_[i] = kept_[2 * i];
    kept_.resize((kept_.size() + 1) / 2);
    stride_ *= 2;
    if ((seen_ - 1) % static_cast<std::int64_t>(stride_) != 0) return;
  }
  kept_.push_back(row);
}

std::vector<TraceRow> PlotRows::rows() const {
  std::vector<TraceRow> out = kept_;
  if (last_ && (out.empty() || out.back().t_us != last_->t_us)) out.push_back(*last_);
  return out;
}

void write_altitude_plot(const std::filesystem::path& path, std::span<const TraceRow> trace,
                         std::span<const GroundTruthSample> truth, const std::string& title) {
  const int W = 1400, H = 1000, left = 110, right = 30;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::int64_t t_start = trace.empty() ? 0 : trace.front().t_us;
  const double t_end = trace.empty() ? 1.0 : std::max(1e-3, static_cast<double>(trace.back().t_us - t_start) * 1e-6);
  std::vector<cv::Point2d> raw, filtered, gt, window, slack;
  double top = 1, slack_lo = 0, slack_hi = 1, win_hi = 1;
  for (const TraceRow& r : trace) {
    const double t = static_cast<double>(r.t_us - t_start) * 1e-6;
    raw.emplace_back(t, r.altitude_raw_m.value_or(nan));
    filtered.emplace_back(t, r.altitude_m.value_or(nan));
    window.emplace_back(t, r.window_ms);
    slack.emplace_back(t, r.slack_ms);
    if (r.altitude_m) top = std::max(top, *r.altitude_m);
    slack_lo = std::min(slack_lo, r.slack_ms);
    slack_hi = std::max(slack_hi, r.slack_ms);
    win_hi = std::max(win_hi, r.window_ms);
  }
  for (const GroundTruthSample& g : truth) {
    const double t = static_cast<double>(g.t - t_start) * 1e-6;
    if (t < 0 || t > t_end) continue;
    gt.emplace_back(t, g.altitude);
    top = std::max(top, g.altitude);
  }
  if (truth.empty()) {
    for (const TraceRow& r : trace) {
      gt.emplace_back(static_cast<double>(r.t_us - t_start) * 1e-6, r.gt_m.value_or(nan));
      if (r.gt_m) top = std::max(top, *r.gt_m);
    }
  }
  top *= 1.3;  // raw estimates above the truth stay visible up to 30 % over

  const Panel altitude{{left, 60, W - left - right, 520}, 0, t_end, 0, top};
  const Panel win{{left, 640, W - left - right, 130}, 0, t_end, 0, win_hi * 1.15};
  const Panel sl{
      {left, 820, W - left - right, 130}, 0, t_end, slack_lo - 0.1 * (slack_hi - slack_lo + 1), slack_hi * 1.1 + 0.1};
  altitude.axes(img, "altitude above ground [m]", false);
  win.axes(img, "window [ms]", false);
  sl.axes(img, "slack [ms]", true);
  altitude.polyline(img, raw, raw_colour, 1);
  altitude.polyline(img, gt, truth_colour, 2);
  altitude.polyline(img, filtered, filtered_colour, 2);
  win.polyline(img, window, dark, 2);
  sl.polyline(img, slack, dark, 1);
  const cv::Point zero = sl.at(0, 0);
  if (sl.y0 < 0) cv::line(img, {sl.area.x, zero.y}, {sl.area.x + sl.area.width, zero.y}, cv::Scalar(0, 0, 200), 1);
  cv::putText(img, "time [s]", {W / 2 - 40, H - 12}, font, 0.55, black, 1, cv::LINE_AA);
  cv::putText(img, title, {left, 40}, font, 0.7, black, 1, cv::LINE_AA);
  // Legend
  const int lx = W - right - 300, ly = 80;
  cv::rectangle(img, {lx - 10, ly - 20}, {lx + 280, ly + 70}, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, {lx - 10, ly - 20}, {lx + 280, ly + 70}, black, 1);
  const std::pair<cv::Scalar, const char*> entries[] = {
      {truth_colour, "ground truth (RTK)"}, {filtered_colour, "estimate, filtered"}, {raw_colour, "estimate, raw"}};
  for (int i = 0; i < 3; ++i) {
    cv::line(img, {lx, ly + 25 * i - 5}, {lx + 40, ly + 25 * i - 5}, entries[i].first, 2, cv::LINE_AA);
    cv::putText(img, entries[i].second, {lx + 50, ly + 25 * i}, font, 0.5, black, 1, cv::LINE_AA);
  }
  write_png(path, img);
}

void write_series_plot(const std::filesystem::path& path, const std::string& title, const std::string& x_label,
                       const std::vector<std::string>& x, const std::string& y_label,
                       const std::vector<PlotSeries>& series, bool ordered) {
  const int W = 1100, left = 110, right = 30, panel_top = 60, panel_height = 470;
  const double n = static_cast<double>(std::max<std::size_t>(x.size(), 1));
  // Category labels wider than their share of the axis (a suite's group names) stand upright,
  // reading upwards, and push the rest down.
  const double spacing = (W - left - right) / n;
  int widest_label = 0, baseline = 0;
  for (const std::string& s : x)
    widest_label = std::max(widest_label, cv::getTextSize(s, font, 0.45, 1, &baseline).width);
  const bool upright = widest_label > spacing - 8;
  const int label_extra = upright ? widest_label - 12 : 0;
  // The legend in columns wide enough for its longest name, as many rows as that needs (4 at least).
  int widest_name = 0;
  for (const PlotSeries& s : series)
    widest_name = std::max(widest_name, cv::getTextSize(s.name, font, 0.45, 1, &baseline).width);
  const int column_width = std::max(340, widest_name + 70);
  const int columns = std::max(1, (W - left - 10) / column_width);
  const int count = static_cast<int>(series.size());
  const int legend_rows = std::max(4, (count + columns - 1) / columns);
  const int legend_top = panel_top + panel_height + 85 + label_extra;
  const int H = legend_top + 22 * (legend_rows - 1) + 19;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double top = 0;
  for (const PlotSeries& s : series) {
    for (std::size_t i = 0; i < s.value.size(); ++i) {
      const double spread = i < s.spread.size() && std::isfinite(s.spread[i]) ? s.spread[i] : 0.0;
      if (std::isfinite(s.value[i])) top = std::max(top, s.value[i] + spread);
    }
  }
  top = top > 0 ? top * 1.15 : 1.0;
  const Panel panel{{left, panel_top, W - left - right, panel_height}, -0.5, n - 0.5, 0, top};
  // The categories are the x axis: no numeric ticks, a label under each.
  cv::rectangle(img, panel.area, black, 1);
  const double ys = nice_step(top, 5);
  for (double y = 0; y <= top + 1e-9; y += ys) {
    const cv::Point p = panel.at(-0.5, y);
    cv::line(img, {panel.area.x, p.y}, {panel.area.x + panel.area.width, p.y}, grey, 1);
    cv::putText(img, label(y), {panel.area.x - 50, p.y + 5}, font, 0.45, black, 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    const cv::Point p = panel.at(static_cast<double>(i), 0);
    const cv::Size extent = cv::getTextSize(x[i], font, 0.45, 1, &baseline);
    if (!upright) {
      cv::putText(img, x[i], {p.x - extent.width / 2, p.y + 20}, font, 0.45, black, 1, cv::LINE_AA);
      continue;
    }
    cv::Mat text(extent.height + baseline + 4, extent.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(text, x[i], {2, extent.height + 2}, font, 0.45, black, 1, cv::LINE_AA);
    cv::rotate(text, text, cv::ROTATE_90_COUNTERCLOCKWISE);
    const cv::Rect at(p.x - text.cols / 2, p.y + 6, text.cols, text.rows);
    cv::Mat under = img(at & cv::Rect(0, 0, W, H));
    cv::min(under, text(cv::Rect(0, 0, under.cols, under.rows)), under);  // dark text over the white
  }
  cv::putText(img, x_label, {W / 2 - 40, panel.area.y + panel.area.height + 45 + label_extra}, font, 0.55, black, 1,
              cv::LINE_AA);
  cv::putText(img, title, {left, 28}, font, 0.7, black, 1, cv::LINE_AA);
  cv::putText(img, y_label, {left, 52}, font, 0.5, black, 1, cv::LINE_AA);
  const cv::Scalar palette[] = {{30, 30, 220},  {200, 120, 20}, {40, 160, 40}, {160, 40, 160},
                                {20, 140, 200}, {120, 120, 0},  {90, 90, 90},  {0, 90, 180}};
  int colour = -1;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    if (!s.dashed || colour < 0) ++colour;
    const cv::Scalar c = palette[colour % 8];
    const int thickness = s.dashed ? 1 : 2;
    std::vector<cv::Point2d> pts;
    // Series side by side within a category, so that error bars do not hide each other.
    const double shift =
        series.size() > 1 ? 0.3 * (static_cast<double>(k) / static_cast<double>(series.size() - 1) - 0.5) : 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double v = i < s.value.size() ? s.value[i] : std::numeric_limits<double>::quiet_NaN();
      pts.emplace_back(static_cast<double>(i) + shift, v);
      if (!std::isfinite(v)) continue;
      const cv::Point centre = panel.at(static_cast<double>(i) + shift, std::min(v, top));
      cv::circle(img, centre, s.dashed ? 3 : 4, c, cv::FILLED, cv::LINE_AA);
      const double spread = i < s.spread.size() && std::isfinite(s.spread[i]) ? s.spread[i] : 0.0;
      if (spread > 0) {
        const cv::Point lo = panel.at(static_cast<double>(i) + shift, std::max(0.0, v - spread));
        const cv::Point hi = panel.at(static_cast<double>(i) + shift, std::min(top, v + spread));
        cv::line(img, lo, hi, c, 1, cv::LINE_AA);
        cv::line(img, {lo.x - 4, lo.y}, {lo.x + 4, lo.y}, c, 1, cv::LINE_AA);
        cv::line(img, {hi.x - 4, hi.y}, {hi.x + 4, hi.y}, c, 1, cv::LINE_AA);
      }
    }
    if (ordered) panel.polyline(img, pts, c, thickness);
    const int row = static_cast<int>(k) % legend_rows, column = static_cast<int>(k) / legend_rows;
    const int ly = legend_top + 22 * row, lx = left + 10 + column_width * column;
    if (ordered) {
      cv::line(img, {lx, ly - 5}, {lx + 40, ly - 5}, c, thickness, cv::LINE_AA);
    } else {
      cv::circle(img, {lx + 20, ly - 5}, s.dashed ? 3 : 4, c, cv::FILLED, cv::LINE_AA);
    }
    cv::putText(img, s.name, {lx + 50, ly}, font, 0.45, black, 1, cv::LINE_AA);
  }
  write_png(path, img);
}

}  // namespace evalt
