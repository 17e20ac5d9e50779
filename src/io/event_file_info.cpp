#include "evalt/io/event_file_info.hpp"

#include <algorithm>

#include "evalt/core/error.hpp"
#include "evalt/io/csv_event_reader.hpp"

namespace evalt {

EventFileInfo describe_event_file(const std::filesystem::path& path) {
  if (path.extension() == ".aedat4") {
    throw InputError(path.string(), "AEDAT4 input is not supported by this build yet; convert it to CSV");
  }
  CsvEventReader reader(path);
  EventFileInfo info;
  info.format = reader.layout() == CsvEventReader::Layout::csv_microseconds ? "csv" : "txt";
  info.compression = "none";
  EventBuffer batch;
  int max_x = -1, max_y = -1;
  while (reader.read(batch)) {
    if (info.event_count == 0) info.first_t = batch.front().t;
    info.last_t = batch.back().t;
    info.event_count += static_cast<std::int64_t>(batch.size());
    for (const Event& e : batch) {
      max_x = std::max<int>(max_x, e.x);
      max_y = std::max<int>(max_y, e.y);
      info.on_count += e.polarity;
    }
  }
  info.resolution = cv::Size(max_x + 1, max_y + 1);
  return info;
}

}  // namespace evalt
