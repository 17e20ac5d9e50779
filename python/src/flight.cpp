// The camera, a flight (recorded, simulated, or made of arrays) and `run_flight`, as `evalt run`
// and `evalt simulate` do them.
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "evalt/evaluation/flight_run.hpp"
#include "evalt/evaluation/report.hpp"
#include "evalt/io/calibration/camera_yaml.hpp"
#include "evalt/io/datasets/dataset.hpp"
#include "evalt/io/datasets/dataset_text.hpp"
#include "evalt/io/flights/flight_folder.hpp"
#include "evalt/sim/flight_simulator.hpp"

namespace evalt::python {

namespace {

namespace fs = std::filesystem;
using namespace pybind11::literals;
using OptionalPath = std::optional<fs::path>;

/// A flight: a recorded one is run from its files (as `evalt run` runs it); a simulated one, or
/// one made of arrays, from memory.
struct Flight {
  CameraModel camera;
  std::optional<FlightFiles> files;  // recorded
  FlightReadOptions read_options;
  std::optional<fs::path> dataset;  // a public dataset's sequence: reopened with `dataset_options`
  DatasetOptions dataset_options;
  std::optional<DatasetProvenance> provenance;
  std::shared_ptr<const EventBuffer> events;  // in memory
  FlightLogs logs;
  std::optional<sim::SimulationSummary> summary;
  py::object events_cache;
};

void warn(const std::string& message) {
  if (PyErr_WarnEx(PyExc_UserWarning, message.c_str(), 2) != 0) throw py::error_already_set();
}

/// The events of a flight in memory, `max_events` at a time, as read-only views.
class MemoryEventBatches {
public:
  MemoryEventBatches(std::shared_ptr<const EventBuffer> events, std::size_t max_events)
      : events_(std::move(events)), max_events_(max_events) {
    if (max_events == 0) throw py::value_error("open_events: max_events must be at least 1");
  }
  py::array next() {
    if (next_ >= events_->size()) throw py::stop_iteration();
    const std::size_t n = std::min(max_events_, events_->size() - next_);
    py::array view = events_view(events_, next_, n);
    next_ += n;
    return view;
  }

private:
  std::shared_ptr<const EventBuffer> events_;
  std::size_t max_events_, next_ = 0;
};

Flight recorded_flight(const FlightFiles& files, const FlightReadOptions& options) {
  Flight f;
  f.files = files;
  f.read_options = options;
  {
    py::gil_scoped_release release;
    RecordedFlight opened = read_flight(files, options);
    f.camera = opened.camera;
    f.logs = opened.read_logs();
  }
  return f;
}

/// The flight's streams opened again, as `evalt run` opens them (a recorded flight or a sequence).
RecordedFlight reopen(const Flight& f) {
  if (f.dataset) return read_dataset(*f.dataset, f.dataset_options).flight;
  return read_flight(*f.files, f.read_options);
}

Flight read_dataset_py(const fs::path& dir, const std::optional<std::string>& layout, double ground_z,
                       const std::optional<std::array<double, 4>>& ground_plane,
                       const std::optional<std::string>& pose_body, const std::optional<std::string>& imu_order,
                       double velocity_window_s, const OptionalPath& camera,
                       const std::optional<std::pair<int, int>>& resolution) {
  DatasetOptions o;
  if (layout) o.layout = parse_dataset_layout(*layout);
  if (pose_body) o.pose_body = parse_pose_body(*pose_body);
  if (imu_order) o.imu_order = std::string(to_string(parse_imu_text_order(*imu_order)));
  const auto& p = ground_plane;  // the library checks the plane and the window (ConfigError: ValueError)
  o.ground = p ? GroundPlane::through({(*p)[0], (*p)[1], (*p)[2]}, (*p)[3])
               : GroundPlane::through(Eigen::Vector3d::UnitZ(), ground_z);
  o.velocity_window_s = velocity_window_s;
  o.camera = camera.value_or(fs::path());
  if (resolution) o.resolution = cv::Size(resolution->first, resolution->second);
  Flight f;
  f.dataset = dir;
  f.dataset_options = o;
  {
    py::gil_scoped_release release;
    DatasetFlight d = read_dataset(dir, o);
    f.camera = d.flight.camera;
    f.files = d.flight.files;
    f.provenance = d.provenance;
    f.logs = d.flight.read_logs();
  }
  return f;
}

Flight read_flight_py(const OptionalPath& dir, const OptionalPath& events, const OptionalPath& imu,
                      const OptionalPath& telemetry, const OptionalPath& rtk, const OptionalPath& camera,
                      const OptionalPath& config, const OptionalPath& ulog, std::int64_t time_offset_us,
                      bool auto_time_offset, std::optional<double> tilt_deg, bool salvage) {
  FlightFiles given;
  given.events = events.value_or(fs::path());
  given.imu = imu.value_or(fs::path());
  given.telemetry = telemetry.value_or(fs::path());
  given.truth = rtk.value_or(fs::path());
  given.camera = camera.value_or(fs::path());
  given.config = config.value_or(fs::path());
  given.ulog = ulog.value_or(fs::path());
  if (tilt_deg && !(*tilt_deg >= -90 && *tilt_deg <= 90))
    throw py::value_error("read_flight: tilt_deg must be -90..90");
  FlightReadOptions options;
  options.time_offset_us = time_offset_us;
  options.auto_time_offset = auto_time_offset;
  options.events.salvage = salvage;
  options.tilt_deg = tilt_deg;
  return recorded_flight(resolve_flight_files(dir.value_or(fs::path()), given), options);
}

/// `evalt simulate`'s options as keyword arguments, with its ranges.
sim::FlightSimulatorConfig simulator_config(const py::kwargs& kwargs, std::optional<fs::path>& out,
                                            std::string& format) {
  sim::FlightSimulatorConfig c;
  bool keyframe_given = false;
  const auto number = [](const py::handle& v, const char* key, double lo, double hi) {
    const double x = py::cast<double>(v);
    if (!(x >= lo && x <= hi))
      throw py::value_error(std::string("simulate: ") + key + " must be " + number_text(lo) + ".." + number_text(hi) +
                            ", got " + number_text(x));
    return x;
  };
  const auto integer = [&](const py::handle& v, const char* key, double lo, double hi) {
    return static_cast<int>(number(py::int_(py::cast<long long>(v)), key, lo, hi));
  };
  using Set = std::function<void(const py::handle&)>;
  const std::map<std::string, Set> keys = {
      {"scenario", [&](auto v) { c.scenario = sim::parse_scenario(py::cast<std::string>(v)); }},
      {"duration", [&](auto v) { c.duration_s = number(v, "duration", 1e-3, 1e5); }},
      {"start", [&](auto v) { c.start_s = number(v, "start", 0, 3600); }},
      {"seed", [&](auto v) { c.seed = py::cast<std::uint64_t>(v); }},
      {"width", [&](auto v) { c.resolution.width = integer(v, "width", 1, 32767); }},
      {"height", [&](auto v) { c.resolution.height = integer(v, "height", 1, 32767); }},
      {"efps", [&](auto v) { c.efps = integer(v, "efps", 0, 15000); }},
      {"sensitivity", [&](auto v) { c.sensitivity = sim::parse_sensitivity(py::cast<std::string>(v)); }},
      {"lux", [&](auto v) { c.lux = number(v, "lux", 1e-3, 1e6); }},
      {"texture", [&](auto v) { c.texture = py::cast<fs::path>(v); }},
      {"texture_scale", [&](auto v) { c.texture_metres_per_pixel = number(v, "texture_scale", 1e-4, 1e3); }},
      {"buildings", [&](auto v) { c.buildings = integer(v, "buildings", 0, 1000); }},
      {"step_px", [&](auto v) { c.max_step_px = number(v, "step_px", 0.01, 4.0); }},
      {"keyframe_px", [&](auto v) { c.keyframe_px = py::cast<double>(v), keyframe_given = true; }},
      {"interpolation", [&](auto v) { c.interpolation = sim::parse_interpolation(py::cast<std::string>(v)); }},
      {"sensor_start", [&](auto v) { c.sensor_start = sim::parse_sensor_start(py::cast<std::string>(v)); }},
      {"band_stride", [&](auto v) { c.band_stride = integer(v, "band_stride", 1, 64); }},
      {"distortion_k1", [&](auto v) { c.distortion[0] = number(v, "distortion_k1", -1, 1); }},
      {"wind_n", [&](auto v) { c.wind_ned[0] = number(v, "wind_n", -50, 50); }},
      {"wind_e", [&](auto v) { c.wind_ned[1] = number(v, "wind_e", -50, 50); }},
      {"gust", [&](auto v) { c.gust_mps = number(v, "gust", 0, 20); }},
      {"aoa_deg", [&](auto v) { c.angle_of_attack_deg = number(v, "aoa_deg", -15, 15); }},
      {"sideslip_deg", [&](auto v) { c.sideslip_deg = number(v, "sideslip_deg", -15, 15); }},
      {"turn_coordination", [&](auto v) { c.turn_coordination = number(v, "turn_coordination", 0, 1); }},
      {"tilt_deg", [&](auto v) { c.tilt_deg = number(v, "tilt_deg", -90, 90); }},
      {"fov_deg", [&](auto v) { c.horizontal_fov_deg = number(v, "fov_deg", 1, 170); }},
      {"imu_rate_hz", [&](auto v) { c.imu_rate_hz = number(v, "imu_rate_hz", 1, 1e5); }},
      {"telemetry_rate_hz", [&](auto v) { c.telemetry_rate_hz = number(v, "telemetry_rate_hz", 1, 1e4); }},
      {"truth_rate_hz", [&](auto v) { c.truth_rate_hz = number(v, "truth_rate_hz", 0.1, 1e4); }},
      {"out", [&](auto v) { out = py::cast<fs::path>(v); }},
      {"format", [&](auto v) { format = py::cast<std::string>(v); }},
  };
  for (const auto& [key, value] : kwargs) {
    const auto name = py::cast<std::string>(key);
    const auto it = keys.find(name);
    if (it == keys.end()) {
      std::string known;
      for (const auto& k : keys) known += (known.empty() ? "" : ", ") + k.first;
      throw py::type_error("simulate() got an unexpected keyword argument '" + name + "' (it takes " + known + ")");
    }
    if (!value.is_none()) it->second(value);
  }
  if (!keyframe_given) c.keyframe_px = c.max_step_px;  // every image rendered, as `evalt simulate`
  if (!(c.keyframe_px >= c.max_step_px && c.keyframe_px <= 64 * c.max_step_px))
    throw py::value_error("simulate: keyframe_px must be step_px .. 64 step_px");
  if (c.efps != 0 && c.efps < 100) throw py::value_error("simulate: efps must be 100..15000 (or 0)");
  if (format != "aedat4" && format != "csv") throw py::value_error("simulate: format must be aedat4 or csv");
  return c;
}

Flight simulate(const py::kwargs& kwargs) {
  std::optional<fs::path> out;
  std::string format = "aedat4";
  const sim::FlightSimulatorConfig config = simulator_config(kwargs, out, format);
  if (out) {
    {
      py::gil_scoped_release release;
      sim::FlightSimulator simulator(config);
      FlightFolderOptions folder;
      folder.format = format == "csv" ? FlightEventFormat::csv : FlightEventFormat::aedat4;
      folder.source = "evalt-simulator";
      write_flight_folder(*out, simulator.camera(), simulator, simulator.logs(), folder);
    }
    return recorded_flight(find_flight_files(*out), {});
  }
  Flight f;
  {
    py::gil_scoped_release release;
    sim::FlightSimulator simulator(config);
    f.camera = simulator.camera();
    f.logs = simulator.logs();
    f.events = std::make_shared<const EventBuffer>(read_all(simulator));
    f.summary = simulator.summary();
  }
  return f;
}

Flight flight_of_arrays(const CameraModel& camera, const py::handle& events, const py::handle& imu,
                        const py::handle& telemetry, const py::handle& truth) {
  Flight f;
  f.camera = camera;
  EventInput in = events_from(events, "Flight: events", camera.resolution);
  f.events = std::make_shared<const EventBuffer>(in.events.begin(), in.events.end());
  f.logs.imu = imu_from(imu, "Flight: imu");
  f.logs.telemetry = telemetry_from(telemetry, "Flight: telemetry");
  if (!truth.is_none()) f.logs.truth = truth_from(truth, "Flight: truth");
  return f;
}

py::tuple run_flight_py(Flight& flight, const py::object& config, int threads, double min_gt_m, const OptionalPath& out,
                        const OptionalPath& report, const OptionalPath& plot, const OptionalPath& video) {
  if (threads < 0 || threads > 64) throw py::value_error("run_flight: threads must be 0..64");
  if (!(min_gt_m >= 0 && min_gt_m <= 1e5)) throw py::value_error("run_flight: min_gt_m must be 0..1e5");
  PipelineConfig pipeline = config_from(config, flight.files ? flight.files->config : fs::path());
  if (threads >= 1) {  // as `evalt run --threads`: the schedule, and OpenCV's share of the cores
    set_threads(pipeline, threads);
    cv::setNumThreads(opencv_threads_for(threads));
  }
  FlightRunOptions options;
  options.video_dir = video.value_or(fs::path());
  options.trace_csv = out.value_or(fs::path());
  options.min_gt_m = min_gt_m;
  FlightRun run;
  std::optional<ReportClock> clock;
  std::vector<std::string> warnings;
  std::string title = "evalt run";
  const std::string provenance = flight.provenance ? provenance_json(*flight.provenance) : std::string{};
  {
    py::gil_scoped_release release;
    if (flight.files) {
      RecordedFlight opened = reopen(flight);
      run = run_recorded_flight(opened, pipeline, options);
      clock = report_clock(opened.clock);
      for (const auto& [file, message] : opened.warnings) warnings.push_back(file + ": " + message);
      title += ": " + flight.files->events.string();
    } else {
      EventViewSource events(*flight.events);
      run = run_flight(flight.camera, events, flight.logs, pipeline, options);
      for (const std::string& w : run.telemetry_warnings) warnings.push_back(w);
    }
    write_run_outputs(run, {report.value_or(fs::path()), plot.value_or(fs::path()), title, clock, provenance});
  }
  for (const std::string& w : warnings) warn(w);
  const py::object metrics =
      py::module_::import("json").attr("loads")(report_json(run.metrics, settings_json(run.config)));
  if (flight.provenance) {  // the report's settings name the oracle velocity, as the CLI's do
    const py::dict extra = py::module_::import("json").attr("loads")(provenance);
    for (const auto& [key, value] : extra) metrics["settings"][key] = value;
  }
  return py::make_tuple(trace_array(run.trace), metrics);
}

}  // namespace

void bind_camera(py::module_& m) {
  py::class_<CameraModel>(m, "Camera",
                          "The event camera: pinhole intrinsics, distortion, mounting tilt and IMU alignment "
                          "(as camera.yaml gives them).")
      .def(py::init([](int width, int height, double fx, double fy, std::optional<double> cx, std::optional<double> cy,
                       std::array<double, 5> distortion, const std::string& model, double tilt_deg,
                       std::optional<Eigen::Matrix3d> R_cam_imu, std::int64_t imu_time_shift_us,
                       double focal_length_sigma, double tilt_sigma_deg) {
             CameraModel c;
             c.resolution = {width, height};
             c.fx = fx, c.fy = fy;
             c.cx = cx.value_or(width / 2.0), c.cy = cy.value_or(height / 2.0);
             c.distortion = distortion;
             if (model != "radtan" && model != "equidistant")
               throw py::value_error("Camera: distortion_model must be radtan or equidistant");
             c.distortion_model = model == "radtan" ? DistortionModel::radtan : DistortionModel::equidistant;
             c.tilt_deg = tilt_deg;
             if (R_cam_imu) c.R_cam_imu = *R_cam_imu;
             c.imu_time_shift_us = imu_time_shift_us;
             c.focal_length_sigma = focal_length_sigma;
             c.tilt_sigma_deg = tilt_sigma_deg;
             c.validate();
             return c;
           }),
           py::arg("width"), py::arg("height"), py::arg("fx"), py::arg("fy"), py::arg("cx") = py::none(),
           py::arg("cy") = py::none(), py::kw_only(), py::arg("distortion") = std::array<double, 5>{},
           py::arg("distortion_model") = "radtan", py::arg("tilt_deg") = 45.0, py::arg("R_cam_imu") = py::none(),
           py::arg("imu_time_shift_us") = 0, py::arg("focal_length_sigma") = CameraModel{}.focal_length_sigma,
           py::arg("tilt_sigma_deg") = CameraModel{}.tilt_sigma_deg,
           "A camera; cx, cy default to the image centre; focal_length_sigma (relative) and tilt_sigma_deg say how "
           "well the calibration knows it. Raises ConfigError for a camera no pixel ray fits.")
      .def_property_readonly("width", [](const CameraModel& c) { return c.resolution.width; })
      .def_property_readonly("height", [](const CameraModel& c) { return c.resolution.height; })
      .def_property_readonly(
          "resolution", [](const CameraModel& c) { return std::pair(c.resolution.width, c.resolution.height); },
          "(width, height), pixels.")
      .def_readonly("fx", &CameraModel::fx)
      .def_readonly("fy", &CameraModel::fy)
      .def_readonly("cx", &CameraModel::cx)
      .def_readonly("cy", &CameraModel::cy)
      .def_readonly("distortion", &CameraModel::distortion, "radtan: k1 k2 p1 p2 k3; equidistant: k1..k4, 0.")
      .def_property_readonly(
          "distortion_model",
          [](const CameraModel& c) { return c.distortion_model == DistortionModel::radtan ? "radtan" : "equidistant"; })
      .def_readonly("tilt_deg", &CameraModel::tilt_deg, "Downward tilt of the optical axis below the body x axis.")
      .def_readonly("R_cam_imu", &CameraModel::R_cam_imu, "Rotates IMU-frame vectors into the camera frame.")
      .def_readonly("imu_time_shift_us", &CameraModel::imu_time_shift_us)
      .def_readonly("focal_length_sigma", &CameraModel::focal_length_sigma, "The focal length's sigma, relative.")
      .def_readonly("tilt_sigma_deg", &CameraModel::tilt_sigma_deg, "The tilt's sigma, degrees.")
      .def("__repr__", [](const CameraModel& c) {
        return "evalt.Camera(" + std::to_string(c.resolution.width) + "x" + std::to_string(c.resolution.height) +
               ", fx=" + number_text(c.fx) + ", fy=" + number_text(c.fy) + ", tilt_deg=" + number_text(c.tilt_deg) +
               ")";
      });
  m.def(
      "read_camera",
      [](const fs::path& path, std::optional<double> tilt_deg) { return read_camera_yaml(path, tilt_deg); },
      py::arg("path"), py::kw_only(), py::arg("tilt_deg") = py::none(),
      "A camera YAML (evalt's or a Kalibr camchain); tilt_deg overrides its mounting tilt.");
  m.def("write_camera", &write_camera_yaml, py::arg("path"), py::arg("camera"), "Writes evalt's camera YAML.");
}

void bind_flight(py::module_& m) {
  py::class_<MemoryEventBatches>(m, "_MemoryEventBatches")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &MemoryEventBatches::next)
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](MemoryEventBatches&, const py::args&) {});

  py::class_<Flight>(m, "Flight",
                     "A flight: its camera, events, IMU, telemetry and ground truth. From read_flight (run from its "
                     "files), simulate, or arrays.")
      .def(py::init(&flight_of_arrays), py::arg("camera"), py::arg("events"), py::arg("imu"), py::arg("telemetry"),
           py::arg("truth") = py::none(),
           "A flight in memory from arrays (EVENT_DTYPE, IMU_DTYPE, TELEMETRY_DTYPE, TRUTH_DTYPE fields), checked "
           "and copied.")
      .def_readonly("camera", &Flight::camera)
      .def_property_readonly(
          "events",
          [](Flight& f) -> py::object {
            if (f.events) return events_view(f.events, 0, f.events->size());
            if (!f.events_cache) {
              EventBuffer all;
              {
                py::gil_scoped_release release;
                RecordedFlight opened = reopen(f);
                all = read_all(*opened.events);
              }
              f.events_cache = events_array(std::move(all));
            }
            return f.events_cache;
          },
          "Every event as one EVENT_DTYPE array (a recorded flight's file is read on first use). For files larger "
          "than memory use open_events().")
      .def(
          "open_events",
          [](Flight& f, std::size_t max_events) -> py::object {
            if (f.events) return py::cast(MemoryEventBatches(f.events, max_events));
            return py::module_::import("evalt").attr("open_events")(
                f.files->events, max_events,
                "resolution"_a = std::pair(f.camera.resolution.width, f.camera.resolution.height));
          },
          py::arg("max_events") = 65536, "The events in batches of at most max_events (see evalt.open_events).")
      .def_property_readonly(
          "imu", [](const Flight& f) { return imu_array(f.logs.imu); }, "IMU_DTYPE, on the events' clock.")
      .def_property_readonly(
          "telemetry", [](const Flight& f) { return telemetry_array(f.logs.telemetry); },
          "TELEMETRY_DTYPE, on the events' clock; NaN where a log has no yaw, ground speed or velocity.")
      .def_property_readonly(
          "truth", [](const Flight& f) { return truth_array(f.logs.truth); },
          "TRUTH_DTYPE (RTK altitude above ground); empty when the flight has no ground truth.")
      .def_property_readonly(
          "files",
          [](const Flight& f) -> py::object {
            if (!f.files) return py::none();
            const FlightFiles& x = *f.files;
            const auto p = [](const fs::path& v) -> py::object { return v.empty() ? py::none() : py::cast(v); };
            return py::dict("events"_a = p(x.events), "imu"_a = p(x.imu), "telemetry"_a = p(x.telemetry),
                            "rtk"_a = p(x.truth), "camera"_a = p(x.camera), "config"_a = p(x.config),
                            "ulog"_a = p(x.ulog));
          },
          "A recorded flight's files (None for one in memory).")
      .def_property_readonly(
          "summary",
          [](const Flight& f) -> py::object {
            if (!f.summary) return py::none();
            const sim::SimulationSummary& s = *f.summary;
            return py::dict("events"_a = s.events, "steps"_a = s.steps, "renders"_a = s.renders,
                            "simulated_s"_a = s.simulated_s, "wall_s"_a = s.wall_s);
          },
          "A simulation's figures (None otherwise).");

  m.def("read_flight", &read_flight_py, py::arg("dir") = py::none(), py::kw_only(), py::arg("events") = py::none(),
        py::arg("imu") = py::none(), py::arg("telemetry") = py::none(), py::arg("rtk") = py::none(),
        py::arg("camera") = py::none(), py::arg("config") = py::none(), py::arg("ulog") = py::none(),
        py::arg("time_offset_us") = 0, py::arg("auto_time_offset") = false, py::arg("tilt_deg") = py::none(),
        py::arg("salvage") = false,
        R"(A recorded flight, as `evalt run --flight DIR` (or its files one by one) reads it: checked, its
sensor logs read, its events left in the file. Raises InputError naming the file.)");
  m.def("read_dataset", &read_dataset_py, py::arg("dir"), py::kw_only(), py::arg("layout") = py::none(),
        py::arg("ground_z") = 0.0, py::arg("ground_plane") = py::none(), py::arg("pose_body") = py::none(),
        py::arg("imu_order") = py::none(), py::arg("velocity_window_s") = 0.1, py::arg("camera") = py::none(),
        py::arg("resolution") = py::none(),
        R"(A public dataset's sequence (UZH-FPV, the Event Camera Dataset, MVSEC), as `evalt run --dataset DIR`
reads it: the telemetry (the camera's attitude and velocity) and the truth (its height above the
ground plane) from the ground-truth poses, so the velocity is an oracle; run_flight's metrics say
so in their settings. layout 'uzh-fpv', 'ecd' or 'mvsec-h5'; ground_z or ground_plane
(nx, ny, nz, d); pose_body 'camera' or 'imu'; imu_order 'ecd' or 'uzh-fpv'; resolution (w, h)
for a calib.txt. Raises InputError naming the file.)");
  m.def("simulate", &simulate,
        R"(A simulated flight with exact ground truth, with `evalt simulate`'s options as keywords:
scenario, duration, start, seed, width, height, efps, sensitivity, sensor_start, lux, texture,
texture_scale, buildings, step_px, keyframe_px, interpolation, band_stride, distortion_k1, wind_n, wind_e, gust,
aoa_deg, sideslip_deg, turn_coordination (and tilt_deg, fov_deg, imu_rate_hz, telemetry_rate_hz,
truth_rate_hz). In memory; with
out=DIR (and format='aedat4' or 'csv') written as a flight folder, as the CLI writes it, and read back.)");
  m.def("run_flight", &run_flight_py, py::arg("flight"), py::arg("config") = py::none(), py::kw_only(),
        py::arg("threads") = 0, py::arg("min_gt_m") = 1.0, py::arg("out") = py::none(), py::arg("report") = py::none(),
        py::arg("plot") = py::none(), py::arg("video") = py::none(),
        R"(The pipeline over a whole flight, as `evalt run` runs it: returns (trace, metrics), the trace as a
TRACE_DTYPE array (one row per slice) and the metrics as the report's dict. `config` is None (the
flight's config.yaml, else the defaults), a YAML path or a dict of data/config.yaml's keys;
`threads` as --threads (0: as the config says); out, report, plot and video write what the CLI's
options of those names write. The GIL is released while it runs.)");
}

}  // namespace evalt::python
