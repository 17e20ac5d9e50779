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
  EventFileReader reader(in, {.resolution = std::nullopt,
                              .salvage = conversion.salvage,
                              .on_salvaged = conversion.on_salvaged,
                              .events_topic = conversion.events_topic,
                              .imu_topic = conversion.imu_topic,
                              .pose_topic = conversion.pose_topic});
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
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), "cannot create the output folder: " + ec.message());
  RecordingFolderSummary summary;
  Aedat4Writer writer(dir / "events.aedat4", {.compression = compression, .resolution = size});
  for (bool more = any; more; more = reader.read(batch)) {
    writer.write_events(batch);
    summary.events += static_cast<std::int64_t>(batch.size());
  }
  writer.write_imu(imu);
  if (!imu.empty()) write_imu_csv(dir / "imu.csv", imu);
  if (!poses.empty()) write_pose_csv(dir / "poses.csv", poses);
  writer.close();
  summary.imu_samples = static_cast<std::int64_t>(imu.size());
  summary.poses = static_cast<std::int64_t>(poses.size());
  return summary;
}

}  // namespace evalt
