#include "evalt/sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "evalt/core/error.hpp"
#include "evalt/geometry/frames.hpp"
#include "evalt/sim/flight_simulator.hpp"

namespace evalt::sim {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

/// The body rate from differencing the attitude: vee(R^T dR/dt).
Eigen::Vector3d numeric_rate(const Trajectory& t, double at) {
  const double h = 1e-4;
  const Eigen::Matrix3d R = t.state(at).R_world_body;
  const Eigen::Matrix3d dR = (t.state(at + h).R_world_body - t.state(at - h).R_world_body) / (2 * h);
  const Eigen::Matrix3d W = R.transpose() * dR;
  return {0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1))};
}

TEST(Trajectory, BodyRatesMatchTheDifferencedAttitude) {
  for (const auto scenario : {Scenario::mission, Scenario::turn, Scenario::rotation, Scenario::landing}) {
    const Trajectory t({scenario});
    for (double at = 0.5; at < t.duration() - 0.5; at += t.duration() / 37) {
      const Eigen::Vector3d analytic = t.state(at).rate_body;
      EXPECT_LT((analytic - numeric_rate(t, at)).norm(), 2e-3 + 1e-3 * analytic.norm())
          << to_string(scenario) << " at " << at << " s: " << analytic.transpose() << " vs "
          << numeric_rate(t, at).transpose();
    }
  }
}

TEST(Trajectory, ACoordinatedTurnHasYawRateGTanBankOverV) {
  const Trajectory t({Scenario::turn});
  const double at = 15, h = 0.01;
  const FlightState s = t.state(at);
  double dyaw = t.state(at + h).yaw - t.state(at - h).yaw;
  if (dyaw > std::numbers::pi) dyaw -= 2 * std::numbers::pi;
  if (dyaw < -std::numbers::pi) dyaw += 2 * std::numbers::pi;
  EXPECT_NEAR(dyaw / (2 * h), 9.81 * std::tan(40 * deg) / 15, 0.01);
  // The Euler roll of the body is the bank (plus the angle of attack's small share).
  EXPECT_NEAR(s.roll, 40 * deg, 1.5 * deg);
  EXPECT_EQ(s.phase, "turn");
}

TEST(Trajectory, MissionFollowsTheThesisProfile) {
  const Trajectory t({Scenario::mission});
  EXPECT_DOUBLE_EQ(t.duration(), 100);
  EXPECT_NEAR(t.state(5).altitude, 20, 1e-9);
  EXPECT_NEAR(t.state(23).altitude, 15, 1e-9);
  EXPECT_NEAR(t.state(42).altitude, 20, 1e-9);
  EXPECT_NEAR(t.state(99.5).altitude, 0.5, 1e-9);
  double max_bank = 0, length = 0;
  for (double at = 0; at < 100; at += 0.1) {
    max_bank = std::max(max_bank, std::abs(t.state(at).roll));
    length += t.state(at).velocity.norm() * 0.1;
  }
  EXPECT_NEAR(max_bank, 30 * deg, 1.5 * deg);
  EXPECT_GT(length, 1200);
  EXPECT_LT(length, 1500);
  EXPECT_EQ(t.state(15).phase, "descent");
  EXPECT_EQ(t.state(30).phase, "climb");
  EXPECT_EQ(t.state(90).phase, "landing");
}

TEST(Trajectory, VelocityIsTheDerivativeOfPositionAndWindShiftsIt) {
  const Trajectory calm({Scenario::mission}),
      windy({.scenario = Scenario::mission, .wind_ned = Eigen::Vector3d(3, -2, 0)});
  for (const double at : {10.0, 50.0, 80.0}) {
    const double h = 0.01;
    const Eigen::Vector3d numeric = (windy.state(at + h).position - windy.state(at - h).position) / (2 * h);
    EXPECT_LT((numeric - windy.state(at).velocity).norm(), 0.01);
    EXPECT_LT((windy.state(at).velocity - calm.state(at).velocity - Eigen::Vector3d(3, -2, 0)).norm(), 1e-9);
    EXPECT_DOUBLE_EQ(windy.state(at).airspeed, calm.state(at).airspeed);
  }
}

TEST(Trajectory, GustsAreSmoothSeededAndOfTheAskedStrength) {
  const Trajectory::Config base{.scenario = Scenario::mission, .wind_ned = Eigen::Vector3d(0, 4, 0)};
  Trajectory::Config gusty = base;
  gusty.gust_mps = 2;
  gusty.gust_seed = 5;
  const Trajectory steady(base), a(gusty), again(gusty);
  gusty.gust_seed = 6;
  const Trajectory other(gusty);
  double sum_sq = 0, change = 0;
  int n = 0;
  for (double at = 0; at < 99; at += 0.05, ++n) {
    const Eigen::Vector2d g = a.state(at).velocity.head<2>() - steady.state(at).velocity.head<2>();
    EXPECT_LT((g - a.gust(at)).norm(), 1e-9);  // the gust is all that differs
    EXPECT_DOUBLE_EQ(a.state(at).airspeed, steady.state(at).airspeed);
    EXPECT_DOUBLE_EQ(a.state(at).velocity.z(), steady.state(at).velocity.z());
    EXPECT_LT((a.state(at).R_world_body - steady.state(at).R_world_body).norm(), 1e-12);
    EXPECT_LT((again.state(at).position - a.state(at).position).norm(), 1e-12);
    change = std::max(change, (other.gust(at) - a.gust(at)).norm());
    sum_sq += g.squaredNorm() / 2;
  }
  // 100 s holds a few periods of the slowest tones, so the rms is near, not at, the asked one.
  EXPECT_NEAR(std::sqrt(sum_sq / n), 2.0, 0.8);
  EXPECT_GT(change, 1.0);
  for (const double at : {10.0, 33.3, 80.0}) {
    const double h = 0.01;
    const Eigen::Vector3d numeric = (a.state(at + h).position - a.state(at - h).position) / (2 * h);
    EXPECT_LT((numeric - a.state(at).velocity).norm(), 0.01);
  }
  // Turbulence, not a steady wind: it changes by a good part of its strength within seconds.
  double swing = 0;
  for (double at = 0; at < 95; at += 1) swing = std::max(swing, (a.gust(at + 3) - a.gust(at)).norm());
  EXPECT_GT(swing, 1.0);
  gusty.gust_mps = -1;
  EXPECT_THROW(Trajectory{gusty}, ConfigError);
}

TEST(Trajectory, AStartedFlightIsTheScenarioFromThere) {
  const Trajectory whole({Scenario::mission}), banked({.scenario = Scenario::mission, .start_s = 50});
  EXPECT_DOUBLE_EQ(banked.duration(), 50);
  for (const double at : {0.0, 3.0, 20.0, 49.0}) {
    const FlightState a = banked.state(at), b = whole.state(50 + at);
    EXPECT_DOUBLE_EQ(a.t, at);
    EXPECT_DOUBLE_EQ(a.altitude, b.altitude);
    EXPECT_LT((a.position - b.position).norm(), 1e-9);
    EXPECT_LT((a.velocity - b.velocity).norm(), 1e-9);
    EXPECT_LT((a.R_world_body - b.R_world_body).norm(), 1e-9);
    EXPECT_LT((a.rate_body - b.rate_body).norm(), 1e-9);
    EXPECT_EQ(a.phase, b.phase);
  }
  EXPECT_NEAR(banked.state(0).roll, 30 * deg, 0.5 * deg);  // it begins in the turn's bank
  EXPECT_DOUBLE_EQ(Trajectory({.scenario = Scenario::mission, .duration_s = 4, .start_s = 50}).duration(), 4);
  EXPECT_THROW(Trajectory({.scenario = Scenario::mission, .start_s = 100}), ConfigError);
  EXPECT_THROW(Trajectory({.scenario = Scenario::mission, .start_s = -1}), ConfigError);
}

TEST(Trajectory, RotationPeaksAt150DegPerSecond) {
  const Trajectory t({Scenario::rotation});
  double peak = 0;
  for (double at = 0; at < t.duration(); at += 0.001) peak = std::max(peak, t.state(at).rate_body.norm());
  EXPECT_NEAR(peak, 150 * deg, 0.2 * deg);
  EXPECT_DOUBLE_EQ(t.state(3).position.z(), -3);
}

TEST(Trajectory, AccelerationIsTheDerivativeOfVelocity) {
  const Trajectory::Config gusty{.scenario = Scenario::mission, .wind_ned = Eigen::Vector3d(2, 1, 0), .gust_mps = 1.5};
  for (const Trajectory::Config& c : {Trajectory::Config{Scenario::mission}, gusty, Trajectory::Config{Scenario::turn},
                                      Trajectory::Config{Scenario::rotation}}) {
    const Trajectory t(c);
    for (double at = 0.5; at < t.duration() - 0.5; at += t.duration() / 29) {
      const double h = 1e-3;
      const Eigen::Vector3d numeric = (t.state(at + h).velocity - t.state(at - h).velocity) / (2 * h);
      EXPECT_LT((numeric - t.state(at).acceleration).norm(), 2e-3) << to_string(c.scenario) << " at " << at;
    }
  }
}

/// The quad scenario every 10 ms.
std::vector<FlightState> quad_states(const Trajectory& t) {
  std::vector<FlightState> out;
  for (double at = 0; at <= t.duration(); at += 0.01) out.push_back(t.state(at));
  return out;
}

TEST(Trajectory, QuadStatesAreConsistent) {
  const Eigen::Vector3d wind(3, -2, 0);
  const Trajectory t({.scenario = Scenario::quad, .wind_ned = wind});
  EXPECT_DOUBLE_EQ(t.duration(), 28);
  const Eigen::Vector3d g(0, 0, 9.81);
  for (double at = 0.01; at < t.duration() - 0.01; at += 0.137) {
    const FlightState s = t.state(at);
    const double h = 1e-4;
    const FlightState a = t.state(at - h), b = t.state(at + h);
    EXPECT_LT(((b.position - a.position) / (2 * h) - s.velocity).norm(), 1e-6) << at;
    EXPECT_LT(((b.velocity - a.velocity) / (2 * h) - s.acceleration).norm(), 1e-5) << at;
    // The analytic rate against the differenced attitude (its error is O(h^2)).
    EXPECT_LT((numeric_rate(t, at) - s.rate_body).norm(), 1e-6) << at;
    // The thrust along -z: the specific force a - g has no x or y component in the body.
    const Eigen::Vector3d f_body = s.R_world_body.transpose() * (s.acceleration - g);
    EXPECT_LT(f_body.head<2>().norm(), 1e-9) << at;
    EXPECT_LT(f_body.z(), -3) << at;
    EXPECT_LT((s.R_world_body.transpose() * s.R_world_body - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(s.R_world_body.determinant(), 1, 1e-12);
    // The nose along the ground velocity, and the Euler angles those of the attitude.
    EXPECT_NEAR(s.yaw, std::atan2(s.velocity.y(), s.velocity.x()), 1e-9) << at;
    EXPECT_LT((R_world_body(s.roll, s.pitch, s.yaw) - s.R_world_body).norm(), 1e-9) << at;
    EXPECT_DOUBLE_EQ(s.altitude, -s.position.z());
    EXPECT_NEAR(s.airspeed, (s.velocity - wind).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(s.t, at);
  }
  // Wind moves only the airspeed: the path is over the ground.
  const Trajectory calm({Scenario::quad});
  EXPECT_EQ(calm.state(5).position, t.state(5).position);
  EXPECT_EQ(calm.state(5).rate_body, t.state(5).rate_body);
  EXPECT_DOUBLE_EQ(calm.state(5).airspeed, calm.state(5).velocity.norm());
}

TEST(Trajectory, QuadFliesARaceWithinItsEnvelope) {
  const Trajectory t({Scenario::quad});
  double low = 1e9, high = 0, fastest = 0, slowest = 1e9, bank = 0, tilt = 0, pitch_up = 0, pitch_down = 0;
  double peak_rate = 0, rate_jump = 0, climb = 0, sink = 0;
  std::set<std::string_view> phases;
  const std::vector<FlightState> states = quad_states(t);
  for (std::size_t i = 0; i < states.size(); ++i) {
    const FlightState& s = states[i];
    low = std::min(low, s.altitude);
    high = std::max(high, s.altitude);
    fastest = std::max(fastest, s.velocity.norm());
    slowest = std::min(slowest, s.velocity.head<2>().norm());
    bank = std::max(bank, std::abs(s.roll));
    tilt = std::max(tilt, std::acos(s.R_world_body(2, 2)));
    pitch_up = std::max(pitch_up, s.pitch);
    pitch_down = std::min(pitch_down, s.pitch);
    peak_rate = std::max(peak_rate, s.rate_body.norm());
    climb = std::max(climb, -s.velocity.z());
    sink = std::max(sink, s.velocity.z());
    phases.insert(s.phase);
  }
  EXPECT_NEAR(low, 1.5, 1e-9);
  EXPECT_NEAR(high, 9, 1e-9);
  EXPECT_GT(fastest, 11);
  EXPECT_LT(fastest, 12);
  EXPECT_GT(slowest, 8);  // the heading along the velocity is always defined
  EXPECT_GT(bank, 35 * deg);
  EXPECT_LT(tilt, 41 * deg);
  EXPECT_LT(pitch_up, 10 * deg);  // braking raises the camera's view: kept small
  EXPECT_LT(pitch_down, -7 * deg);
  EXPECT_GT(peak_rate, 250 * deg);
  EXPECT_LT(peak_rate, 350 * deg);
  // The jerk is continuous (septic steps, smooth sines), so the rate is: it changes by at most
  // 30 rad/s^2 times the time between.
  for (double at = 0; at < t.duration(); at += 1e-3) {
    rate_jump = std::max(rate_jump, (t.state(at + 1e-3).rate_body - t.state(at).rate_body).norm());
  }
  EXPECT_LT(rate_jump, 30 * 1e-3);
  EXPECT_GT(climb, 2);
  EXPECT_GT(sink, 2);
  EXPECT_EQ(phases, (std::set<std::string_view>{"race", "slalom", "climb", "descent"}));
  EXPECT_EQ(t.state(8.4).phase, "slalom");
  EXPECT_EQ(t.state(18).phase, "descent");
}

TEST(Trajectory, TheQuadsCameraSeesTheGround) {
  // The simulator's default lens (71.6 degrees across, 4:3) 45 degrees below the nose.
  const Trajectory t({Scenario::quad});
  FlightSimulatorConfig config;
  const CameraModel camera = simulated_camera(config);
  double axis = 1e9, top = 1e9, sky = 0;
  for (const FlightState& s : quad_states(t)) {
    const Eigen::Matrix3d R = s.R_world_body * R_body_cam(45 * deg);
    const auto depression = [&](double x, double y) { return std::asin((R * camera.direction({x, y})).z()); };
    axis = std::min(axis, depression(camera.cx, camera.cy));
    top = std::min(top, depression(camera.cx, 0));  // the top of the central column: pitch-up's limit
    int above = 0, n = 0;
    for (int y = 0; y < camera.resolution.height; y += 16) {
      for (int x = 0; x < camera.resolution.width; x += 16, ++n) above += depression(x, y) <= 0;
    }
    sky = std::max(sky, static_cast<double>(above) / n);
  }
  EXPECT_GT(axis, 25 * deg);
  EXPECT_GT(top, 4 * deg);
  // Banked 40 degrees, the top corner on the outside of a turn rises above the horizon (from
  // 24 degrees of bank): never more than a tenth of the image.
  EXPECT_LT(sky, 0.1);
}

TEST(Trajectory, AStartedQuadIsTheScenarioFromThere) {
  const Trajectory whole({Scenario::quad}), later({.scenario = Scenario::quad, .start_s = 10});
  EXPECT_DOUBLE_EQ(later.duration(), 18);
  for (const double at : {0.0, 4.5, 17.0}) {
    const FlightState a = later.state(at), b = whole.state(10 + at);
    EXPECT_EQ(a.position, b.position);
    EXPECT_EQ(a.R_world_body, b.R_world_body);
    EXPECT_EQ(a.phase, b.phase);
  }
}

TEST(Trajectory, ZupPoseTurnsNedIntoXNorthYWestZUp) {
  FlightState s;
  s.position = Eigen::Vector3d(3, 4, -5);  // 5 m up
  s.R_world_body = R_world_body(30 * deg, 0, 0);
  const PoseSample p = zup_pose(s, 1'234'567);
  EXPECT_EQ(p.t, 1'234'567);
  EXPECT_EQ(p.px, 3);
  EXPECT_EQ(p.py, -4);
  EXPECT_EQ(p.pz, 5);
  // FRD to z-up, level, is half a turn about north; rolled 30 degrees right, 210 degrees, the
  // same as -150 degrees: q = (sin -75, 0, 0, cos -75), its w kept positive.
  EXPECT_NEAR(p.qx, std::sin(-75 * deg), 1e-15);
  EXPECT_NEAR(p.qy, 0, 1e-15);
  EXPECT_NEAR(p.qz, 0, 1e-15);
  EXPECT_NEAR(p.qw, std::cos(-75 * deg), 1e-15);
  EXPECT_EQ(R_zup_ned(), Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix());
}

TEST(Trajectory, NamesAndLimits) {
  EXPECT_EQ(parse_scenario("landing"), Scenario::landing);
  EXPECT_EQ(parse_scenario("quad"), Scenario::quad);
  EXPECT_EQ(to_string(Scenario::quad), "quad");
  EXPECT_EQ(parse_scenario("s-turn"), Scenario::s_turn);
  EXPECT_EQ(to_string(Scenario::s_turn), "s-turn");
  EXPECT_THROW(parse_scenario("loop"), ConfigError);
  EXPECT_THROW(Trajectory({Scenario::cruise, 1e5}), ConfigError);
  EXPECT_THROW(Trajectory({.scenario = Scenario::cruise, .sideslip_deg = 20}), ConfigError);
  EXPECT_THROW(Trajectory({.scenario = Scenario::cruise, .turn_coordination = -0.1}), ConfigError);
  EXPECT_THROW(Trajectory({.scenario = Scenario::cruise, .turn_coordination = 1.01}), ConfigError);
}

/// The body rate from two attitudes 2 h apart: log(R(t - h)^T R(t + h)) / 2h.
Eigen::Vector3d log_rate(const Trajectory& t, double at, double h) {
  const Eigen::AngleAxisd step(t.state(at - h).R_world_body.transpose() * t.state(at + h).R_world_body);
  return step.angle() / (2 * h) * step.axis();
}

TEST(Trajectory, SkiddingTurnRatesMatchTheDifferencedAttitude) {
  // At the heading table's samples (every 1 ms), where its linear interpolation is exact, the
  // attitudes differenced over 1 ms meet the gyro's rate to O(h^2).
  double worst = 0;
  for (const double k : {0.0, 0.3, 0.5, 1.0}) {
    const Trajectory t(
        {.scenario = Scenario::s_turn, .angle_of_attack_deg = 4, .sideslip_deg = 1.5, .turn_coordination = k});
    for (int ms = 500; ms < 29'500; ms += 731) {
      const double at = ms * 1e-3;
      const Eigen::Vector3d gyro = t.state(at).rate_body, numeric = log_rate(t, at, 1e-3);
      worst = std::max(worst, (gyro - numeric).norm());
      EXPECT_LT((gyro - numeric).norm(), 1e-6)
          << "coordination " << k << " at " << at << " s: " << gyro.transpose() << " vs " << numeric.transpose();
    }
  }
  std::printf("worst rate error %.2g rad/s\n", worst);
}

TEST(Trajectory, STurnHoldsBanksOfBothSignsAfterFiveLevelSeconds) {
  const Trajectory t({Scenario::s_turn});
  EXPECT_DOUBLE_EQ(t.duration(), 30);
  double low = 0, high = 0;
  for (double at = 0; at <= 30; at += 0.05) {
    const FlightState s = t.state(at);
    EXPECT_NEAR(s.altitude, 18, 1e-12);
    EXPECT_NEAR(s.velocity.norm(), 16, 1e-9);
    if (at <= 5) {
      EXPECT_NEAR(s.roll, 0, 1e-12) << at;
    }
    low = std::min(low, s.roll);
    high = std::max(high, s.roll);
  }
  EXPECT_NEAR(high, 35 * deg, 0.5 * deg);
  EXPECT_NEAR(low, -45 * deg, 0.5 * deg);
  for (const double at : {9.0, 12.0}) EXPECT_NEAR(t.state(at).roll, 35 * deg, 0.5 * deg) << at;
  for (const double at : {22.0, 25.0}) EXPECT_NEAR(t.state(at).roll, -45 * deg, 0.5 * deg) << at;
  EXPECT_NEAR(t.state(17).roll, 0, 1e-12);
  EXPECT_EQ(t.state(2).phase, "cruise");
  EXPECT_EQ(t.state(10).phase, "turn");
  EXPECT_EQ(t.state(17).phase, "cruise");
  EXPECT_EQ(t.state(23).phase, "turn");
  EXPECT_EQ(t.state(29.5).phase, "cruise");
}

TEST(Trajectory, CoordinatedTurnsKeepTheAirAnglesAndWindDoesNotChangeThem) {
  const Trajectory::Config calm{.scenario = Scenario::s_turn, .angle_of_attack_deg = 2.5, .sideslip_deg = -1.5};
  Trajectory::Config windy = calm;
  windy.wind_ned = Eigen::Vector3d(-3, 4, 0);
  windy.gust_mps = 1;
  for (const Trajectory::Config& c : {calm, windy}) {
    const Trajectory t(c);
    for (double at = 0; at <= 30; at += 0.37) {
      const FlightState s = t.state(at);
      EXPECT_NEAR(s.angle_of_attack, 2.5 * deg, 1e-12) << at;
      EXPECT_NEAR(s.sideslip, -1.5 * deg, 1e-12) << at;
    }
  }
  const FlightState level = Trajectory({.scenario = Scenario::cruise, .sideslip_deg = 2}).state(3);
  EXPECT_GT((level.R_world_body.transpose() * level.velocity).y(), 0.5);  // air from the right
  EXPECT_NEAR(level.yaw, -2 * deg, 1e-12);                                // the nose left of the path
}

TEST(Trajectory, UncoordinatedTurnsTurnThePitchIntoSideslip) {
  // The body keeps its pitch theta = a in a level bank phi: the air in the body is
  // (cos a, sin phi sin a, cos phi sin a), so beta = asin(sin phi sin a) ~ a sin(phi) and the
  // angle of attack atan(cos phi tan a) ~ a cos(phi).
  const double a = 2 * deg;
  const Trajectory skid({.scenario = Scenario::s_turn, .angle_of_attack_deg = 2, .turn_coordination = 0});
  const Trajectory half({.scenario = Scenario::s_turn, .angle_of_attack_deg = 2, .turn_coordination = 0.5});
  for (const double at : {3.0, 6.5, 10.0, 14.5, 17.0, 19.5, 23.0, 27.5}) {
    const FlightState s = skid.state(at);
    EXPECT_NEAR(s.pitch, a, 1e-12) << at;
    EXPECT_NEAR(s.sideslip, std::asin(std::sin(s.roll) * std::sin(a)), 1e-12) << at;
    EXPECT_NEAR(s.angle_of_attack, std::atan(std::cos(s.roll) * std::tan(a)), 1e-12) << at;
    EXPECT_NEAR(s.sideslip, a * std::sin(s.roll), 1e-5) << at;
    const FlightState m = half.state(at);
    EXPECT_NEAR(m.sideslip, s.sideslip / 2, 1e-3 * std::abs(s.sideslip) + 1e-12) << at;
  }
  EXPECT_NEAR(skid.state(10).sideslip / deg, 2 * std::sin(35 * deg), 1e-3);   // +1.15 degrees
  EXPECT_NEAR(skid.state(23).sideslip / deg, -2 * std::sin(45 * deg), 1e-3);  // -1.41 degrees
}

}  // namespace
}  // namespace evalt::sim
