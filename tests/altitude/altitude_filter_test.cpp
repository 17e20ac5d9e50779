#include "evalt/altitude/altitude_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

TEST(AltitudeFilter, StartsFromTheFirstValidEstimateNotFromZero) {
  AltitudeFilter f;
  EXPECT_FALSE(f.update(0, std::nullopt).altitude_m.has_value());
  const auto first = f.update(20'000, 18.0);
  ASSERT_TRUE(first.altitude_m);
  EXPECT_EQ(*first.altitude_m, 18.0);
}

TEST(AltitudeFilter, LowPassStepIsKTimesDt) {
  AltitudeFilter f;  // K = 2.5 1/s
  f.update(0, 10.0);
  const auto next = f.update(20'000, 20.0);  // dt = 0.02 s: 10 + 2.5 * 0.02 * 10 = 10.5
  EXPECT_DOUBLE_EQ(*next.altitude_m, 10.5);
  EXPECT_FALSE(next.held());
}

TEST(AltitudeFilter, HoldsAndSaysSoWithoutAnEstimate) {
  AltitudeFilter f;
  f.update(0, 10.0);
  f.update(20'000, 20.0);
  const auto held = f.update(40'000, std::nullopt);
  EXPECT_TRUE(held.held());
  EXPECT_DOUBLE_EQ(*held.altitude_m, 10.5);
  // dt runs from the last measurement: the held slice does not count, 0.04 s.
  EXPECT_DOUBLE_EQ(*f.update(60'000, 20.0).altitude_m, 10.5 + 2.5 * 0.04 * 9.5);
}

TEST(AltitudeFilter, ALongGapCannotOvershoot) {
  AltitudeFilter f;
  f.update(0, 10.0);
  EXPECT_DOUBLE_EQ(*f.update(5'000'000, 20.0).altitude_m, 20.0);
}

/// Lag at the end of a 20 s descent at `rate` m/s from 20 m, measured without noise.
double ramp_lag(AltitudeFilterMode mode, double rate) {
  AltitudeFilter f({.mode = mode});
  double truth = 20, out = 0;
  for (std::int64_t t = 0; t <= 20'000'000; t += 20'000) {
    truth = 20 - rate * static_cast<double>(t) * 1e-6;
    out = *f.update(t, truth).altitude_m;
  }
  return out - truth;
}

TEST(AltitudeFilter, KalmanFollowsADescentThatTheLowPassLags) {
  const double lp = ramp_lag(AltitudeFilterMode::low_pass, 0.75);
  const double kf = ramp_lag(AltitudeFilterMode::kalman, 0.75);
  std::printf("lag on a 0.75 m/s descent: low-pass %.3f m, kalman %.3f m\n", lp, kf);
  // The discrete first-order lag: v dt (1 - K dt) / (K dt), i.e. v / K less one step.
  EXPECT_NEAR(lp, 0.75 * 0.02 * (1 - 2.5 * 0.02) / (2.5 * 0.02), 1e-3);
  EXPECT_LT(std::abs(kf), 0.03);
}

TEST(AltitudeFilter, KalmanEstimatesTheVerticalRate) {
  AltitudeFilter f({.mode = AltitudeFilterMode::kalman});
  FilteredAltitude out;
  for (std::int64_t t = 0; t <= 10'000'000; t += 20'000) out = f.update(t, 30 - 1.5 * static_cast<double>(t) * 1e-6);
  EXPECT_NEAR(out.vertical_rate_mps, -1.5, 0.05);
}

/// The robust filter fed one estimate (or none) per 20 ms slice at 15 m/s, each with a 5 %
/// sigma; returns the states, "f", "h" or "-", and whether each was rejected ("r").
struct RobustRun {
  AltitudeFilter filter{{.mode = AltitudeFilterMode::robust}};
  std::string states;
  std::vector<FilteredAltitude> outputs;
  std::int64_t t_us = 0;
  void feed(std::initializer_list<std::optional<double>> estimates) {
    for (const std::optional<double>& raw : estimates) {
      const FilteredAltitude out = filter.update(t_us, raw, raw ? 0.05 * *raw : 0, 15);
      t_us += 20'000;
      states += out.state == AltitudeState::fresh ? 'f' : out.state == AltitudeState::held ? 'h' : '-';
      if (out.rejected) states += 'r';
      outputs.push_back(out);
    }
  }
};

TEST(RobustAltitudeFilter, AnOutlierFirstDoesNotStartIt) {
  // The sparse first slice of a real flight: 1.19 m against 9 m.
  RobustRun run;
  run.feed({1.19, 9.0, 9.1, 8.9, 9.0});
  EXPECT_EQ(run.states, "--fff");  // started when 9.1 confirmed 9.0
  EXPECT_NEAR(*run.outputs[2].altitude_m, 9.05, 0.01);
  for (std::size_t i = 2; i < run.outputs.size(); ++i) EXPECT_NEAR(*run.outputs[i].altitude_m, 9, 0.2);
}

TEST(RobustAltitudeFilter, AnOutlierLaterIsRejectedAndHeld) {
  RobustRun run;
  run.feed({10.0, 10.0, 10.0, 10.0, 30.0, 10.0});
  EXPECT_EQ(run.states, "-fffhrf");
  EXPECT_NEAR(*run.outputs[4].altitude_m, 10, 0.05);
  EXPECT_TRUE(run.outputs[4].held());
}

TEST(RobustAltitudeFilter, AShortRunOfOutliersIsRejectedAStepInTruthRestartsIt) {
  RobustRun run;
  run.feed({10.0, 10.0, 10.0, 30.0, 31.0, 29.0, 30.0, 10.0});  // four outliers, then the truth again
  EXPECT_EQ(run.states, "-ffhrhrhrhrf");
  EXPECT_NEAR(*run.outputs.back().altitude_m, 10, 0.1);
  RobustRun step;
  step.feed({10.0, 10.0, 10.0, 20.0, 20.0, 20.0, 20.0, 20.0, 20.0});  // a step: the fifth rejection restarts
  EXPECT_EQ(step.states, "-ffhrhrhrhrff");
  EXPECT_NEAR(*step.outputs[7].altitude_m, 20, 0.05);
}

TEST(RobustAltitudeFilter, AGapLongerThanTheHoldEndsTheAltitude) {
  RobustRun run;
  run.feed({10.0, 10.0});
  for (int i = 0; i < 20; ++i) run.feed({std::nullopt});  // 400 ms: held to 300 ms, then none
  run.feed({12.0, 12.0});
  EXPECT_EQ(run.states, "-f" + std::string(15, 'h') + std::string(5, '-') + "-f");
  EXPECT_FALSE(run.outputs[17].altitude_m.has_value());
  EXPECT_NEAR(*run.outputs.back().altitude_m, 12, 0.01);
}

TEST(RobustAltitudeFilter, TheVerticalRateIsBoundedByTheFlightPath) {
  // Estimates climbing at 10 m/s with the airspeed at 15 m/s: at most 15 sin 15 deg = 3.9 m/s.
  RobustRun run;
  for (int i = 0; i < 100; ++i) run.feed({20.0 + 10.0 * 0.02 * i});
  EXPECT_LE(run.outputs.back().vertical_rate_mps, 15 * std::sin(15 * std::numbers::pi / 180) + 1e-9);
  EXPECT_GT(run.outputs.back().vertical_rate_mps, 3.0);
}

TEST(RobustAltitudeFilter, FollowsASteadyDescentToTheGroundWithoutLag) {
  // 1 m/s from 20 m to 1 m: d ln h / dt grows twentyfold, so a constant rate in log altitude
  // would lag near the ground; in metres the descent is constant.
  RobustRun run;
  for (int i = 0; i <= 950; ++i) run.feed({20.0 - 1.0 * 0.02 * i});
  const FilteredAltitude& last = run.outputs.back();
  ASSERT_TRUE(last.altitude_m);
  EXPECT_NEAR(*last.altitude_m, 1.0, 0.01);
  EXPECT_NEAR(last.vertical_rate_mps, -1.0, 0.01);
  EXPECT_EQ(ramp_lag(AltitudeFilterMode::robust, 0.75) < 0.01, true);
}

TEST(RobustAltitudeFilter, ALargeDownwardCorrectionNeverCrossesTheGround) {
  // Started at 1 m with an unknown rate, four slices without an estimate, then a confident
  // 0.3 m: linearised in metres the correction went below zero and stuck at the 1 cm floor.
  // (The rate the step leaves still overshoots, to 0.07 m, until the rejections restart it.)
  AltitudeFilter f({.mode = AltitudeFilterMode::robust});
  std::int64_t t = 0;
  f.update(t, 1.0, 0.05, 11.5);
  f.update(t += 50'000, 1.0, 0.05, 11.5);
  for (int i = 0; i < 4; ++i) f.update(t += 50'000, std::nullopt, 0, 11.5);
  for (int i = 0; i < 10; ++i) {
    const FilteredAltitude out = f.update(t += 50'000, 0.3, 0.015, 11.5);
    if (out.altitude_m) {
      EXPECT_GT(*out.altitude_m, 0.05) << i;
      EXPECT_LT(*out.altitude_m, 1.0) << i;
    }
  }
  const FilteredAltitude last = f.update(t += 50'000, 0.3, 0.015, 11.5);
  ASSERT_TRUE(last.altitude_m);
  EXPECT_NEAR(*last.altitude_m, 0.3, 0.03);
}

/// A landing at 0.9 m/s from 4 m whose estimates read 15 % high at first and true after 1 s
/// (a sparse start), then a hold of 250 ms; with `rate`, each slice brings the true vertical
/// rate. Returns the outputs from the hold's last slice, with and without the rate.
struct HoldAfterABiasedRun {
  FilteredAltitude with_rate, without_rate;
  double truth = 0;
  int rates_used_fresh = 0, rates_used_held = 0;
};
HoldAfterABiasedRun hold_after_a_biased_run(VerticalRate rate) {
  HoldAfterABiasedRun r;
  AltitudeFilter with({.mode = AltitudeFilterMode::robust}), without({.mode = AltitudeFilterMode::robust});
  const auto truth = [](double t) { return 4.0 - 0.9 * t; };
  std::int64_t t_us = 0;
  for (int i = 0; i < 50; ++i, t_us += 25'000) {
    const double t = t_us * 1e-6;
    const double raw = truth(t) * (1 + 0.15 * std::max(0.0, 1 - t));
    const FilteredAltitude a = with.update(t_us, raw, 0.05 * raw, 12, 0, rate);
    const FilteredAltitude b = without.update(t_us, raw, 0.05 * raw, 12);
    // Where an estimate is taken, it sets the rate: the same output to the last bit.
    EXPECT_EQ(a.altitude_m, b.altitude_m) << i;
    r.rates_used_fresh += a.rate_used;
  }
  for (int i = 0; i < 10; ++i, t_us += 25'000) {
    r.with_rate = with.update(t_us, std::nullopt, 0, 12, 0, rate);
    r.without_rate = without.update(t_us, std::nullopt, 0, 12);
    r.rates_used_held += r.with_rate.rate_used;
  }
  r.truth = truth((t_us - 25'000) * 1e-6);
  return r;
}

TEST(RobustAltitudeFilter, AHoldPredictsWithTheVelocitysRateNotTheOneABiasedRunLeft) {
  const HoldAfterABiasedRun r = hold_after_a_biased_run({-0.9, 0.1, 12});
  ASSERT_TRUE(r.with_rate.altitude_m && r.without_rate.altitude_m);
  EXPECT_EQ(r.rates_used_fresh, 0);
  EXPECT_EQ(r.rates_used_held, 10);
  EXPECT_TRUE(r.with_rate.held());
  // The estimates fell faster than the truth (their bias shrank): their rate overshoots.
  EXPECT_LT(r.without_rate.vertical_rate_mps, -1.2);
  // Each slice's rate is weighed against the filter's (the terrain's 0.36 m/s of sigma at 12
  // m/s counted): nearer the truth, not all the way.
  EXPECT_LT(std::abs(r.with_rate.vertical_rate_mps + 0.9), 0.5 * std::abs(r.without_rate.vertical_rate_mps + 0.9))
      << r.with_rate.vertical_rate_mps << " against " << r.without_rate.vertical_rate_mps << " m/s";
  const double with_error = std::abs(*r.with_rate.altitude_m - r.truth);
  const double without_error = std::abs(*r.without_rate.altitude_m - r.truth);
  EXPECT_LT(with_error, 0.5 * without_error) << with_error << " m against " << without_error << " m";
}

TEST(RobustAltitudeFilter, ARateFarFromTheAltitudesIsNotBelieved) {
  // 10 m/s of climb against a descent the estimates have set to 0.1 m/s or so: gated.
  const HoldAfterABiasedRun r = hold_after_a_biased_run({10, 0.1, 12});
  ASSERT_TRUE(r.with_rate.altitude_m);
  EXPECT_EQ(r.rates_used_held, 0);
  EXPECT_EQ(r.with_rate.altitude_m, r.without_rate.altitude_m);
  // Hostile rates are no rates; with the rate switched off neither is a good one.
  // (A sigma of 0 with no speed is a rate known exactly: none either.)
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  for (const VerticalRate hostile :
       {VerticalRate{nan, 0.1, 12}, VerticalRate{-0.9, -1, 12}, VerticalRate{-0.9, inf, 12},
        VerticalRate{-0.9, 0.1, nan}, VerticalRate{-0.9, 0.1, -12}, VerticalRate{-0.9, 0, 0},
        VerticalRate{1e300, 0.1, 12}}) {
    const HoldAfterABiasedRun h = hold_after_a_biased_run(hostile);
    EXPECT_EQ(h.rates_used_held, 0);
    EXPECT_EQ(h.with_rate.altitude_m, h.without_rate.altitude_m);
  }
  AltitudeFilter off({.mode = AltitudeFilterMode::robust, .use_vertical_rate = false});
  off.update(0, 4.0, 0.2, 12);
  off.update(25'000, 4.0, 0.2, 12);
  EXPECT_FALSE(off.update(50'000, std::nullopt, 0, 12, 0, VerticalRate{-0.9, 0.1, 12}).rate_used);
}

TEST(RobustAltitudeFilter, ItsSigmaFollowsTheEstimatesSigma) {
  AltitudeFilter tight({.mode = AltitudeFilterMode::robust}), loose({.mode = AltitudeFilterMode::robust});
  std::vector<FilteredAltitude> a, b;
  for (std::int64_t t = 0; t < 2'000'000; t += 20'000) {
    a.push_back(tight.update(t, 10.0, 0.1, 15));
    b.push_back(loose.update(t, 10.0, 1.0, 15));
  }
  ASSERT_TRUE(a[1].sigma_m && b[1].sigma_m);
  const double shared = AltitudeFilterConfig{}.shared_relative_sigma;
  ASSERT_GT(shared, 0.005);
  // At the start, from two estimates: sqrt(sigma^2 / 2 + shared^2) of 10 m, times what the
  // consistency check assumes before it has seen any innovations.
  const double startup = AltitudeFilterConfig{}.startup_sigma_inflation;
  EXPECT_EQ(a[1].sigma_inflation, startup);
  EXPECT_NEAR(*a[1].sigma_m, startup * 10 * std::sqrt(0.01 * 0.01 / 2 + shared * shared), 1e-9);
  EXPECT_NEAR(*b[1].sigma_m, startup * 10 * std::sqrt(0.1 * 0.1 / 2 + shared * shared), 1e-9);
  // Later: never below the shared part, however many estimates agree, nor below the
  // velocity's error, which consecutive slices share too.
  EXPECT_GE(*a.back().sigma_m, 10 * shared);
  EXPECT_LT(*a.back().sigma_m, 10 * shared + 0.01);
  AltitudeFilter windy({.mode = AltitudeFilterMode::robust});
  FilteredAltitude w;
  for (std::int64_t t = 0; t < 2'000'000; t += 20'000) w = windy.update(t, 10.0, 0.1, 15, 0.04);
  EXPECT_GE(*w.sigma_m, 10 * std::hypot(shared, 0.04));
  EXPECT_LT(*w.sigma_m, 10 * std::hypot(shared, 0.04) + 0.01);
  EXPECT_GT(*b.back().sigma_m, *a.back().sigma_m);
  EXPECT_LT(*b.back().sigma_m, *b[1].sigma_m);
  // An estimate claiming no better than 50 % is none.
  AltitudeFilter vague({.mode = AltitudeFilterMode::robust});
  for (std::int64_t t = 0; t < 200'000; t += 20'000)
    EXPECT_EQ(vague.update(t, 10.0, 6.0, 15).state, AltitudeState::none);
}

/// A level flight at 20 m, 50 estimates a second for 8 s, each claiming `claimed` (relative)
/// while it errs by `actual` (relative): white, or with consecutive errors correlated by
/// `correlation` (a first-order process, its standard deviation still `actual`).
struct Consistency {
  double inflation = 0;                                                // at the end
  double within_2_sigma = 0, mean_relative_sigma = 0, mean_error = 0;  // over the last 6 s
};
Consistency run_consistency(double claimed, double actual, double correlation, unsigned seed) {
  AltitudeFilter filter({.mode = AltitudeFilterMode::robust});
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  Consistency c;
  double error = actual * gauss(rng);
  int n = 0, within = 0;
  for (int i = 0; i < 400; ++i) {
    const double fresh = gauss(rng);
    error = correlation * error + std::sqrt(1 - correlation * correlation) * actual * fresh;
    const double raw = 20 * std::exp(error);
    const FilteredAltitude out = filter.update(i * 20'000, raw, claimed * raw, 15);
    c.inflation = out.sigma_inflation;
    if (i < 100 || !out.altitude_m || !out.sigma_m) continue;
    ++n;
    within += std::abs(*out.altitude_m - 20) <= 2 * *out.sigma_m ? 1 : 0;
    c.mean_relative_sigma += *out.sigma_m / 20;
    c.mean_error += std::abs(*out.altitude_m / 20 - 1);
  }
  c.within_2_sigma = n > 0 ? static_cast<double>(within) / n : 0;
  c.mean_relative_sigma /= std::max(n, 1);
  c.mean_error /= std::max(n, 1);
  return c;
}

TEST(RobustAltitudeFilter, TheConsistencyCheckLeavesHonestSigmasAlone) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Consistency c = run_consistency(0.03, 0.03, 0, seed);
    EXPECT_LT(c.inflation, 1.4) << seed;
    EXPECT_GE(c.within_2_sigma, 0.9) << seed;
  }
}

TEST(RobustAltitudeFilter, TheConsistencyCheckWidensTheSigmaToTheRealScatter) {
  // Estimates that scatter three times as wide as they claim, as on a photograph whose
  // features' errors are not independent: the sigma widens about threefold, and covers.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Consistency honest = run_consistency(0.09, 0.09, 0, seed);
    const Consistency c = run_consistency(0.03, 0.09, 0, seed);
    std::printf("seed %u: inflation %.2f, within 2 sigma %.2f, error %.4f (told the truth: %.4f)\n", seed, c.inflation,
                c.within_2_sigma, c.mean_error, honest.mean_error);
    EXPECT_GT(c.inflation, 2.3) << seed;
    EXPECT_LT(c.inflation, 3.7) << seed;
    EXPECT_GE(c.within_2_sigma, 0.9) << seed;
    // Judged by the sigmas found, the gate keeps both sides of the scatter, and the filter
    // still averages: its error is a fraction of a single estimate's (7 % on average).
    EXPECT_LT(c.mean_error, 0.02) << seed;
  }
}

TEST(RobustAltitudeFilter, TheConsistencyCheckWidensTheSigmaForErrorsThatSlicesShare) {
  // As honest as claimed slice by slice, but consecutive errors correlated over about 10
  // slices (0.2 s): averaging gains less than the filter counts on, and the innovations show it.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Consistency white = run_consistency(0.05, 0.05, 0, seed);
    const Consistency c = run_consistency(0.05, 0.05, 0.9, seed);
    std::printf("seed %u: inflation %.2f, within 2 sigma %.2f, sigma %.4f (white: %.4f)\n", seed, c.inflation,
                c.within_2_sigma, c.mean_relative_sigma, white.mean_relative_sigma);
    // The check sees five lags of a correlation that lasts longer; with the floor widened as
    // well, 93-97 % within 2 sigma over these seeds, 49-77 % unwidened.
    EXPECT_GT(c.inflation, 1.5) << seed;
    EXPECT_GT(c.mean_relative_sigma, 1.5 * white.mean_relative_sigma) << seed;
    EXPECT_GE(c.within_2_sigma, 0.85) << seed;
  }
}

TEST(RobustAltitudeFilter, AWrongTrackThatFewEstimatesConfirmDoesNotLast) {
  // Started on 50 m, then four estimates of 100 for every one of 50: the rejections outweigh
  // the acceptances and the filter moves to 100 (it would lock on 50 if an accepted estimate
  // cleared the count).
  RobustRun run;
  run.feed({50.0, 50.0});
  for (int i = 0; i < 10; ++i) run.feed({100.0, 100.0, 100.0, 100.0, 50.0});
  EXPECT_NEAR(*run.outputs[run.outputs.size() - 2].altitude_m, 100, 1);
}

TEST(RobustAltitudeFilter, AfterAGapLongerThanTheHoldOneEstimateDoesNotReviveIt) {
  AltitudeFilter f({.mode = AltitudeFilterMode::robust});
  for (std::int64_t t = 0; t < 200'000; t += 20'000) f.update(t, 100.0, 5.0, 20);
  EXPECT_EQ(f.update(10'200'000, 30.0, 1.5, 20).state, AltitudeState::none);
  EXPECT_EQ(f.update(10'220'000, 30.0, 1.5, 20).state, AltitudeState::fresh);
}

TEST(RobustAltitudeFilter, HostileNumbersNeverMakeANaN) {
  AltitudeFilter f({.mode = AltitudeFilterMode::robust});
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  std::int64_t t = 0;
  for (const double sigma : {5.0, inf, nan, -1.0, 1e-300, 1e300, 5.0, 5.0}) {
    for (const double speed : {20.0, inf, nan, -5.0, 1e300}) {
      for (const double raw : {100.0, 1e-200, 1e200, inf, nan, 100.0}) {
        // The shared budget as hostile as the rest, in turn.
        const double budgets[] = {0.02, inf, nan, -1.0, 5.0};
        const double budget = budgets[static_cast<std::size_t>(t / 20'000) % 5];
        const FilteredAltitude out = f.update(t, raw, sigma, speed, budget);
        t += 20'000;
        ASSERT_TRUE(std::isfinite(out.sigma_inflation) && out.sigma_inflation >= 1);
        if (out.altitude_m) {
          ASSERT_TRUE(std::isfinite(*out.altitude_m));
          ASSERT_TRUE(out.sigma_m && std::isfinite(*out.sigma_m));
          ASSERT_TRUE(std::isfinite(out.vertical_rate_mps));
        }
      }
    }
  }
  // It still follows the truth afterwards.
  FilteredAltitude out;
  for (int i = 0; i < 20; ++i, t += 20'000) out = f.update(t, 40.0, 2.0, 20);
  ASSERT_TRUE(out.altitude_m);
  EXPECT_NEAR(*out.altitude_m, 40, 0.5);
}

TEST(AltitudeFilter, NamesParseAndConfigIsChecked) {
  EXPECT_EQ(parse_altitude_filter_mode("kalman"), AltitudeFilterMode::kalman);
  EXPECT_THROW(parse_altitude_filter_mode("ekf"), ConfigError);
  EXPECT_THROW(AltitudeFilter({.gain_per_s = 0}), ConfigError);
  EXPECT_EQ(parse_altitude_filter_mode("robust"), AltitudeFilterMode::robust);
  EXPECT_THROW(AltitudeFilter({.mode = AltitudeFilterMode::robust, .gate_sigma = 1, .huber_sigma = 2}), ConfigError);
  EXPECT_THROW(AltitudeFilter({.mode = AltitudeFilterMode::robust, .terrain_slope_sigma = 1.5}), ConfigError);
  EXPECT_THROW(AltitudeFilter({.mode = AltitudeFilterMode::robust, .terrain_slope_sigma = -0.1}), ConfigError);
  // A window too short for the check to say anything, lags beyond half of it, inflations
  // below 1 or a start beyond the most.
  const auto config = [](int window, int lags, double most, double startup) {
    AltitudeFilterConfig c{.mode = AltitudeFilterMode::robust};
    c.consistency_window = window;
    c.consistency_lags = lags;
    c.max_sigma_inflation = most;
    c.startup_sigma_inflation = startup;
    return c;
  };
  EXPECT_NO_THROW(AltitudeFilter(config(11, 5, 10, 1.5)));
  EXPECT_THROW(AltitudeFilter(config(10, 4, 10, 1.5)), ConfigError);
  EXPECT_THROW(AltitudeFilter(config(100, 50, 10, 1.5)), ConfigError);
  EXPECT_THROW(AltitudeFilter(config(100, 2'000'000'000, 10, 1.5)), ConfigError);
  EXPECT_THROW(AltitudeFilter(config(100, -1, 10, 1.5)), ConfigError);
  EXPECT_THROW(AltitudeFilter(config(100, 5, 0.5, 1)), ConfigError);
  EXPECT_THROW(AltitudeFilter(config(100, 5, 3, 4)), ConfigError);
}

TEST(RobustAltitudeFilter, ResetForgetsTheConsistencyChecksInnovations) {
  AltitudeFilter f({.mode = AltitudeFilterMode::robust});
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss(0, 1);
  FilteredAltitude out;
  for (int i = 0; i < 200; ++i) {
    const double raw = 20 * std::exp(0.15 * gauss(rng));  // five times the 3 % claimed
    out = f.update(i * 20'000, raw, 0.03 * raw, 15);
  }
  EXPECT_GT(out.sigma_inflation, 3);
  f.reset();
  // Back to the start's assumption, then what the new estimates say.
  const double startup = AltitudeFilterConfig{}.startup_sigma_inflation;
  EXPECT_EQ(f.update(10'000'000, 20.0, 0.6, 15).sigma_inflation, startup);
  for (int i = 1; i < 200; ++i) {
    const double raw = 20 * std::exp(0.03 * gauss(rng));
    out = f.update(10'000'000 + i * 20'000, raw, 0.03 * raw, 15);
  }
  EXPECT_LT(out.sigma_inflation, 1.4);
}

}  // namespace
}  // namespace evalt
