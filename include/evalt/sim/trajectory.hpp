#pragma once
/// @file
/// Smooth fixed-wing and quadrotor trajectories with exact rates, for the flight simulator.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "evalt/core/samples.hpp"

namespace evalt::sim {

/// The flights `evalt simulate --scenario` offers.
enum class Scenario {
  mission,   ///< thesis 5.1: 20 m -> 15 m -> 20 m, a 30 degree turn, landing approach; ~100 s
  cruise,    ///< straight and level at 20 m, 15 m/s
  turn,      ///< sustained 40 degree bank at 20 m
  landing,   ///< the mission's final 25 s: approach from 20 m to touchdown
  rotation,  ///< camera fixed at 3 m, yawing +-60 degrees, peak 150 deg/s (the thesis' servo test)
  /// A racing quadrotor as in UZH-FPV, where the thesis validated: a figure-eight with two
  /// slaloms, climbs and a dive, 1.5-9 m over the ground, up to 11.4 m/s, 40 degrees of bank
  /// and up to 270 deg/s; the attitude follows the thrust, the nose the velocity. 28 s.
  quad,
  /// An s-turn over flat ground at 18 m, 16 m/s: 5 s level, a sustained 35 degree bank to the
  /// right, 2 s level, a sustained 45 degree bank to the left, level again; 30 s.
  s_turn,
};

/// The scenario's own length, s.
double scenario_length_s(Scenario s) noexcept;

/// Parses a scenario name; throws `ConfigError` otherwise.
Scenario parse_scenario(std::string_view name);
std::string_view to_string(Scenario s) noexcept;

/// The aircraft's state at one instant. World frame: north-east-down, ground at z = 0.
struct FlightState {
  double t = 0;                                        ///< seconds from the start
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, NED; altitude is -z
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< ground velocity, m/s, NED
  /// The ground velocity's derivative, m/s^2, NED (exact: from the profiles' derivatives);
  /// the accelerometer reads R_world_body^T (acceleration - g), g = (0, 0, 9.81).
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_world_body = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rate_body = Eigen::Vector3d::Zero();  ///< angular rate, body frame, rad/s
  double roll = 0, pitch = 0, yaw = 0;                  ///< Euler angles ZYX, rad
  double airspeed = 0;                                  ///< m/s, the speed through the air: |velocity - wind|
  /// The air-relative velocity v = R_world_body^T (velocity - wind) in the body frame as angles,
  /// rad: angle of attack atan2(v_z, v_x) (nose above the path: positive) and sideslip
  /// asin(v_y / |v|) (the air from the right: positive); both 0 below 0.1 m/s through the air.
  double angle_of_attack = 0, sideslip = 0;
  double altitude = 0;  ///< m above the ground
  /// cruise, descent, climb, turn, landing, static; the quad's race, slalom, climb, descent
  std::string_view phase;
};

/// The z-up world of motion-capture datasets (UZH-FPV's): x north, y west, z up, ground at
/// z = 0, from NED: R_zup_ned = diag(1, -1, -1).
Eigen::Matrix3d R_zup_ned();

/// The body's pose in that z-up world at `t_us` (a timestamp on any clock): its position, and
/// the body (FRD) to z-up rotation R_zup_ned R_world_body as a unit quaternion with qw >= 0.
PoseSample zup_pose(const FlightState& s, std::int64_t t_us);

/// A C2-smooth scalar profile through keyframes (value held between them, quintic
/// smoothstep transitions): value, first and second derivative are continuous.
class SmoothProfile {
public:
  struct Key {
    double t, value;
  };
  SmoothProfile() = default;
  explicit SmoothProfile(std::vector<Key> keys);
  /// Value, first and second derivative at t (held constant outside the keys).
  void eval(double t, double& v, double& dv, double& ddv) const;
  double operator()(double t) const;

private:
  std::vector<Key> keys_;
};

/// Kinematics of a fixed-wing flight, built from altitude, airspeed and bank profiles: heading
/// rate g tan(bank) / V, flight-path angle asin(climb rate / V), a constant angle of attack a
/// and sideslip b. A coordinated turn has the attitude R = Rz(heading) Ry(flight path) Rx(bank)
/// Rz(-b) Ry(a): the air stays at a and b in the body however it banks. An uncoordinated one
/// keeps its pitch in the bank, R = Rz(heading - b) Ry(flight path + a) Rx(bank), so a bank phi
/// turns the angle of attack into a sideslip of about a sin(phi). The body rates come from the
/// profiles' analytic derivatives (not by differencing attitudes), and between the two
/// attitudes from a central difference (1e-4 s) of the blend along those derivatives.
/// A steady wind makes the ground velocity differ from the air velocity.
///
/// `Scenario::quad` is a quadrotor's instead: its ground path is in closed form with three
/// exact derivatives, its body z axis points against the specific force a - g (the thrust), its
/// nose along the ground velocity (no angle of attack, no airspeed along the nose), and its
/// body rates come from the attitude's analytic derivative. Wind and gusts change only its
/// airspeed.
class Trajectory {
public:
  struct Config {
    Scenario scenario = Scenario::mission;
    double duration_s = 0;  ///< 0: the scenario's own length; shorter cuts it, longer extends its end
    /// The flight begins this far into the scenario (in its bank, mid-descent, low over the
    /// ground), s, >= 0; `duration_s` counts from there. State times still start at 0.
    double start_s = 0;
    Eigen::Vector3d wind_ned = Eigen::Vector3d::Zero();  ///< m/s
    /// Fixed-wing only: a quadrotor has no angle of attack.
    double angle_of_attack_deg = 3.0;
    /// Fixed-wing only: the air's angle to the body's x-z plane, degrees, |b| < 20; positive
    /// with the air from the right (the velocity through the air to the right of the nose).
    /// Exact in coordinated turns and level flight; a turn that keeps its pitch adds its own
    /// (`FlightState::sideslip` has the whole).
    double sideslip_deg = 0;
    /// Fixed-wing only, 0..1: 1 flies coordinated turns; 0 keeps the body's pitch (flight path +
    /// angle of attack) in the bank. Between, the attitude is that far along the shortest rotation
    /// (a slerp) from the pitch-keeping attitude to the coordinated one: 0.5 is halfway, about
    /// half of the bank's sideslip.
    double turn_coordination = 1;
    /// Gusts on top of the steady wind: the root-mean-square of each horizontal component,
    /// m/s, 0..20. Vertical gusts are left out: the altitude profile is the truth by design.
    /// A quadrotor's ground path stays as it is: they change only its airspeed.
    double gust_mps = 0;
    std::uint64_t gust_seed = 1;  ///< the gusts' phases
  };

  explicit Trajectory(Config config);

  /// The gusts' horizontal wind, north and east, m/s, `t` s into the scenario: turbulence with
  /// the Dryden spectrum of a 100 m length scale at 15 m/s (its corner near 0.02 Hz), drawn as
  /// a sum of sines from 0.01 to 5 Hz with random phases; smooth, so the ground velocity stays
  /// the derivative of the position.
  Eigen::Vector2d gust(double t) const;
  /// The gusts' time derivative, m/s^2.
  Eigen::Vector2d gust_rate(double t) const;

  /// The state `t` s after the flight's start (clamped to the flight).
  FlightState state(double t) const;
  double duration() const noexcept { return duration_; }

private:
  struct Phase {
    double t_end;
    std::string_view name;
  };
  struct Sample {
    double x, y, heading;
  };
  FlightState quad_state(double t_flight) const;
  static void euler_angles(FlightState& s);  // roll, pitch, yaw of its attitude
  void air_angles(FlightState& s) const;     // its angle of attack and sideslip

  Config config_;
  double duration_ = 0;                             // from the start
  double start_ = 0;                                // into the scenario
  SmoothProfile altitude_, airspeed_, bank_, yaw_;  // yaw_: rotation scenario only
  std::vector<Phase> phases_;
  std::vector<Sample> table_;  // 1 kHz: position and heading, integrated
  struct GustTone {
    double omega, amplitude, phase_n, phase_e;
  };
  std::vector<GustTone> gust_;
  static constexpr double table_dt = 1e-3;
};

}  // namespace evalt::sim
