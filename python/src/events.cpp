// Event files as numpy: read whole, iterated in bounded batches, written by extension.
#include <algorithm>
#include <cctype>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "evalt/io/events/csv_event_writer.hpp"
#include "evalt/io/events/event_file.hpp"

namespace evalt::python {

namespace {

using Resolution = std::optional<std::pair<int, int>>;

EventFileOptions file_options(const Resolution& resolution, bool salvage, int io_threads) {
  EventFileOptions o;
  if (resolution) o.resolution = cv::Size(resolution->first, resolution->second);
  o.salvage = salvage;
  o.io_threads = io_threads;
  return o;
}

/// `evalt.open_events`: the batches of a file, each at most `max_events` long, as read-only
/// views of the reader's buffers (no copy).
class EventReader {
public:
  EventReader(const std::filesystem::path& path, std::size_t max_events, const Resolution& resolution, bool salvage,
              int io_threads)
      : max_events_(max_events) {
    if (max_events == 0) throw py::value_error("open_events: max_events must be at least 1");
    py::gil_scoped_release release;
    reader_ = std::make_unique<EventFileReader>(path, file_options(resolution, salvage, io_threads));
  }

  py::array next() {
    EventFileReader& reader = open();
    while (!batch_ || next_ >= batch_->size()) {
      auto batch = std::make_shared<EventBuffer>();
      bool more = false;
      {
        py::gil_scoped_release release;
        more = reader.read(*batch);
      }
      if (!more) throw py::stop_iteration();
      batch_ = std::move(batch);
      next_ = 0;
    }
    const std::size_t n = std::min(max_events_, batch_->size() - next_);
    py::array view = events_view(batch_, next_, n);
    next_ += n;
    return view;
  }

  void close() {
    reader_.reset();
    batch_.reset();
  }
  EventFileReader& open() {
    if (!reader_) throw py::value_error("the event file is closed");
    return *reader_;
  }

private:
  std::unique_ptr<EventFileReader> reader_;
  std::shared_ptr<const EventBuffer> batch_;
  std::size_t next_ = 0;
  std::size_t max_events_;
};

std::string extension_of(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// The arrays to write: one array, or an iterable of them.
void write_events(const std::filesystem::path& path, const py::handle& events, const Resolution& resolution,
                  const std::string& compression) {
  const std::string ext = extension_of(path);
  if (ext != ".aedat4" && ext != ".csv" && ext != ".txt")
    throw py::value_error("write_events: " + path.string() + ": the extension must be .aedat4, .csv or .txt");
  const bool one = py::isinstance<py::array>(events);
  std::optional<cv::Size> size;
  if (resolution) size = cv::Size(resolution->first, resolution->second);
  std::optional<EventInput> first;
  if (one) first = events_from(events, "write_events: events", size);
  if (ext == ".aedat4" && !size) {
    if (!one) throw py::value_error("write_events: an .aedat4 file of several arrays needs resolution=(width, height)");
    int w = 1, h = 1;
    for (const Event& e : first->events) w = std::max(w, e.x + 1), h = std::max(h, e.y + 1);
    size = cv::Size(w, h);
  }
  std::optional<Aedat4Writer> aedat4;
  std::optional<CsvEventWriter> text;
  if (ext == ".aedat4") {
    Aedat4WriterConfig config;
    config.compression = parse_aedat4_compression(compression);
    config.resolution = *size;
    config.with_imu_stream = false;
    aedat4.emplace(path, config);
  } else {
    text.emplace(path, ext == ".csv" ? EventTextLayout::csv_microseconds : EventTextLayout::txt_seconds);
  }
  std::int64_t last_t = std::numeric_limits<std::int64_t>::min();
  const auto write = [&](const EventInput& in) {
    if (in.events.front().t < last_t)
      throw py::value_error("write_events: the arrays' times must not decrease from one array to the next");
    last_t = in.events.back().t;
    py::gil_scoped_release release;
    if (aedat4) aedat4->write_events(in.events);
    if (text) text->write(in.events);
  };
  if (one) {
    write(*first);
  } else {
    for (const py::handle batch : events) write(events_from(batch, "write_events: a batch", size));
  }
  py::gil_scoped_release release;
  if (aedat4) aedat4->close();
  if (text) text->close();
}

}  // namespace

void bind_events(py::module_& m) {
  m.def(
      "read_events",
      [](const std::filesystem::path& path, const Resolution& resolution, bool salvage, int io_threads) {
        EventBuffer all;
        {
          py::gil_scoped_release release;
          EventFileReader reader(path, file_options(resolution, salvage, io_threads));
          all = read_all(reader);
        }
        return events_array(std::move(all));
      },
      py::arg("path"), py::kw_only(), py::arg("resolution") = py::none(), py::arg("salvage") = false,
      py::arg("io_threads") = 1,
      R"(Every event of a recording evalt reads (AEDAT 2-4, Prophesee RAW or DAT, ROS 1 and 2 bags, CSV, TXT)
as one array of EVENT_DTYPE (t int64 us, x, y uint16, p uint8), without a copy of the reader's buffer.
`resolution` (width, height) is enforced on text files; `salvage` reads what is whole of a damaged
binary file; `io_threads` (1..64) decode AEDAT4 and text at once, with the same events and errors.
Raises InputError (an OSError) naming the file and the line or byte.)");

  py::class_<EventReader>(m, "EventReader", "The batches of an event file; made by open_events.")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &EventReader::next)
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](EventReader& r, const py::args&) { r.close(); })
      .def("close", &EventReader::close, "Closes the file; iterating afterwards is a ValueError.")
      .def_property_readonly(
          "resolution",
          [](EventReader& r) {
            const cv::Size s = r.open().resolution();
            return std::pair(s.width, s.height);
          },
          "The sensor size (width, height) the file declares or was given; (0, 0) when unknown.")
      .def_property_readonly(
          "format", [](EventReader& r) { return std::string(to_string(r.open().format())); }, "The file's format.")
      .def(
          "imu",
          [](EventReader& r) {
            std::vector<ImuSample> imu;
            {
              py::gil_scoped_release release;
              imu = r.open().imu();
            }
            return imu_array(std::move(imu));
          },
          "The IMU samples the file carries (AEDAT4, jAER, a bag's IMU topic) as IMU_DTYPE; empty when none.");

  m.def(
      "open_events",
      [](const std::filesystem::path& path, std::size_t max_events, const Resolution& resolution, bool salvage,
         int io_threads) { return std::make_unique<EventReader>(path, max_events, resolution, salvage, io_threads); },
      py::arg("path"), py::arg("max_events") = 65536, py::kw_only(), py::arg("resolution") = py::none(),
      py::arg("salvage") = false, py::arg("io_threads") = 1,
      R"(Opens an event file for iteration in batches of at most `max_events` events, in time order,
in constant memory: `with evalt.open_events(path) as f: for batch in f: ...`. Each batch is a
read-only EVENT_DTYPE view of the reader's buffer (no copy); copy it to keep it changeable.)");

  m.def("write_events", &write_events, py::arg("path"), py::arg("events"), py::kw_only(),
        py::arg("resolution") = py::none(), py::arg("compression") = "lz4",
        R"(Writes events by the path's extension: .aedat4 (compression none, lz4, lz4-high, zstd or zstd-high;
the sensor size `resolution` or the events' bounding box), .csv (t,x,y,p with a header, t in us) or
.txt (t in seconds). `events` is one array or an iterable of arrays in time order. The file
appears only when complete. Bad arrays raise ValueError.)");
}

}  // namespace evalt::python
