#include "arrays.hpp"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <string_view>

#include <opencv2/core/mat.hpp>

#include "evalt/core/velocity_source.hpp"

namespace evalt::python {

namespace {

using namespace pybind11::literals;

/// A dtype from (name, format, offset) fields and an item size, made once and kept for the
/// process (leaked: a numpy object must not be freed after the interpreter ends).
struct Field {
  const char* name;
  const char* format;
  std::size_t offset;
};
py::dtype make_dtype(std::initializer_list<Field> fields, std::size_t itemsize) {
  py::list names, formats, offsets;
  for (const Field& f : fields) {
    names.append(f.name);
    formats.append(f.format);
    offsets.append(f.offset);
  }
  py::dict spec("names"_a = names, "formats"_a = formats, "offsets"_a = offsets, "itemsize"_a = itemsize);
  return py::dtype::from_args(spec);
}

/// Equivalent dtypes: the same fields at the same offsets in items of the same size.
bool same(const py::dtype& a, const py::dtype& b) {
  return py::detail::npy_api::get().PyArray_EquivTypes_(a.ptr(), b.ptr());
}

/// The telemetry and the trace as numpy sees them: plain numbers (NaN for none) and UCS-4 text.
struct TelemetryRecord {
  std::int64_t t;
  double airspeed, roll, pitch, yaw, groundspeed, vn, ve, vd;
};
// A velocity source's name runs to 22 characters ("calibrated-groundspeed").
constexpr std::size_t text_chars = 16, source_chars = 24, phase_chars = 32;
// numpy cuts a string at its field's size: a longer name added later must widen the field.
constexpr bool every_source_fits() {
  for (const auto& source : velocity_source_names) {
    if (source.name.size() > source_chars) return false;
  }
  return true;
}
static_assert(every_source_fits());
struct TruthRecord {
  std::int64_t t;
  double altitude;
  char32_t phase[phase_chars];
};
struct TraceRecord {
  std::int64_t t_us;
  double window_ms;
  std::int64_t events, features, vectors;
  double altitude_raw_m, altitude_m, process_ms, slack_ms, gt_m;
  char32_t skip[text_chars];
  double altitude_raw_sigma_m, altitude_sigma_m;
  char32_t state[text_chars], velocity_source[source_chars];
  double mean_flow_px, sigma_inflation;
  std::int64_t events_used;
};

double or_nan(const std::optional<double>& v) { return v.value_or(std::numeric_limits<double>::quiet_NaN()); }
std::optional<double> unless_nan(double v) { return std::isnan(v) ? std::nullopt : std::optional(v); }

/// UTF-8 into a fixed UCS-4 field, cut at its size (numpy's own rule), U+FFFD for bad bytes.
template <std::size_t N>
void put_text(char32_t (&out)[N], std::string_view text) {
  std::size_t n = 0, i = 0;
  while (i < text.size() && n < N) {
    const auto c = static_cast<unsigned char>(text[i]);
    const int len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    char32_t code = len == 1 ? c : len == 2 ? c & 0x1F : len == 3 ? c & 0x0F : c & 0x07;
    bool ok = len > 0 && i + static_cast<std::size_t>(len) <= text.size();
    for (int k = 1; ok && k < len; ++k) {
      const auto d = static_cast<unsigned char>(text[i + static_cast<std::size_t>(k)]);
      ok = (d >> 6) == 2;
      code = (code << 6) | (d & 0x3F);
    }
    out[n++] = ok ? code : U'\uFFFD';
    i += ok ? static_cast<std::size_t>(len) : 1;
  }
  for (; n < N; ++n) out[n] = 0;
}

/// An array over a vector it owns (moved into a capsule).
template <class T>
py::array owning_array(std::vector<T> values, const py::dtype& dtype) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule free(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array(dtype, {static_cast<py::ssize_t>(owned->size())}, {static_cast<py::ssize_t>(sizeof(T))},
                   owned->data(), free);
}

[[noreturn]] void fail(const char* what, const std::string& message) {
  throw py::value_error(std::string(what) + ": " + message);
}

/// `handle` as a 1-D C-contiguous structured array with these fields, not empty.
py::array checked_records(const py::handle& handle, const char* what, std::initializer_list<const char*> fields,
                          const char* dtype_name) {
  if (!py::isinstance<py::array>(handle))
    fail(what, std::string("must be a numpy structured array (") + dtype_name + ")");
  auto array = py::reinterpret_borrow<py::array>(handle);
  if (array.ndim() != 1) fail(what, "must be a 1-D array, got " + std::to_string(array.ndim()) + " dimensions");
  if (!(array.flags() & py::array::c_style))
    fail(what, "must be C-contiguous (a strided view: pass numpy.ascontiguousarray(a))");
  if (array.size() == 0) fail(what, "is empty");
  const py::object names = array.dtype().attr("names");
  if (names.is_none()) fail(what, std::string("must be a structured array with the fields of ") + dtype_name);
  for (const char* f : fields) {
    if (!py::cast<py::tuple>(names).contains(f))
      fail(what, std::string("has no field '") + f + "' (want the fields of " + dtype_name + ")");
  }
  return array;
}

/// The dtype kind ('i', 'u', 'f', 'b', 'U', ...) of one field.
char kind_of(const py::array& array, const char* field) {
  return py::cast<std::string>(array.dtype().attr("fields")[field][py::int_(0)].attr("kind"))[0];
}

/// One field as contiguous values of type T (numpy converts; integer fields only for integers).
template <class T>
py::array_t<T> column(const py::array& array, const char* field, const char* what) {
  const char kind = kind_of(array, field);
  constexpr bool integer = std::numeric_limits<T>::is_integer;
  if (integer ? (kind != 'i' && kind != 'u' && kind != 'b') : (kind != 'i' && kind != 'u' && kind != 'f'))
    fail(what, std::string("field '") + field + "' must be " + (integer ? "an integer" : "a number") +
                   ", got dtype kind '" + kind + "'");
  return py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(array[field]);
}

template <class Sample>
void check_order(std::span<const Sample> samples, const char* what) {
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (samples[i].t < samples[i - 1].t)
      fail(what, "times must not decrease: row " + std::to_string(i) + " at " + std::to_string(samples[i].t) +
                     " us comes after " + std::to_string(samples[i - 1].t) + " us");
  }
}

template <class Sample>
void check_plausible(std::span<const Sample> samples, const char* what) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (const std::string why = implausible(samples[i]); !why.empty())
      fail(what, "row " + std::to_string(i) + ": " + why);
  }
}

}  // namespace

py::dtype event_dtype() {
  static auto* d = new py::dtype(make_dtype({{"t", "<i8", offsetof(Event, t)},
                                             {"x", "<u2", offsetof(Event, x)},
                                             {"y", "<u2", offsetof(Event, y)},
                                             {"p", "u1", offsetof(Event, polarity)}},
                                            sizeof(Event)));
  return *d;
}

py::dtype imu_dtype() {
  static auto* d = new py::dtype(make_dtype({{"t", "<i8", offsetof(ImuSample, t)},
                                             {"gx", "<f8", offsetof(ImuSample, gx)},
                                             {"gy", "<f8", offsetof(ImuSample, gy)},
                                             {"gz", "<f8", offsetof(ImuSample, gz)},
                                             {"ax", "<f8", offsetof(ImuSample, ax)},
                                             {"ay", "<f8", offsetof(ImuSample, ay)},
                                             {"az", "<f8", offsetof(ImuSample, az)}},
                                            sizeof(ImuSample)));
  return *d;
}

py::dtype telemetry_dtype() {
  static auto* d = new py::dtype(make_dtype({{"t", "<i8", offsetof(TelemetryRecord, t)},
                                             {"airspeed", "<f8", offsetof(TelemetryRecord, airspeed)},
                                             {"roll", "<f8", offsetof(TelemetryRecord, roll)},
                                             {"pitch", "<f8", offsetof(TelemetryRecord, pitch)},
                                             {"yaw", "<f8", offsetof(TelemetryRecord, yaw)},
                                             {"groundspeed", "<f8", offsetof(TelemetryRecord, groundspeed)},
                                             {"vn", "<f8", offsetof(TelemetryRecord, vn)},
                                             {"ve", "<f8", offsetof(TelemetryRecord, ve)},
                                             {"vd", "<f8", offsetof(TelemetryRecord, vd)}},
                                            sizeof(TelemetryRecord)));
  return *d;
}

py::dtype truth_dtype() {
  static auto* d = new py::dtype(make_dtype({{"t", "<i8", offsetof(TruthRecord, t)},
                                             {"altitude", "<f8", offsetof(TruthRecord, altitude)},
                                             {"phase", "<U32", offsetof(TruthRecord, phase)}},
                                            sizeof(TruthRecord)));
  return *d;
}

py::dtype trace_dtype() {
  static auto* d =
      new py::dtype(make_dtype({{"t_us", "<i8", offsetof(TraceRecord, t_us)},
                                {"window_ms", "<f8", offsetof(TraceRecord, window_ms)},
                                {"events", "<i8", offsetof(TraceRecord, events)},
                                {"features", "<i8", offsetof(TraceRecord, features)},
                                {"vectors", "<i8", offsetof(TraceRecord, vectors)},
                                {"altitude_raw_m", "<f8", offsetof(TraceRecord, altitude_raw_m)},
                                {"altitude_m", "<f8", offsetof(TraceRecord, altitude_m)},
                                {"process_ms", "<f8", offsetof(TraceRecord, process_ms)},
                                {"slack_ms", "<f8", offsetof(TraceRecord, slack_ms)},
                                {"gt_m", "<f8", offsetof(TraceRecord, gt_m)},
                                {"skip", "<U16", offsetof(TraceRecord, skip)},
                                {"altitude_raw_sigma_m", "<f8", offsetof(TraceRecord, altitude_raw_sigma_m)},
                                {"altitude_sigma_m", "<f8", offsetof(TraceRecord, altitude_sigma_m)},
                                {"state", "<U16", offsetof(TraceRecord, state)},
                                {"velocity_source", "<U24", offsetof(TraceRecord, velocity_source)},
                                {"mean_flow_px", "<f8", offsetof(TraceRecord, mean_flow_px)},
                                {"sigma_inflation", "<f8", offsetof(TraceRecord, sigma_inflation)},
                                {"events_used", "<i8", offsetof(TraceRecord, events_used)}},
                               sizeof(TraceRecord)));
  return *d;
}

py::array events_array(EventBuffer events) { return owning_array(std::move(events), event_dtype()); }

py::array events_view(std::shared_ptr<const EventBuffer> events, std::size_t first, std::size_t count) {
  const Event* data = events->data() + first;
  auto* owner = new std::shared_ptr<const EventBuffer>(std::move(events));
  py::capsule free(owner, [](void* p) { delete static_cast<std::shared_ptr<const EventBuffer>*>(p); });
  py::array view(event_dtype(), {static_cast<py::ssize_t>(count)}, {static_cast<py::ssize_t>(sizeof(Event))}, data,
                 free);
  // Shared with the reader's other batches: read-only, as a view of a file should be.
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

py::array imu_array(std::vector<ImuSample> samples) { return owning_array(std::move(samples), imu_dtype()); }

py::array telemetry_array(std::span<const TelemetrySample> samples) {
  std::vector<TelemetryRecord> records;
  records.reserve(samples.size());
  for (const TelemetrySample& s : samples) {
    records.push_back({s.t, s.airspeed, s.roll, s.pitch, or_nan(s.yaw), or_nan(s.groundspeed), or_nan(s.vn),
                       or_nan(s.ve), or_nan(s.vd)});
  }
  return owning_array(std::move(records), telemetry_dtype());
}

py::array truth_array(std::span<const GroundTruthSample> samples) {
  std::vector<TruthRecord> records(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    records[i].t = samples[i].t;
    records[i].altitude = samples[i].altitude;
    put_text(records[i].phase, samples[i].phase);
  }
  return owning_array(std::move(records), truth_dtype());
}

py::array trace_array(std::span<const TraceRow> rows) {
  std::vector<TraceRecord> records(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TraceRow& r = rows[i];
    TraceRecord& o = records[i];
    o.t_us = r.t_us;
    o.window_ms = r.window_ms;
    o.events = r.events;
    o.features = r.features;
    o.vectors = r.vectors;
    o.altitude_raw_m = or_nan(r.altitude_raw_m);
    o.altitude_m = or_nan(r.altitude_m);
    o.process_ms = r.process_ms;
    o.slack_ms = r.slack_ms;
    o.gt_m = or_nan(r.gt_m);
    put_text(o.skip, to_string(r.skip));
    o.altitude_raw_sigma_m = or_nan(r.altitude_raw_sigma_m);
    o.altitude_sigma_m = or_nan(r.altitude_sigma_m);
    put_text(o.state, to_string(r.state));
    put_text(o.velocity_source, to_string(r.velocity_source));
    o.mean_flow_px = r.mean_flow_px;
    o.sigma_inflation = r.sigma_inflation;
    o.events_used = r.events_used;
  }
  return owning_array(std::move(records), trace_dtype());
}

EventInput events_from(const py::handle& handle, const char* what, std::optional<cv::Size> sensor) {
  const py::array array = checked_records(handle, what, {"t", "x", "y", "p"}, "evalt.EVENT_DTYPE");
  EventInput in;
  if (same(array.dtype(), event_dtype())) {
    in.events = EventView(static_cast<const Event*>(array.data()), static_cast<std::size_t>(array.size()));
    in.keep = array;
  } else {
    const auto t = column<std::int64_t>(array, "t", what);
    const auto x = column<std::int64_t>(array, "x", what), y = column<std::int64_t>(array, "y", what);
    const auto p = column<std::int64_t>(array, "p", what);
    const auto n = static_cast<std::size_t>(array.size());
    in.storage.resize(n);
    const std::int64_t *tv = t.data(), *xv = x.data(), *yv = y.data(), *pv = p.data();
    for (std::size_t i = 0; i < n; ++i) {
      if (xv[i] < 0 || xv[i] > 65535 || yv[i] < 0 || yv[i] > 65535)
        fail(what, "event " + std::to_string(i) + " at (" + std::to_string(xv[i]) + ", " + std::to_string(yv[i]) +
                       ") is outside 0..65535");
      in.storage[i] = {tv[i], static_cast<std::uint16_t>(xv[i]), static_cast<std::uint16_t>(yv[i]),
                       static_cast<std::uint8_t>(pv[i] > 0 ? 1 : 0)};
    }
    in.events = in.storage;
  }
  const EventView e = in.events;
  for (std::size_t i = 1; i < e.size(); ++i) {
    if (e[i].t < e[i - 1].t)
      fail(what, "times must not decrease: event " + std::to_string(i) + " at " + std::to_string(e[i].t) +
                     " us comes after " + std::to_string(e[i - 1].t) + " us");
  }
  if (sensor) {
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (e[i].x >= sensor->width || e[i].y >= sensor->height)
        fail(what, "event " + std::to_string(i) + " at (" + std::to_string(e[i].x) + ", " + std::to_string(e[i].y) +
                       ") is outside the " + std::to_string(sensor->width) + "x" + std::to_string(sensor->height) +
                       " sensor");
    }
  }
  return in;
}

std::vector<ImuSample> imu_from(const py::handle& handle, const char* what) {
  const py::array array = checked_records(handle, what, {"t", "gx", "gy", "gz", "ax", "ay", "az"}, "evalt.IMU_DTYPE");
  const auto n = static_cast<std::size_t>(array.size());
  std::vector<ImuSample> samples(n);
  if (same(array.dtype(), imu_dtype())) {
    std::memcpy(samples.data(), array.data(), n * sizeof(ImuSample));
  } else {
    const auto t = column<std::int64_t>(array, "t", what);
    const py::array_t<double> v[] = {column<double>(array, "gx", what), column<double>(array, "gy", what),
                                     column<double>(array, "gz", what), column<double>(array, "ax", what),
                                     column<double>(array, "ay", what), column<double>(array, "az", what)};
    for (std::size_t i = 0; i < n; ++i) {
      samples[i] = {t.data()[i],    v[0].data()[i], v[1].data()[i], v[2].data()[i],
                    v[3].data()[i], v[4].data()[i], v[5].data()[i]};
    }
  }
  check_order<ImuSample>(samples, what);
  check_plausible<ImuSample>(samples, what);
  return samples;
}

std::vector<TelemetrySample> telemetry_from(const py::handle& handle, const char* what) {
  const py::array array = checked_records(handle, what, {"t", "airspeed", "roll", "pitch"}, "evalt.TELEMETRY_DTYPE");
  const auto n = static_cast<std::size_t>(array.size());
  const auto t = column<std::int64_t>(array, "t", what);
  const auto airspeed = column<double>(array, "airspeed", what), roll = column<double>(array, "roll", what),
             pitch = column<double>(array, "pitch", what);
  const py::tuple names = array.dtype().attr("names");
  const auto optional = [&](const char* f) {
    return names.contains(f) ? std::optional(column<double>(array, f, what)) : std::nullopt;
  };
  const auto yaw = optional("yaw"), groundspeed = optional("groundspeed"), vn = optional("vn"), ve = optional("ve"),
             vd = optional("vd");
  const auto at = [](const std::optional<py::array_t<double>>& c, std::size_t i) {
    return c ? unless_nan(c->data()[i]) : std::nullopt;
  };
  std::vector<TelemetrySample> samples(n);
  for (std::size_t i = 0; i < n; ++i) {
    samples[i] = {t.data()[i],        airspeed.data()[i], roll.data()[i], pitch.data()[i], at(yaw, i),
                  at(groundspeed, i), at(vn, i),          at(ve, i),      at(vd, i)};
  }
  check_order<TelemetrySample>(samples, what);
  check_plausible<TelemetrySample>(samples, what);
  return samples;
}

std::vector<GroundTruthSample> truth_from(const py::handle& handle, const char* what) {
  const py::array array = checked_records(handle, what, {"t", "altitude"}, "evalt.TRUTH_DTYPE");
  const auto n = static_cast<std::size_t>(array.size());
  const auto t = column<std::int64_t>(array, "t", what);
  const auto altitude = column<double>(array, "altitude", what);
  const bool phased = py::cast<py::tuple>(array.dtype().attr("names")).contains("phase");
  const py::list phases = phased ? py::list(array[py::str("phase")].attr("tolist")()) : py::list();
  std::vector<GroundTruthSample> samples(n);
  for (std::size_t i = 0; i < n; ++i) {
    samples[i].t = t.data()[i];
    samples[i].altitude = altitude.data()[i];
    if (phased) samples[i].phase = py::str(phases[i]);
  }
  check_order<GroundTruthSample>(samples, what);
  check_plausible<GroundTruthSample>(samples, what);
  return samples;
}

py::array image_array(const cv::Mat& image) {
  py::array_t<std::uint8_t> out({image.rows, image.cols});
  for (int r = 0; r < image.rows; ++r) {
    std::memcpy(out.mutable_data(r, 0), image.ptr(r), static_cast<std::size_t>(image.cols));
  }
  return out;
}

cv::Mat image_from(const py::handle& handle, const char* what) {
  if (!py::isinstance<py::array>(handle)) fail(what, "must be a 2-D numpy array of uint8");
  auto array = py::reinterpret_borrow<py::array>(handle);
  if (array.ndim() != 2 || !same(array.dtype(), py::dtype::of<std::uint8_t>()))
    fail(what, "must be a 2-D numpy array of uint8 (an edge image)");
  if (array.strides(1) != 1) fail(what, "must have contiguous rows (pass numpy.ascontiguousarray(a))");
  if (array.size() == 0) fail(what, "is empty");
  return cv::Mat(static_cast<int>(array.shape(0)), static_cast<int>(array.shape(1)), CV_8UC1,
                 const_cast<void*>(array.data()), static_cast<std::size_t>(array.strides(0)));
}

}  // namespace evalt::python
