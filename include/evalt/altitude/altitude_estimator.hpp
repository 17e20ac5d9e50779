#pragma once
/// @file
/// Altitude above ground from derotated flow, airspeed and attitude (thesis section 4.5).

#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "evalt/geometry/derotation.hpp"

namespace evalt {

/// How per-feature evidence becomes one altitude.
enum class AltitudeAggregation {
  /// Thesis 4.5.1: mean of the per-feature h_i = D_i cos(phi_i). Heavy-tailed: a feature
  /// whose flow is underestimated (a track stuck on a static blob) gives a huge h_i.
  thesis_mean,
  /// Median of the h_i: robust to the heavy tail.
  median,
  /// Flat ground: every derotated flow vector p_i = g_i / h with g_i = -cos(phi_i) V_perp,i
  /// (both components, direction included). 1/h by least squares, iteratively reweighted with
  /// Tukey's biweight on residuals scaled by their median absolute deviation.
  ground_plane_ls,
};

/// Parses "thesis-mean", "median" or "ground-plane-ls"; throws `ConfigError` otherwise.
AltitudeAggregation parse_altitude_aggregation(std::string_view name);
std::string_view to_string(AltitudeAggregation aggregation) noexcept;

/// AltitudeEstimator's parameters.
struct AltitudeEstimatorConfig {
  AltitudeAggregation aggregation = AltitudeAggregation::median;
  /// Camera tilt below the body x axis, degrees (the camera YAML's tilt_deg).
  double tilt_deg = 45;
  /// Features whose direction points less than this below the horizon (world frame) are
  /// rejected: at or above the horizon a ray never meets flat ground. Degrees, 0..89.
  double min_depression_deg = 5;
  /// Features closer than this to the direction of travel are rejected: near the focus of
  /// expansion the translational flow vanishes and the depth is unobservable. Degrees, 0..89.
  double min_angle_from_velocity_deg = 5;
  /// Fewest features for an estimate, >= 1.
  int min_features = 3;
  /// Estimates outside this range are reported as no estimate, metres.
  double max_altitude_m = 500;
  /// Angle of attack, degrees: the air velocity is s (cos a, 0, sin a) in the body frame. The
  /// thesis takes a = 0 (velocity along the nose), which biases the depth of a ray 45 degrees
  /// off the velocity by about tan(a), 5 % at a = 3 degrees.
  double angle_of_attack_deg = 0;
  /// The speed's standard deviation, m/s: the depth scales with it (an airspeed sensor's noise;
  /// wind is not in it).
  double speed_sigma_mps = 0.5;
  /// The smallest relative standard deviation an estimate claims, 0..1: errors that every
  /// feature shares (the derotation's, the attitude's) do not shrink with their number.
  double min_relative_sigma = 0.015;
  // How the features' depths are read and weighed once the velocity's direction is known
  // (ours): a direction a few degrees off moves each feature's depth differently, and then
  // the plain median of the thesis' depths, whose biases partly cancel, does better.
  /// The direction counts as known with a `velocity_body` whose sigmas (the state's, angle of
  /// attack and sideslip) are at most this, degrees: the flow's own direction, or a ground
  /// velocity above about 6 m/s (its 0.1 m/s per axis is 1 degree there), not the nose.
  double known_direction_sigma_deg = 1;
  /// The depth from the flow's component along the direction the velocity predicts for that
  /// ray (-V_perp), not from its length: tracking noise across it lengthens every vector, most
  /// where the flow is short. A vector flowing against it is dropped. Off: it removes that
  /// bias but leaves LK's opposite one of about 1 % at 2-5 px, and the suites lost by it.
  bool project_flow = false;
  /// With the direction known, a feature whose flow turns more than this from the direction the
  /// velocity predicts for its ray, and lies more than `max_cross_flow_px` across it, is a
  /// tracking error, not evidence: dropped, as is one flowing against it. Over sparse ground
  /// LK's tracks scatter in direction, and their lengths put the ground near: a roll into a bank
  /// over farmland with the ground velocity read 3.3 % (raw 4.9), with this 1.7 % (raw 4.2).
  /// Degrees, 0..90; 0: off.
  double max_flow_angle_deg = 15;
  /// Pixels, >= 0: LK's noise, which short tracks may show at any angle. A track that lies
  /// within this of the predicted ray is kept, even one flowing against it.
  double max_cross_flow_px = 0.5;
  /// Features whose flow at the slice's altitude is under this, pixels, count (q / this)^2
  /// in the median, q their |g_i| times the slice's median pixels per unit of g (weighed in
  /// a second pass). On event images LK reads 1 px displacements about 20 % long and 0.5 px
  /// ones 80 %: far, grazing rays, most of a bank's features over a photograph. >= 0; 0: the
  /// plain median.
  double min_feature_flow_px = 1.5;

  // The model-error budget: what every feature of a slice and consecutive slices share, which
  // the spread of the evidence cannot show. Each is the estimate's change when that parameter
  // moves by its sigma (the larger of the two directions), found by evaluating the median
  // again on the same features.
  /// The attitude's error, degrees, roll and pitch each: it tilts every ray's angle to the
  /// vertical. 0.2: an autopilot's attitude filter in steady flight (the simulator's noise).
  double attitude_sigma_deg = 0.2;
  /// The gyro's bias left after `gyro_bias` is subtracted, degrees per second about each axis:
  /// the derotation leaves it in every vector, as a flow of the bias times the ray's distance
  /// from its axis. 0.1: near the simulator's draw of 0.115 per axis (on PX4, the spread of the
  /// EKF's `estimator_sensor_bias.gyro_bias` says what a log's is).
  double gyro_bias_sigma_deg_s = 0.1;
  /// The focal length's relative error (the camera file's `focal_length_sigma`): the flow's
  /// angles, and so the depth, scale with it.
  double focal_length_sigma = 0.005;
  /// The mounting tilt's error, degrees (the camera file's `tilt_sigma_deg`). In level flight
  /// h = V sin^2(depression) / flow, so at 45 degrees the depth changes by 3.5 % per degree.
  double tilt_sigma_deg = 0.5;
  /// LK's scale error at large displacements, relative: this much per pixel of the slice's mean
  /// flow beyond `flow_scale_exact_px`. On a simulated 3 m landing PyrLK measured 20 px
  /// displacements 2 % short and 22-26 px ones 3-4.5 % short on the edge images.
  double flow_scale_sigma_per_px = 0.003;
  double flow_scale_exact_px = 10;
  /// And on sparse slices, relative: this much times (sparse_density / density - 1) for a slice
  /// under `sparse_density` events per pixel (`FlightState::event_density`). On a few thousand
  /// events LK reads flow short or long by a share the slices of a flight share: at 0.015-0.03
  /// events per pixel the raw altitude's median error was +12 to +15 % on four landings to 2 m
  /// over a magnified meadow, -7 to -2 % on two cruises over it. With the slices under 0.01
  /// events per pixel left out, 0.05 took the outside suite's lowest flight within 2 sigma from
  /// 86 to 92 % (its seed-401 copy from 81 to 92 %); 0.1 put every landing of the copy at 100 %.
  double sparse_flow_sigma = 0.05;
  double sparse_density = 0.04;
  /// And at short displacements, relative: this much times (short_flow_px / mean flow - 1) for
  /// a slice of less mean flow. On event images LK reads 1 px displacements about 20 % long and
  /// 1.5 px 3 % long, alike on every slice. 0.1: the two 1.5 s flights of `smoke.yaml` at
  /// 160x120 (1.5 px of flow, the altitude 4 % low) went from 63 and 30 % within 2 sigma to 100
  /// and 93 %; the outside suite's mean from 98.6 to 98.9 %.
  double short_flow_sigma = 0.1;
  double short_flow_px = 2;
};

/// The thesis' velocity in the body frame (FRD), m/s: the airspeed along the nose, turned down
/// into the air's flow by the angle of attack.
Eigen::Vector3d velocity_along_nose(double airspeed, double angle_of_attack_deg);

/// The flight state at the middle of the slice pair's interval.
struct FlightState {
  double airspeed = 0;  ///< m/s, along body x (a ground speed may be passed instead)
  double roll = 0;      ///< rad, right wing down positive
  double pitch = 0;     ///< rad, nose up positive
  /// The camera's velocity over the ground in the body frame (FRD), m/s, when known (the
  /// ground velocity rotated by the attitude, or a speed along the flow's direction of
  /// travel): it replaces the airspeed along the nose and the angle of attack.
  std::optional<Eigen::Vector3d> velocity_body = std::nullopt;
  /// The relative standard deviation of that velocity (its speed and its direction, in
  /// radians, in quadrature); with `velocity_body` it replaces the speed's sigma.
  double velocity_relative_sigma = 0;
  /// For the model-error budget, how the velocity used may err as a slice and its neighbours
  /// share it. Its speed's relative sigma (negative: `speed_sigma_mps` over the speed), and its
  /// direction's in degrees: within the body's x-z plane (as an angle of attack) and across it
  /// (as a sideslip).
  double speed_relative_sigma = -1;
  double angle_of_attack_sigma_deg = 0, sideslip_sigma_deg = 0;
  /// For the budget, the covariance of the rate error the derotation leaves, camera frame,
  /// (rad/s)^2: the learnt gyro bias' (`GyroBiasEstimator::covariance`). None:
  /// `gyro_bias_sigma_deg_s` about each axis.
  std::optional<Eigen::Matrix3d> rate_error_covariance = std::nullopt;
  /// For the budget, the events per pixel of the slice the flow ends in; negative: not known
  /// (no sparse term).
  double event_density = -1;
};

/// The model-error budget of one estimate: relative standard deviations of the errors that
/// every feature and consecutive slices share, so that neither their number nor the output
/// filter's averaging shrinks them.
struct ModelErrorBudget {
  double velocity = 0;    ///< the speed's and the direction's
  double flow_scale = 0;  ///< the tracker's scale error at the slice's displacement and density
  double camera = 0;      ///< the focal length's and the tilt's
  double attitude = 0;    ///< roll's and pitch's
  double rotation = 0;    ///< the gyro's bias, about the three axes
  double total() const noexcept;
};

/// One slice's altitude evidence.
struct AltitudeEstimate {
  std::optional<double> altitude_m;  ///< raw (unfiltered) altitude; empty when unobservable
  /// Its standard deviation, m, with an altitude: the spread of the per-feature evidence
  /// (1.4826 MAD of ln h_i, times 1.2533 / sqrt(n), a median's standard error; weighed, the
  /// weighted MAD and the effective n, (sum w)^2 / sum w^2), the speed's and the floor
  /// `min_relative_sigma`, in quadrature, as a fraction of the altitude.
  double sigma_m = 0;
  /// The velocity's part of it, relative (the speed's, or the given velocity's).
  double velocity_relative_sigma = 0;
  /// The errors slices share, relative, term by term, with an altitude. `sigma_m` weighs one
  /// slice against the next; of these it holds only `velocity_relative_sigma`.
  ModelErrorBudget model_error;
  /// The camera's speed towards the ground (world down, m/s) in the velocity used: the
  /// altitude changes by minus it.
  double down_speed_mps = 0;
  int features_used = 0;    ///< features that passed the geometric checks
  double mean_flow_px = 0;  ///< mean derotated displacement, pixels (adaptive slicer input)
  bool valid() const noexcept { return altitude_m.has_value(); }
};

/// Per feature i: depth D_i = |V_perp,i| / |p_i| (V_perp,i = V - (V.d_i) d_i, V the camera-frame
/// velocity: `velocity_body` when given, else the airspeed along the nose and the angle of attack), and altitude h_i =
/// D_i cos(phi_i), phi_i the angle between d_i (rotated to the world by tilt, roll, pitch) and the downward vertical;
/// then aggregation. Unobservable cases (too few features, zero airspeed, no flow) return an estimate without altitude,
/// never an exception.
class AltitudeEstimator final {
public:
  using Config = AltitudeEstimatorConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit AltitudeEstimator(Config config = {});

  AltitudeEstimate estimate(const DerotatedFlow& flow, const FlightState& state);

  /// The per-feature altitudes h_i of the last call (for diagnostics and tests).
  const std::vector<double>& feature_altitudes() const noexcept { return h_; }
  const Config& config() const noexcept { return config_; }

private:
  std::optional<double> ground_plane_ls() const;
  // The flow's length as the depth reads it (see `project_flow`); perp = |V_perp|.
  double flow_length(const Eigen::Vector3d& V_perp, double perp, const Eigen::Vector3d& flow) const noexcept;
  // A track that `max_flow_angle_deg` refuses, with V_perp the velocity across its ray.
  bool off_direction(const DerotatedVector& v, const Eigen::Vector3d& V_perp, double perp) const noexcept;
  bool projecting() const noexcept {  // the least squares fit reads the vectors whole
    return direction_known_ && config_.project_flow && config_.aggregation != AltitudeAggregation::ground_plane_ls;
  }
  bool weighed() const noexcept;
  double median_of_features();  // of h_, weighed as configured (sets weights_)
  // The median altitude of the features kept, seen with a moved velocity, attitude or tilt, or
  // derotated by a rate `rate_error` (rad/s, camera frame) too much.
  double median_altitude(const Eigen::Vector3d& V_body, const Eigen::Matrix3d& R_level_body,
                         const Eigen::Matrix3d& R_body_cam,
                         const Eigen::Vector3d& rate_error = Eigen::Vector3d::Zero());
  ModelErrorBudget model_error(const Eigen::Vector3d& V_body, const FlightState& state, double mean_flow_px);

  Config config_;
  Eigen::Matrix3d R_body_cam_;
  bool direction_known_ = false;    // this slice's (see known_direction_sigma_deg)
  std::vector<double> h_;           // per-feature altitudes
  std::vector<Eigen::Vector3d> g_;  // model vectors: the flows at unit inverse altitude
  std::vector<Eigen::Vector3d> p_;  // the kept features' measured flows
  std::vector<Eigen::Vector3d> d_;  // and their directions (camera frame)
  std::vector<double> lengths_;     // and their flows' lengths as the depth read them
  std::vector<double> pixels_;      // and their displacements' lengths, pixels
  // weights_: the weighed median's, per feature, until the next estimate (ground_plane_ls
  // uses it as scratch)
  mutable std::vector<double> scratch_, weights_, residuals_;
  std::vector<std::pair<double, double>> weighted_;
};

}  // namespace evalt
