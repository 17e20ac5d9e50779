#include "evalt/io/flights/recording_folder.hpp"

#include <system_error>
#include <vector>

#include "evalt/core/error.hpp"
#include "evalt/io/events/aedat4.hpp"
#include "evalt/io/flights/sample_csv.hpp"

namespace evalt {

namespace fs = std::filesystem;

RecordingFolderSummary write_recording_folder(const fs::path& in, const fs::path& dir,
                                              const EventFileConversion& conversion) {
  const Aedat4Compression compression = parse_aedat4_compression(conversion.compression);
  EventFileReader reader(in, {.resolution = conversion.resolution,
                              .salvage = conversion.salvage,
                              .on_salvaged = conversion.on_salvaged,
                              .events_topic = conversion.events_topic,
                              .imu_topic = conversion.imu_topic,
                              .pose_topic = conversion.pose_topic,
                              .io_threads = conversion.io_threads});
  check_given_resolution(in, reader, conversion.resolution);
  // The side streams first, each a pass of its own: a bad one fails before any file is written.
  const std::vector<ImuSample> imu = reader.imu();
  const std::vector<PoseSample> poses = reader.poses();
  EventBuffer batch;
  const bool any = reader.read(batch);
  // A bag tells its sensor size in its event messages: known once the first is read.
  const cv::Size size = conversion.resolution.value_or(reader.resolution());
  if (size.width <= 0) {
    throw InputError(in.string(), "the recording declares no sensor size: convert it to a file with --width and --height");
  }
  check_fits_aedat4(in, size);
  std::error_code ec;
  const bool made = !fs::exists(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), "cannot create the output folder: " + ec.message());
  RecordingFolderSummary summary;
  try {
    Aedat4Writer writer(dir / "events.aedat4", {.compression = compression, .resolution = size});
    for (bool more = any; more; more = reader.read(batch)) {
      writer.write_events(batch);
      summary.events += static_cast<std::int64_t>(batch.size());
    }
    writer.write_imu(imu);
    writer.close();
  } catch (...) {
    if (made) fs::remove(dir, ec);  // the folder this call made, still empty: no trace of a failed conversion
    throw;
  }
  // Another recording's IMU or poses must not stay beside these events.
  const auto side_file = [&](const char* name, bool have, auto write) {
    const fs::path path = dir / name;
    if (have) {
      write(path);
    } else if (fs::is_regular_file(path, ec) && fs::remove(path, ec)) {
      summary.removed.push_back(name);
    }
  };
  side_file("imu.csv", !imu.empty(), [&](const fs::path& p) { write_imu_csv(p, imu); });
  side_file("poses.csv", !poses.empty(), [&](const fs::path& p) { write_pose_csv(p, poses); });
  summary.imu_samples = static_cast<std::int64_t>(imu.size());
  summary.poses = static_cast<std::int64_t>(poses.size());
  return summary;
}

}  // namespace evalt
