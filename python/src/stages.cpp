// The method's stages one by one, for people building their own: Slicer, EdgeAccumulator,
// GradientScoredFast, PyrLK, the derotators and AltitudeEstimator. Each takes its Config's
// fields as keyword arguments, with the library's defaults.
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "evalt/accumulation/edge_accumulator.hpp"
#include "evalt/altitude/altitude_estimator.hpp"
#include "evalt/features/gradient_scored_fast.hpp"
#include "evalt/flow/flow_field.hpp"
#include "evalt/flow/pyr_lk.hpp"
#include "evalt/geometry/derotation.hpp"
#include "evalt/geometry/gyro_integrator.hpp"
#include "evalt/slicing/slicer.hpp"

namespace evalt::python {

namespace {

using Size = std::pair<int, int>;
cv::Size size_of(const Size& s) { return {s.first, s.second}; }

/// One slice as Python keeps it: its interval and a copy of its events.
struct PySlice {
  std::int64_t t_begin, t_end, index;
  py::array events;
};

SliceMode parse_mode(const std::string& name) {
  if (name == "time_window") return SliceMode::time_window;
  if (name == "event_count") return SliceMode::event_count;
  if (name == "area_count") return SliceMode::area_count;
  throw py::value_error("Slicer: mode must be time_window, event_count or area_count, got '" + name + "'");
}

class PySlicer {
public:
  explicit PySlicer(const SlicerConfig& config) : slicer_(config) {}
  std::vector<PySlice> push(const py::handle& events) {
    const EventInput in = events_from(events, "Slicer.push");
    std::vector<PySlice> out;
    with_value_errors([&] { slicer_.push(in.events, [&](const Slice& s) { out.push_back(copy(s)); }); });
    return out;
  }
  std::vector<PySlice> flush() {
    std::vector<PySlice> out;
    slicer_.flush([&](const Slice& s) { out.push_back(copy(s)); });
    return out;
  }
  Slicer& slicer() { return slicer_; }

private:
  static PySlice copy(const Slice& s) {
    return {s.t_begin, s.t_end, s.index, events_array(EventBuffer(s.events.begin(), s.events.end()))};
  }
  Slicer slicer_;
};

/// A flow field's vectors as arrays: start and end (N x 2, pixels), error, tracked.
py::dict flow_arrays(const FlowField& flow) {
  const auto n = static_cast<py::ssize_t>(flow.vectors.size());
  py::array_t<float> start({n, py::ssize_t{2}}), end({n, py::ssize_t{2}}), error(n);
  py::array_t<bool> tracked(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const FlowVector& v = flow.vectors[static_cast<std::size_t>(i)];
    start.mutable_at(i, 0) = v.start.x, start.mutable_at(i, 1) = v.start.y;
    end.mutable_at(i, 0) = v.end.x, end.mutable_at(i, 1) = v.end.y;
    error.mutable_at(i) = v.error;
    tracked.mutable_at(i) = v.tracked;
  }
  using namespace pybind11::literals;
  return py::dict("start"_a = start, "end"_a = end, "error"_a = error, "tracked"_a = tracked);
}

std::vector<cv::Point2f> points_from(const py::handle& handle, const char* what) {
  const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(handle);
  if (!a || a.ndim() != 2 || a.shape(1) != 2)
    throw py::value_error(std::string(what) + ": must be an N x 2 array of pixels");
  std::vector<cv::Point2f> points(static_cast<std::size_t>(a.shape(0)));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto k = static_cast<py::ssize_t>(i);
    points[i] = {a.at(k, 0), a.at(k, 1)};
  }
  return points;
}

py::array_t<float> points_array(const std::vector<cv::Point2f>& points) {
  py::array_t<float> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  if (!points.empty()) std::memcpy(out.mutable_data(), points.data(), points.size() * sizeof(cv::Point2f));
  return out;
}

/// One 3-vector member of each derotated vector, as the rows of an N x 3 array.
Eigen::MatrixX3d vector_rows(const DerotatedFlow& d, Eigen::Vector3d DerotatedVector::*member) {
  Eigen::MatrixX3d out(static_cast<Eigen::Index>(d.vectors.size()), 3);
  for (std::size_t k = 0; k < d.vectors.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = d.vectors[k].*member;
  return out;
}

/// A derotator with the gyro integration it needs: derotates a flow field over its interval.
class PyDerotator {
public:
  PyDerotator(const std::string& method, const CameraModel& camera, const Eigen::Vector3d& gyro_bias)
      : derotator_(make_derotator(parse_derotation_method(method), camera)),
        gyro_({.R_cam_imu = camera.R_cam_imu, .bias = gyro_bias}) {}

  py::object derotate(const FlowField& flow, const py::handle& imu,
                      const std::optional<std::vector<std::uint32_t>>& kept) {
    const std::vector<ImuSample> samples = imu_from(imu, "derotate: imu");
    std::vector<std::uint32_t> indices;
    if (kept) {
      indices = *kept;
      for (const std::uint32_t i : indices)
        if (i >= flow.vectors.size())
          throw py::value_error("derotate: kept index " + std::to_string(i) + " is past the flow");
    } else {
      for (std::uint32_t i = 0; i < flow.vectors.size(); ++i)
        if (flow.vectors[i].tracked) indices.push_back(i);
    }
    const std::optional<CameraRotation> rotation = gyro_.rotation(samples, flow.t_from, flow.t_to);
    if (!rotation) return py::none();
    DerotatedFlow out;
    derotator_->derotate(flow, indices, *rotation, out);
    return py::cast(std::move(out));
  }
  std::string method() const { return std::string(to_string(derotator_->method())); }

private:
  std::unique_ptr<Derotator> derotator_;
  GyroIntegrator gyro_;
};

}  // namespace

void bind_stages(py::module_& m) {
  using namespace pybind11::literals;
  py::class_<PySlice>(m, "Slice", "A slice: [t_begin, t_end) us, its index, and a copy of its events.")
      .def_readonly("t_begin", &PySlice::t_begin)
      .def_readonly("t_end", &PySlice::t_end)
      .def_readonly("index", &PySlice::index)
      .def_readonly("events", &PySlice::events)
      .def_property_readonly("mid_time", [](const PySlice& s) { return s.t_begin + (s.t_end - s.t_begin) / 2; });

  const SlicerConfig sc;
  py::class_<PySlicer>(m, "Slicer",
                       "Cuts an event stream into slices (thesis 4.1); boundaries never depend on batching.")
      .def(py::init([](const std::string& mode, std::int64_t window_us, std::optional<std::int64_t> start_time_us,
                       std::int64_t max_empty_slices, std::size_t event_count, const Size& resolution,
                       const Size& block, std::int32_t block_trigger) {
             return PySlicer({parse_mode(mode), window_us, start_time_us, max_empty_slices, event_count,
                              size_of(resolution), size_of(block), block_trigger});
           }),
           py::kw_only(), "mode"_a = "time_window", "window_us"_a = sc.window_us, "start_time_us"_a = py::none(),
           "max_empty_slices"_a = sc.max_empty_slices, "event_count"_a = sc.event_count,
           "resolution"_a = Size(sc.resolution.width, sc.resolution.height),
           "block"_a = Size(sc.block.width, sc.block.height), "block_trigger"_a = sc.block_trigger)
      .def("push", &PySlicer::push, "events"_a, "The slices this batch completes, in order.")
      .def("flush", &PySlicer::flush, "End of stream: the slice in progress, if it holds events.")
      .def_property(
          "window_us", [](PySlicer& s) { return s.slicer().window_us(); },
          [](PySlicer& s, std::int64_t w) { s.slicer().set_window_us(w); }, "The length of the next window to begin.");

  const EdgeAccumulatorConfig ac;
  py::class_<EdgeAccumulator>(m, "EdgeAccumulator", "A slice's events as an 8-bit edge image (thesis eq. 4.1).")
      .def(py::init([](const Size& resolution, int contribution, const std::string& encoding, int neutral) {
             return EdgeAccumulator({size_of(resolution), contribution, parse_edge_encoding(encoding), neutral});
           }),
           "resolution"_a, py::kw_only(), "contribution"_a = ac.contribution, "encoding"_a = "count",
           "neutral"_a = ac.neutral)
      .def(
          "accumulate",
          [](const EdgeAccumulator& a, const py::handle& events) {
            const EventInput in = events_from(events, "accumulate", a.config().resolution);
            cv::Mat image;
            {
              py::gil_scoped_release release;
              a.accumulate(in.events, image);
            }
            return image_array(image);
          },
          "events"_a, "The edge image (height x width uint8) of the events.");

  const GradientScoredFastConfig fc;
  py::class_<GradientScoredFast>(m, "GradientScoredFast", "FAST corners ranked by gradient magnitude (thesis 4.3.3).")
      .def(py::init([](int threshold, bool nonmax_suppression, int max_corners, float min_distance_px) {
             return GradientScoredFast({threshold, nonmax_suppression, max_corners, min_distance_px});
           }),
           py::kw_only(), "threshold"_a = fc.threshold, "nonmax_suppression"_a = fc.nonmax_suppression,
           "max_corners"_a = fc.max_corners, "min_distance_px"_a = fc.min_distance_px)
      .def(
          "detect",
          [](GradientScoredFast& d, const py::handle& image) {
            const cv::Mat mat = image_from(image, "detect: image");
            std::vector<cv::Point2f> corners;
            std::vector<float> scores;
            {
              py::gil_scoped_release release;
              d.detect(mat, corners, &scores);
            }
            return py::make_tuple(points_array(corners),
                                  py::array_t<float>(static_cast<py::ssize_t>(scores.size()), scores.data()));
          },
          "image"_a, "(corners N x 2 float32, scores N float32), best first.");

  py::class_<FlowField>(m, "Flow", "Sparse flow between two slices' edge images.")
      .def_readonly("t_from", &FlowField::t_from, "The previous slice's mid-time, us.")
      .def_readonly("t_to", &FlowField::t_to, "The current slice's mid-time, us.")
      .def_property_readonly("vectors", &flow_arrays, "dict of start, end (N x 2), error, tracked (N).")
      .def("__len__", [](const FlowField& f) { return f.vectors.size(); });

  const PyrLKConfig lc;
  py::class_<PyrLK>(m, "PyrLK", "Pyramidal Lucas-Kanade between consecutive edge images (thesis 4.3.1).")
      .def(py::init([](const Size& window, int levels, int max_iterations, double epsilon, double min_eigen_threshold,
                       int end_support_radius_px) {
             return PyrLK(
                 {size_of(window), levels, max_iterations, epsilon, min_eigen_threshold, end_support_radius_px});
           }),
           py::kw_only(), "window"_a = Size(lc.window.width, lc.window.height), "levels"_a = lc.levels,
           "max_iterations"_a = lc.max_iterations, "epsilon"_a = lc.epsilon,
           "min_eigen_threshold"_a = lc.min_eigen_threshold, "end_support_radius_px"_a = lc.end_support_radius_px)
      .def(
          "process",
          [](PyrLK& lk, const py::handle& image, std::int64_t t_mid, const py::handle& points) -> py::object {
            const cv::Mat mat = image_from(image, "process: image");
            const std::vector<cv::Point2f> from = points_from(points, "process: points");
            FlowField flow;
            bool tracked = false;
            {
              py::gil_scoped_release release;
              tracked = lk.process(mat, t_mid, from, flow);
            }
            return tracked ? py::cast(std::move(flow)) : py::object(py::none());
          },
          "image"_a, "t_mid"_a, "points"_a,
          "Tracks `points` (N x 2, found in the previous image) into this image (slice mid-time t_mid); None on the "
          "first call.");

  py::class_<DerotatedFlow>(m, "DerotatedFlow", "Flow vectors with the camera's rotation removed.")
      .def_readonly("t_from", &DerotatedFlow::t_from)
      .def_readonly("t_to", &DerotatedFlow::t_to)
      .def_property_readonly("mean_displacement_px", &DerotatedFlow::mean_displacement_px)
      .def_property_readonly("index",
                             [](const DerotatedFlow& d) {
                               std::vector<std::uint32_t> i;
                               for (const auto& v : d.vectors) i.push_back(v.index);
                               return py::array_t<std::uint32_t>(static_cast<py::ssize_t>(i.size()), i.data());
                             })
      .def_property_readonly(
          "direction", [](const DerotatedFlow& d) { return vector_rows(d, &DerotatedVector::direction); },
          "Unit directions (N x 3, camera frame).")
      .def_property_readonly(
          "flow", [](const DerotatedFlow& d) { return vector_rows(d, &DerotatedVector::flow); },
          "Translational flow on the unit sphere (N x 3), 1/s.")
      .def("__len__", [](const DerotatedFlow& d) { return d.vectors.size(); });

  py::class_<PyDerotator>(m, "Derotator", "Removes the rotation the gyro saw from a flow field (thesis 4.4).")
      .def(py::init<const std::string&, const CameraModel&, const Eigen::Vector3d&>(), "method"_a, "camera"_a,
           py::kw_only(), "gyro_bias"_a = Eigen::Vector3d::Zero().eval(),
           "method: planar, quaternion or spherical; gyro_bias rad/s in the IMU frame.")
      .def("derotate", &PyDerotator::derotate, "flow"_a, "imu"_a, "kept"_a = py::none(),
           "The kept vectors (default: the tracked ones) derotated with the IMU samples over the flow's interval; "
           "None when the IMU does not cover it.")
      .def_property_readonly("method", &PyDerotator::method);

  const AltitudeEstimatorConfig ec;
  py::class_<AltitudeEstimator>(m, "AltitudeEstimator",
                                "Altitude from derotated flow, speed and attitude (thesis 4.5).")
      .def(py::init([](const std::string& aggregation, double tilt_deg, double min_depression_deg,
                       double min_angle_from_velocity_deg, int min_features, double max_altitude_m,
                       double angle_of_attack_deg, double speed_sigma_mps, double min_relative_sigma,
                       double known_direction_sigma_deg, bool project_flow, double max_flow_angle_deg,
                       double max_cross_flow_px, double min_feature_flow_px) {
             return AltitudeEstimator({.aggregation = parse_altitude_aggregation(aggregation),
                                       .tilt_deg = tilt_deg,
                                       .min_depression_deg = min_depression_deg,
                                       .min_angle_from_velocity_deg = min_angle_from_velocity_deg,
                                       .min_features = min_features,
                                       .max_altitude_m = max_altitude_m,
                                       .angle_of_attack_deg = angle_of_attack_deg,
                                       .speed_sigma_mps = speed_sigma_mps,
                                       .min_relative_sigma = min_relative_sigma,
                                       .known_direction_sigma_deg = known_direction_sigma_deg,
                                       .project_flow = project_flow,
                                       .max_flow_angle_deg = max_flow_angle_deg,
                                       .max_cross_flow_px = max_cross_flow_px,
                                       .min_feature_flow_px = min_feature_flow_px});
           }),
           py::kw_only(), "aggregation"_a = "median", "tilt_deg"_a = ec.tilt_deg,
           "min_depression_deg"_a = ec.min_depression_deg,
           "min_angle_from_velocity_deg"_a = ec.min_angle_from_velocity_deg, "min_features"_a = ec.min_features,
           "max_altitude_m"_a = ec.max_altitude_m, "angle_of_attack_deg"_a = ec.angle_of_attack_deg,
           "speed_sigma_mps"_a = ec.speed_sigma_mps, "min_relative_sigma"_a = ec.min_relative_sigma,
           "known_direction_sigma_deg"_a = ec.known_direction_sigma_deg, "project_flow"_a = ec.project_flow,
           "max_flow_angle_deg"_a = ec.max_flow_angle_deg, "max_cross_flow_px"_a = ec.max_cross_flow_px,
           "min_feature_flow_px"_a = ec.min_feature_flow_px)
      .def(
          "estimate",
          [](AltitudeEstimator& e, const DerotatedFlow& flow, double airspeed, double roll, double pitch,
             std::optional<Eigen::Vector3d> velocity_body) {
            const AltitudeEstimate a = e.estimate(flow, {airspeed, roll, pitch, velocity_body, 0});
            const auto& h = e.feature_altitudes();
            const ModelErrorBudget& b = a.model_error;
            return py::dict(
                "altitude_m"_a = a.altitude_m, "sigma_m"_a = a.sigma_m, "features_used"_a = a.features_used,
                "mean_flow_px"_a = a.mean_flow_px, "down_speed_mps"_a = a.down_speed_mps,
                "model_error"_a = py::dict("velocity"_a = b.velocity, "flow_scale"_a = b.flow_scale,
                                           "camera"_a = b.camera, "attitude"_a = b.attitude, "rotation"_a = b.rotation),
                "feature_altitudes"_a = py::array_t<double>(static_cast<py::ssize_t>(h.size()), h.data()));
          },
          "flow"_a, "airspeed"_a, "roll"_a, "pitch"_a, "velocity_body"_a = py::none(),
          "A dict: altitude_m (None when unobservable), sigma_m, features_used, mean_flow_px, down_speed_mps, "
          "model_error (the relative sigmas that slices share: velocity, flow_scale, camera, attitude, rotation (the "
          "gyro's bias); the velocity's "
          "direction counts as exact here) and the per-feature feature_altitudes. A velocity_body counts as a known "
          "direction: the median is weighed (min_feature_flow_px) and tracks turned from the flow it predicts are "
          "dropped (max_flow_angle_deg, max_cross_flow_px).");
}

}  // namespace evalt::python
