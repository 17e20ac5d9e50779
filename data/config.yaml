%YAML:1.0
# evalt pipeline configuration: every stage's parameters with their defaults.
# Sources: the thesis (chapter 4, table 4.1) unless a comment says otherwise. Every key is
# optional; a missing key keeps the default. Times in the file are milliseconds.

slicer:
  window_ms: 20            # fixed window when adaptive slicing is off (thesis: 10-25 ms)

adaptive_slicing:          # control of the window on the mean derotated flow
  enabled: 1
  control: "pi"            # "pi" (Algorithm 1) or "ratio" (window times setpoint / flow, damped)
  ratio_gain: 0.5          # ratio: the share of the log step taken per slice
  max_ratio: 1.25          # the most the window changes per slice in ratio control or when sparse
  min_event_density: 0.02  # fewer events per pixel lengthen the window whatever the flow (ours)
  setpoint_px: 7           # wanted mean flow per slice pair, pixels
  kp: 0.5
  ki: 0.05
  threshold: 10            # |u_PI| must exceed this to move the window (hysteresis)
  step_ms: 1
  min_window_ms: 10
  max_window_ms: 25
  max_sparse_window_ms: 50 # the longest window for sparse slices (ours)
  initial_window_ms: 20

accumulator:               # edge image (thesis 4.2.2)
  contribution: 100        # w per event; background 0, saturating at 255
  encoding: "count"        # "count" (polarity ignored) or "polarity" (128 +- w)
  neutral: 128             # polarity encoding only
  max_events_per_slice: 0  # load shedding: at most this many events per slice; 0 every event; auto
  shed_scale_contribution: 0  # 1: a sampled event adds w times the stride (measured worse)

features:                  # FAST + gradient scoring (thesis 4.3.3)
  threshold: 90            # below the contribution: single-event edges can be corners
  nonmax_suppression: 0    # off: equal scores on edge-image plateaus suppress each other
  max_corners: 150
  min_distance_px: 0       # 0: no spacing (thesis)

tracker:                   # pyramidal Lucas-Kanade (thesis 4.3.1)
  window: 21               # pixels, square (thesis: 50; 21 by measurement, see docs/method.md)
  levels: 4                # pyramid levels including the base (thesis: 5)
  max_iterations: 40
  epsilon: 0.01
  min_eigen_threshold: 0.0001
  end_support_radius_px: 2 # a track must end near an event (-1: off); ours, not the thesis'
  local_event_times: 1     # each vector rescaled to the slices' mid-times by when the events about its ends
                           # were seen (their mean time over LK's window there; 0: off); ours, not the thesis'
  min_local_events: 5      # ...when at least this many lie about each end
  event_times_per_pixel: 4 # ...kept for about this many events a pixel: one in k, k the last slice's
                           # events over this many a pixel, rounded down (0: every event); ours
  binning: 1               # 2: corners and LK on the edge image binned 2x2 (window and radii in binned
                           # pixels), vectors in the sensor's (a slow core, a large sensor); with 1,
                           # `auto` shedding bins by itself when the core cannot afford the pixels

flow_filter:               # thesis 4.3.4
  max_magnitude_px: 60
  iqr_factor: 1.5

derotation: "spherical"    # "planar", "quaternion" or "spherical" (thesis 4.4)

altitude:                  # thesis 4.5
  aggregation: "median"    # "thesis-mean", "median" or "ground-plane-ls"; median by measurement
  min_depression_deg: 5    # rays less far below the horizon are not used
  min_event_density: 0.01  # a slice with fewer events per pixel gets no estimate: LK's tracks on so few
                           # read long flow short, the altitude 27-120 % high (ours; 0: every slice)
  min_angle_from_velocity_deg: 5
  min_features: 3
  min_feature_flow_px: 1.5 # with a known direction, features of less flow count (q / 1.5)^2 in the median:
                           # LK reads 1 px displacements on event images ~20 % long (ours; 0: plain median)
  known_direction_sigma_deg: 1 # known: a velocity whose direction's sigmas are at most this (not the nose)
  max_flow_angle_deg: 15   # with it known, a track turned more than this from the predicted flow (0: off)...
  max_cross_flow_px: 0.5   # ...and more than this across it is dropped, as a tracking error
  project_flow: 0          # 1: with a known direction, depth from the flow along it, not its length (measured worse)
  max_altitude_m: 500
  angle_of_attack_deg: 0   # the thesis' 0; set your airframe's to remove a ~tan(a) bias
  use_groundspeed: 0       # 1: telemetry ground speed instead of airspeed, when logged
  speed_sigma_mps: 0.5     # the speed's noise, m/s: part of each estimate's sigma
  min_relative_sigma: 0.015 # no estimate claims a sigma below 1.5 % of itself
  attitude_sigma_deg: 0.2  # the model-error budget: the attitude's error, roll and pitch each
  gyro_bias_sigma_deg_s: 0.1 # and the gyro's bias left after gyro_bias, deg/s about each axis
  flow_scale_sigma_per_px: 0.003 # and LK's scale error, per pixel of mean flow beyond...
  flow_scale_exact_px: 10  # ...this (the camera's sigmas are in the camera file)
  sparse_flow_sigma: 0.05  # and on sparse slices, times (sparse_density / events per pixel - 1)...
  sparse_density: 0.04     # ...under this many events per pixel (LK on a few thousand events errs alike)
  short_flow_sigma: 0.1    # and at short flow, times (short_flow_px / mean flow - 1)...
  short_flow_px: 2         # ...under this many pixels (LK reads 1 px about 20 % long)
  velocity_source: "auto"  # "auto" (the first of these the slice has), "ground-velocity" (the
                           # telemetry's vn, ve, vd with yaw), "flow-direction" (the ground speed,
                           # else the airspeed, along the direction of travel seen in the flow) or
                           # "nose" (the thesis: the airspeed along the nose); each falls back to
                           # the nose when its data is missing. The trace says which was used.
  ground_velocity_sigma_mps: 0.1  # the telemetry's ground velocity error per axis (slices share it)
  fuse_flow_direction: 1   # auto, with the ground velocity: its direction and the flow's, each by its sigma
  direction_shared_sigma_deg: 0.3 # the direction's error all vectors share (gyro noise)
  max_direction_sigma_deg: 5 # a slice's direction from the flow is learnt from only when this certain
  direction_min_flow_px: 2 # nor unless the slice's mean flow is this long: LK is biased on a pixel or two
  direction_max_roll_deg: 36 # nor in a steeper bank: beyond ~35 degrees grazing ground misleads the flow
  own_direction_sigma_deg: 3 # until the calibration starts, a slice this sure uses its own direction (0: the nose)
  direction_sigma_scale: 2.5 # the fit's sigma times this: LK's errors on nearby features are not independent
  angle_of_attack_sigma_deg: 3 # how far the airframe's angle of attack may lie from angle_of_attack_deg
  sideslip_sigma_deg: 10   # and its sideslip (with a crab in wind) from 0, before the flow calibrates them
  direction_drift_deg_per_sqrt_s: 0.3 # how fast the calibrated angles may wander (a bank's skid)
  direction_gate_sigma: 3  # a slice's direction this many sigmas off the calibration is not learnt from
  direction_fit: "focus-of-expansion" # or "ground-plane": fitted on the flow's lengths too, over the
                           # plane the attitude gives (better where LK's lengths are right; see docs/method.md)
  direction_min_vectors: 8 # fewest flow vectors for a direction
  direction_max_residual_deg: 10 # the flow must point away from the focus this closely (rms angle)

altitude_filter:
  mode: "robust"           # "robust" (a Kalman filter that outliers and bad starts cannot wreck),
                           # "kalman" (trusts every estimate) or "low-pass" (thesis, K below)
  gain_per_s: 2.5          # low-pass K, 1/s
  acceleration_noise: 1.0  # kalman, robust: m/s^2
  relative_noise: 0.15     # kalman: raw altitude noise as a fraction of the altitude (robust: of
                           # an estimate without a sigma of its own)
  max_hold_ms: 300         # without an accepted estimate: hold or predict this long, then no altitude
  gate_sigma: 3            # robust: reject an estimate this many sigmas off the prediction
  huber_sigma: 2           # robust: down-weight beyond this many
  max_rejections: 5        # robust: this many rejections in a row start it again
  agreement_sigma: 3       # robust: two estimates this close may start it
  max_flight_path_deg: 15  # robust: vertical rate at most airspeed x sin(this)
  shared_relative_sigma: 0.01   # robust: the error slices share besides the model-error budget;
                               # with it, the output's sigma floor (calibrated on simulated dev flights)
  consistency_window: 100  # robust: the innovations the consistency check looks at, slices
  consistency_lags: 5      # robust: and how far it looks for their correlation
  max_sigma_inflation: 10  # robust: the most it widens the sigma (the trace's sigma_inflation)
  startup_sigma_inflation: 1.5  # robust: the widening it assumes for the sigma until it has seen enough
  use_vertical_rate: 1      # robust: a slice without an estimate predicts with the aircraft's vertical rate
  terrain_slope_sigma: 0.03  # robust: the ground's slope, rms: the rate's sigma counts the speed times it

sensors:                   # waiting for and looking up the IMU and telemetry (ours)
  max_lag_ms: 500          # events wait this long for the sensors, then run without them
  max_telemetry_gap_ms: 1000  # telemetry is interpolated across gaps up to this; longer: no state
  telemetry_hold_ms: 0     # a slice may hold the newest telemetry this long (0: run interpolates, live holds 25)
  keep_history_ms: 1000    # samples kept before the oldest interval still needed
  forget_above_samples: 8192  # ...once a buffer holds more than this

threads:                   # evalt run --threads N sets these; results do not depend on them
  accumulate_beside_flow: 0  # 1: slice i's flow in a worker while slice i+1 accumulates (--threads 2+);
                           # same results for fixed windows, the adaptive window reacts a slice later
  detect_beside_track: 0   # 1: FAST on slice i while LK tracks i-1 -> i (--threads 3+; the thesis'
                           # two threads; `tracker.pipelined` is read as the same key)
  split_accumulation_from: 100000  # batches this large are shared with the worker while it is free (0: never)

gyro_bias: [0, 0, 0]       # rad/s, IMU frame
gyro_bias_estimation:      # what is left of it, learnt against the telemetry's attitude (ours)
  enabled: 1
  span_ms: 2000            # the gyro's rotation against the attitude's change over this span
  attitude_sigma_deg: 0.2  # the attitude's error at each end of a span, per axis
  prior_sigma_deg_s: 1     # the bias' prior about zero, per axis: wide, so a faulty gyro is learnt in full
  rotation_sigma: 0.01     # a span's error per radian of its turn (a gyro's scale, the camera's mounting)
