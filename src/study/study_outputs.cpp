// A study's outputs from the results found: results.csv, summary.md and a figure per swept key.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/evaluation/plot.hpp"
#include "evalt/study/study.hpp"

namespace evalt {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

/// A CSV field, quoted where it holds a comma, a quote or a line break (RFC 4180).
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string json_cell(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

/// The report's keys in results.csv: what a flight and variant give, then the timings, which
/// differ from machine to machine and run to run.
const char* const accuracy_keys[] = {"events_total", "duration_s", "slices",        "mean_meps", "peak_meps", "mre",
                                     "mae_m",        "rmse_m",     "p90_rel_error", "coverage",  "min_gt_m"};
// How far the output may be trusted: fresh or held, and how often the error is within 2 sigma.
const char* const honesty_keys[] = {"fresh_fraction", "held_fraction", "within_2sigma"};
const char* const timing_keys[] = {"realtime_fraction", "mean_process_ms"};

std::string percent(double x) {
  char out[32];
  std::snprintf(out, sizeof out, "%.2f", 100 * x);
  return out;
}

/// A percentage for the summary, "-" where there is none.
std::string percent_or_dash(double x) { return std::isnan(x) ? std::string("-") : percent(x); }

/// One flight run by one variant, as the summary sees it.
struct StudyRow {
  std::size_t variant;
  const StudyFlight* flight;
  double mre, mre_raw, coverage, within_2sigma;  // NaN: no estimate
};

/// A suite's verdict per variant over all its flights: the median and the worst flight, the
/// flights the output filter made worse than its input, and how often the error was within
/// 2 sigma.
std::string suite_summary(const StudySpec& spec, const std::vector<StudyRow>& rows) {
  std::string md =
      "\n## The suite as a whole\n\nPer variant over every flight. Worse than raw: flights whose output MRE "
      "exceeds their raw MRE. Within 2 sigma: the mean over the flights of the fraction of slices whose error was "
      "at most twice the printed sigma.\n\n| variant | flights | estimated | MRE median | MRE worst | worst "
      "flight | raw MRE median | raw MRE worst | worse than raw | coverage lowest | within 2 sigma |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  const auto median = [](std::vector<double> v) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  for (std::size_t vi = 0; vi < spec.variants.size(); ++vi) {
    std::vector<double> mre, raw, coverage, within;
    std::int64_t flights = 0, worse = 0;
    double worst = -1;
    std::string worst_flight = "-";
    for (const StudyRow& r : rows) {
      if (r.variant != vi) continue;
      ++flights;
      if (std::isfinite(r.mre)) mre.push_back(r.mre);
      if (std::isfinite(r.mre_raw)) raw.push_back(r.mre_raw);
      if (std::isfinite(r.coverage)) coverage.push_back(r.coverage);
      if (std::isfinite(r.within_2sigma)) within.push_back(r.within_2sigma);
      if (std::isfinite(r.mre) && std::isfinite(r.mre_raw) && r.mre > r.mre_raw) ++worse;
      if (std::isfinite(r.mre) && r.mre > worst) {
        worst = r.mre;
        worst_flight.clear();
        for (const auto& [k, v] : r.flight->params) {
          const bool swept = std::find(spec.swept_keys.begin(), spec.swept_keys.end(), k) != spec.swept_keys.end();
          if (v.empty() || !(swept || k == "seed")) continue;
          worst_flight.append(worst_flight.empty() ? "" : ", ").append(k == "group" ? v : k + " " + v);
        }
      }
    }
    double within_mean = std::nan("");
    if (!within.empty()) {
      within_mean = 0;
      for (const double w : within) within_mean += w / static_cast<double>(within.size());
    }
    md += "| " + spec.variants[vi].name + " | " + std::to_string(flights) + " | " + std::to_string(mre.size()) + " | " +
          percent_or_dash(median(mre)) + " | " + percent_or_dash(mre.empty() ? std::nan("") : worst) + " | " +
          worst_flight + " | " + percent_or_dash(median(raw)) + " | " +
          percent_or_dash(raw.empty() ? std::nan("") : *std::max_element(raw.begin(), raw.end())) + " | " +
          std::to_string(worse) + " | " +
          percent_or_dash(coverage.empty() ? std::nan("") : *std::min_element(coverage.begin(), coverage.end())) +
          " | " + percent_or_dash(within_mean) + " |\n";
  }
  return md;
}

}  // namespace

StudyCollection write_study_outputs(const StudySpec& spec, const fs::path& out) {
  StudyCollection got;
  std::string csv = "flight";
  for (const auto& k : spec.flight_keys) csv.append(",").append(k);
  csv.append(",variant");
  for (const char* k : accuracy_keys) csv.append(",").append(k);
  csv.append(",mre_raw,coverage_raw");
  for (const char* k : honesty_keys) csv.append(",").append(k);
  for (const char* k : timing_keys) csv.append(",").append(k);
  csv.append("\n");

  // A row per result; the summary and the figures are drawn from them.
  using Row = StudyRow;
  std::vector<Row> rows;
  const double nan = std::nan("");
  const auto number = [&](const Json& j, const char* key) {
    const Json v = j.value(key, Json(nullptr));
    return v.is_number() ? v.get<double>() : nan;
  };
  for (const StudyFlight& flight : spec.flights) {
    for (std::size_t vi = 0; vi < spec.variants.size(); ++vi) {
      const StudyVariant& variant = spec.variants[vi];
      const fs::path path = study_result_path(out, flight, variant);
      std::ifstream in(path, std::ios::binary);
      if (!in) {
        ++got.missing;
        if (got.missing_results.size() < 10) got.missing_results.push_back(flight.id + "/" + variant.name);
        continue;
      }
      Json j;
      try {
        j = Json::parse(in);
      } catch (const Json::exception& e) {
        throw InputError(path.string(), std::string("not a study result: ") + e.what());
      }
      ++got.rows;
      csv.append(flight.id);
      for (const auto& [k, v] : flight.params) csv.append(",").append(csv_field(v));
      csv.append(",").append(csv_field(variant.name));
      const Json& report = j.at("report");
      for (const char* k : accuracy_keys) csv.append(",").append(json_cell(report.value(k, Json(nullptr))));
      csv.append(",").append(json_cell(j.value("mre_raw", Json(nullptr))));
      csv.append(",").append(json_cell(j.value("coverage_raw", Json(nullptr))));
      for (const char* k : honesty_keys) csv.append(",").append(json_cell(report.value(k, Json(nullptr))));
      for (const char* k : timing_keys) csv.append(",").append(json_cell(report.value(k, Json(nullptr))));
      csv.append("\n");
      rows.push_back({vi, &flight, number(report, "mre"), number(j, "mre_raw"), number(report, "coverage"),
                      number(report, "within_2sigma")});
    }
  }
  {
    AtomicOutputFile f(out / "results.csv");
    f.write(csv);
    f.commit();
  }

  // Per variant and value of the swept keys but the seed: the flights' figures, variant by
  // variant, each in the grid's order.
  struct Group {
    std::vector<double> mre, mre_raw, coverage, within_2sigma;
    std::int64_t flights = 0;
  };
  std::map<std::pair<std::size_t, std::string>, Group> groups;
  std::vector<std::pair<std::size_t, std::string>> order;
  for (const Row& r : rows) {
    // In the header's order: a flight lists its parameters in its own.
    std::string swept;
    for (const std::string& k : spec.swept_keys) {
      if (k == "seed") continue;
      swept.append(" | ");
      for (const auto& [name, v] : r.flight->params) {
        if (name == k) swept.append(v);
      }
    }
    const auto key = std::make_pair(r.variant, swept);
    if (!groups.count(key)) order.push_back(key);
    Group& g = groups[key];
    ++g.flights;
    for (const auto& [value, list] : {std::pair{r.mre, &g.mre},
                                      {r.mre_raw, &g.mre_raw},
                                      {r.coverage, &g.coverage},
                                      {r.within_2sigma, &g.within_2sigma}}) {
      if (std::isfinite(value)) list->push_back(value);
    }
  }
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string md = "# Study: " + spec.name + "\n\n";
  md += std::to_string(spec.flights.size()) + " flights x " + std::to_string(spec.variants.size()) +
        " variants; MRE in %, over the flights of each row (seeds";
  md += got.missing > 0 ? ("; " + std::to_string(got.missing) + " results missing)") : ")";
  md += ". Raw: before the output filter. Worst: the largest MRE of the row's flights.\n\n| variant |";
  for (const auto& k : spec.swept_keys) {
    if (k != "seed") md.append(" ").append(k).append(" |");
  }
  md +=
      " flights | estimated | MRE mean | MRE sd | MRE worst | raw MRE mean | raw MRE worst | coverage mean |"
      " within 2 sigma mean |\n|---|";
  for (const auto& k : spec.swept_keys) {
    if (k != "seed") md += "---|";
  }
  md += "---|---|---|---|---|---|---|---|---|\n";
  const auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (const double x : v) s += x;
    return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
  };
  const auto sd = [&](const std::vector<double>& v) {
    if (v.size() < 2) return 0.0;
    const double m = mean(v);
    double s = 0;
    for (const double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
  };
  const auto worst = [](const std::vector<double>& v) {
    return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
  };
  for (const auto& key : order) {
    const Group& g = groups[key];
    md += "| " + spec.variants[key.first].name + key.second + " | " + std::to_string(g.flights) + " | " +
          std::to_string(g.mre.size()) + " | " + percent_or_dash(mean(g.mre)) + " | " +
          (g.mre.empty() ? "-" : percent(sd(g.mre))) + " | " + percent_or_dash(worst(g.mre)) + " | " +
          percent_or_dash(mean(g.mre_raw)) + " | " + percent_or_dash(worst(g.mre_raw)) + " | " +
          percent_or_dash(mean(g.coverage)) + " | " + percent_or_dash(mean(g.within_2sigma)) + " |\n";
  }
  if (spec.suite) md += suite_summary(spec, rows);
  // A figure per swept key but the seed: MRE (filtered, and raw beside it) against its values,
  // a line per variant and value of the other swept keys, mean and sd over the seeds.
  for (const std::string& key : spec.swept_keys) {
    if (key == "seed" || (spec.suite && key != "group")) continue;  // a suite: one figure, by group
    const auto value_of = [&](const StudyFlight& f, const std::string& k) {
      for (const auto& [name, v] : f.params) {
        if (name == k) return v;
      }
      return std::string();
    };
    std::vector<std::string> xs;
    for (const StudyFlight& f : spec.flights) {
      const std::string v = value_of(f, key);
      if (std::find(xs.begin(), xs.end(), v) == xs.end()) xs.push_back(v);
    }
    std::vector<std::pair<std::size_t, std::string>> lines;  // variant, the other swept values
    std::map<std::pair<std::size_t, std::string>, std::vector<std::vector<double>>> mre, raw;
    for (const Row& r : rows) {
      // A suite's groups sweep keys of their own: a line per variant, over each group's flights.
      std::string others;
      for (const auto& k : spec.swept_keys) {
        if (k != key && k != "seed" && !spec.suite)
          others.append(others.empty() ? "" : ", ").append(k + " " + value_of(*r.flight, k));
      }
      const auto line = std::make_pair(r.variant, others);
      if (!mre.count(line)) {
        lines.push_back(line);
        mre[line].resize(xs.size());
        raw[line].resize(xs.size());
      }
      const auto x = static_cast<std::size_t>(std::find(xs.begin(), xs.end(), value_of(*r.flight, key)) - xs.begin());
      if (std::isfinite(r.mre)) mre[line][x].push_back(100 * r.mre);
      if (std::isfinite(r.mre_raw)) raw[line][x].push_back(100 * r.mre_raw);
    }
    std::stable_sort(lines.begin(), lines.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<PlotSeries> series;
    for (const auto& line : lines) {
      const std::string name = spec.variants[line.first].name + (line.second.empty() ? "" : ", " + line.second);
      PlotSeries filtered{name, {}, {}, false}, unfiltered{name + " (raw)", {}, {}, true};
      for (std::size_t i = 0; i < xs.size(); ++i) {
        filtered.value.push_back(mean(mre[line][i]));
        filtered.spread.push_back(sd(mre[line][i]));
        unfiltered.value.push_back(mean(raw[line][i]));
        unfiltered.spread.push_back(sd(raw[line][i]));
      }
      series.push_back(std::move(filtered));
      // Variants that differ only after the raw estimate (the output filter) share their raw line.
      const auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
        return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                          [](double p, double q) { return p == q || (std::isnan(p) && std::isnan(q)); });
      };
      const bool drawn = std::any_of(series.begin(), series.end(), [&](const PlotSeries& s) {
        return s.dashed && same(s.value, unfiltered.value) && same(s.spread, unfiltered.spread);
      });
      if (!drawn) series.push_back(std::move(unfiltered));
    }
    write_series_plot(
        out / ("mre_" + key + ".png"), "study " + spec.name + ": MRE against " + key, key, xs,
        spec.suite ? "MRE [%], mean +- sd over the group's flights" : "MRE [%], mean +- sd over the seeds", series,
        !spec.suite);
  }
  {
    AtomicOutputFile f(out / "summary.md");
    f.write(md);
    f.commit();
  }
  return got;
}

}  // namespace evalt
