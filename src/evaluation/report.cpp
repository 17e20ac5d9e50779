#include "evalt/evaluation/report.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <nlohmann/json.hpp>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

using Json = nlohmann::ordered_json;

/// A finite number, or null (JSON has no NaN).
Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
Json estimated(const ErrorMetrics& e, double v) { return e.estimated > 0 ? number(v) : Json(nullptr); }

}  // namespace

std::string report_json(const Metrics& m, const std::string& settings_json) {
  Json settings = Json::parse(settings_json, nullptr, false);
  if (!settings.is_object()) throw ConfigError("report: the settings are not a JSON object");
  Json j;
  j["events_total"] = m.events_total;
  j["duration_s"] = number(m.duration_s);
  j["slices"] = m.slices;
  j["mean_meps"] = number(m.mean_meps);
  j["peak_meps"] = number(m.peak_meps);
  j["mre"] = estimated(m.error, m.error.mre);
  j["mae_m"] = estimated(m.error, m.error.mae_m);
  j["rmse_m"] = estimated(m.error, m.error.rmse_m);
  j["p90_rel_error"] = estimated(m.error, m.error.p90_rel_error);
  j["coverage"] = number(m.error.coverage);
  j["min_gt_m"] = number(m.min_gt_m);
  j["realtime_fraction"] = number(m.realtime_fraction);
  j["mean_process_ms"] = number(m.mean_process_ms);
  // Beyond the contract's keys: the output's honesty.
  j["fresh_fraction"] = number(m.fresh_fraction);
  j["held_fraction"] = number(m.held_fraction);
  j["within_2sigma"] = m.within_2sigma ? number(*m.within_2sigma) : Json(nullptr);
  j["mre_raw"] = estimated(m.raw, m.raw.mre);
  j["coverage_raw"] = number(m.raw.coverage);
  j["filter_gain"] = m.filter_gain ? number(*m.filter_gain) : Json(nullptr);
  j["events_used"] = m.events_used;
  j["slices_shed"] = m.slices_shed;
  j["slices_binned"] = m.slices_binned;
  if (const auto& d = m.travel_direction) {
    j["travel_direction"] = {{"angle_of_attack_deg", number(d->angle_of_attack_deg)},
                             {"angle_of_attack_sigma_deg", number(d->angle_of_attack_sigma_deg)},
                             {"sideslip_deg", number(d->sideslip_deg)},
                             {"sideslip_sigma_deg", number(d->sideslip_sigma_deg)},
                             {"slices", d->slices}};
  } else {
    j["travel_direction"] = nullptr;
  }
  if (const auto& g = m.gyro_bias) {
    const auto triple = [&](const Eigen::Vector3d& v) {
      return Json::array({number(v.x()), number(v.y()), number(v.z())});
    };
    j["gyro_bias"] = {{"rad_s", triple(g->bias_rad_s)},
                      {"sigma_rad_s", triple(g->sigma_rad_s)},
                      {"spans", g->spans},
                      {"rejected_spans", g->rejected_spans}};
  } else {
    j["gyro_bias"] = nullptr;
  }
  Json phases = Json::object();
  for (const auto& [name, e] : m.per_phase) {
    phases[name] = {{"mre", estimated(e, e.mre)},
                    {"mae_m", estimated(e, e.mae_m)},
                    {"coverage", number(e.coverage)},
                    {"slices", e.eligible}};
  }
  j["per_phase"] = std::move(phases);
  j["settings"] = std::move(settings);
  // Phase names come from a CSV file: replace what is not UTF-8 rather than fail.
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

std::string summary_text(const Metrics& m) {
  char buf[1024];
  std::string s;
  std::snprintf(buf, sizeof buf, "events     %lld over %.2f s, %lld slices; mean %.2f MEPS, peak %.2f MEPS\n",
                static_cast<long long>(m.events_total), m.duration_s, static_cast<long long>(m.slices), m.mean_meps,
                m.peak_meps);
  s += buf;
  if (m.slices_shed > 0) {
    std::snprintf(
        buf, sizeof buf, "shedding   %lld of %lld slices shed; %.1f %% of the events used\n",
        static_cast<long long>(m.slices_shed), static_cast<long long>(m.slices),
        m.events_total > 0 ? 100.0 * static_cast<double>(m.events_used) / static_cast<double>(m.events_total) : 100.0);
    s += buf;
  }
  if (m.slices_binned > 0) {
    std::snprintf(buf, sizeof buf, "binning    %lld of %lld slices' flow binned 2x2\n",
                  static_cast<long long>(m.slices_binned), static_cast<long long>(m.slices));
    s += buf;
  }
  if (m.error.eligible > 0) {
    if (m.error.estimated == 0) {
      std::snprintf(buf, sizeof buf, "accuracy   no estimate in %lld slices with truth\n",
                    static_cast<long long>(m.error.eligible));
    } else {
      std::snprintf(buf, sizeof buf, "accuracy   MRE %.1f %%, MAE %.2f m, RMSE %.2f m, p90 %.1f %% (truth >= %.1f m)\n",
                    100 * m.error.mre, m.error.mae_m, m.error.rmse_m, 100 * m.error.p90_rel_error, m.min_gt_m);
    }
    s += buf;
    if (m.raw.estimated > 0) {
      std::snprintf(buf, sizeof buf, "raw        MRE %.1f %% before the output filter\n", 100 * m.raw.mre);
      s += buf;
    }
    if (m.error.estimated > 0) {
      std::snprintf(buf, sizeof buf, "coverage   %.1f %% of %lld slices with truth (%.1f %% fresh, %.1f %% held)\n",
                    100 * m.error.coverage, static_cast<long long>(m.error.eligible), 100 * m.fresh_fraction,
                    100 * m.held_fraction);
      s += buf;
      if (m.within_2sigma) {
        std::snprintf(buf, sizeof buf, "sigma      %.1f %% of the errors within 2 sigma\n", 100 * *m.within_2sigma);
        s += buf;
      }
      for (const auto& [name, e] : m.per_phase) {
        std::snprintf(buf, sizeof buf, "  %-9s MRE %5.1f %%, coverage %5.1f %% (%lld slices)\n", name.c_str(),
                      100 * e.mre, 100 * e.coverage, static_cast<long long>(e.eligible));
        s += buf;
      }
    }
  } else {
    s += "accuracy   no ground truth at or above the floor\n";
  }
  if (const auto& d = m.travel_direction) {
    std::snprintf(
        buf, sizeof buf,
        "direction  angle of attack %.2f +- %.2f deg, sideslip %.2f +- %.2f deg, from the flow of %d slices\n",
        d->angle_of_attack_deg, d->angle_of_attack_sigma_deg, d->sideslip_deg, d->sideslip_sigma_deg, d->slices);
    s += buf;
  }
  if (const auto& g = m.gyro_bias) {
    constexpr double deg = 180 / std::numbers::pi;
    std::snprintf(buf, sizeof buf,
                  "gyro bias  (%.3f, %.3f, %.3f) +- (%.3f, %.3f, %.3f) deg/s in the IMU frame, learnt over %d spans",
                  deg * g->bias_rad_s.x(), deg * g->bias_rad_s.y(), deg * g->bias_rad_s.z(), deg * g->sigma_rad_s.x(),
                  deg * g->sigma_rad_s.y(), deg * g->sigma_rad_s.z(), g->spans);
    s += buf;
    // A span left out is an attitude that jumped (an EKF's heading reset): worth a look at the log.
    if (g->rejected_spans > 0) {
      std::snprintf(buf, sizeof buf, " (%d left out as outliers)", g->rejected_spans);
      s += buf;
    }
    s += "\n";
  }
  std::snprintf(buf, sizeof buf, "real time  %.1f %% of slices within their window, mean %.2f ms per slice\n",
                100 * m.realtime_fraction, m.mean_process_ms);
  s += buf;
  return s;
}

}  // namespace evalt
