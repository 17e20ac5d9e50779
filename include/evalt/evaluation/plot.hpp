#pragma once
/// @file
/// The altitude plot of a run (thesis figures 4.21 and 5.12).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "evalt/core/samples.hpp"
#include "evalt/evaluation/trace.hpp"

namespace evalt {

/// The rows an altitude plot draws, at most `capacity` of them whatever the flight's length:
/// every row while they fit, then every second, every fourth... (a plot 1,300 pixels wide
/// shows no more), and always the last.
class PlotRows final {
public:
  explicit PlotRows(std::size_t capacity = 8192);
  void add(const TraceRow& row);
  /// The rows kept, in time order.
  std::vector<TraceRow> rows() const;

private:
  std::size_t capacity_;
  std::size_t stride_ = 1;
  std::int64_t seen_ = 0;
  std::vector<TraceRow> kept_;
  std::optional<TraceRow> last_;
};

/// Draws the altitude (raw, filtered, truth), the window and the slack over time into a PNG,
/// three stacked panels sharing the time axis. The truth line is drawn from `truth`, or from
/// the rows' `gt_m` when `truth` is empty. Throws `InputError` when the file cannot be
/// written.
void write_altitude_plot(const std::filesystem::path& path, std::span<const TraceRow> trace,
                         std::span<const GroundTruthSample> truth, const std::string& title);

/// One line of a plot over categories: a value and its spread per category (NaN: none there).
struct PlotSeries {
  std::string name;
  std::vector<double> value, spread;
  bool dashed = false;  ///< drawn thin, as a companion of the line before it
};

/// Draws each series over the categories `x` (evenly spaced, labelled), with error bars of
/// +- its spread, and a legend: a study's figure, in the manner of the thesis' (MRE against
/// the event rate). `ordered` false: the categories have no order (a suite's groups), so the
/// points are not joined. Labels too wide for their category stand upright and a long legend
/// takes more rows: the image is 1100 wide and 700 high or, then, higher. Throws `InputError`
/// when the file cannot be written.
void write_series_plot(const std::filesystem::path& path, const std::string& title, const std::string& x_label,
                       const std::vector<std::string>& x, const std::string& y_label,
                       const std::vector<PlotSeries>& series, bool ordered = true);

}  // namespace evalt
