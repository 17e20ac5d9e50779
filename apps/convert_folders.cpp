// `evalt convert`'s conversions into a folder.
#include "convert_folders.hpp"

#include <cstdio>
#include <filesystem>
#include <numbers>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/datasets/dataset.hpp"
#include "evalt/io/flights/recording_folder.hpp"
#include "evalt/io/flights/sample_csv.hpp"
#include "evalt/io/logs/ulog_flight.hpp"

namespace evalt::app {

namespace {

/// `out` as a folder's path: "flight/" names the folder "flight".
std::filesystem::path folder_path(const std::string& out) {
  std::filesystem::path dir = std::filesystem::path(out).lexically_normal();
  return dir.has_filename() ? dir : dir.parent_path();
}

/// `out`'s folder, checked: none of `names` in it may be one of `inputs`.
std::filesystem::path output_folder(const std::string& out, const std::vector<std::string>& names,
                                    const std::vector<std::filesystem::path>& inputs) {
  namespace fs = std::filesystem;
  const fs::path dir = folder_path(out);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw InputError(out, "exists and is not a folder");
  if (fs::is_directory(dir, ec)) {
    std::vector<fs::path> outputs;
    for (const std::string& name : names) outputs.push_back(dir / name);
    check_outputs(outputs, inputs);
  } else {
    check_output_path(dir);  // a new folder where one can be made
  }
  return dir;
}

}  // namespace

/// A recording into a flight folder's events.aedat4, imu.csv and poses.csv.
void convert_recording(const ConvertOptions& o, const EventFileConversion& conversion) {
  namespace fs = std::filesystem;
  const fs::path dir = output_folder(o.out, {"events.aedat4", "imu.csv", "poses.csv"}, {o.in});
  const RecordingFolderSummary s = write_recording_folder(o.in, dir, conversion);
  std::printf("%s: %lld events, %lld IMU samples, %lld poses (add camera.yaml and telemetry.csv to run it)\n",
              o.out.c_str(), static_cast<long long>(s.events), static_cast<long long>(s.imu_samples),
              static_cast<long long>(s.poses));
  for (const std::string& name : s.removed) {
    std::printf("%s: removed the %s that was there (this recording has none)\n", o.out.c_str(), name.c_str());
  }
}

void convert_dataset(ConvertOptions o, const CLI::App& cli) {
  o.datasets.width = o.width;
  o.datasets.height = o.height;
  const DatasetOptions options = dataset_options(o.datasets, cli);
  const DatasetFiles files = find_dataset_files(o.in, options.layout);
  const std::filesystem::path dir =
      output_folder(o.out, {"events.aedat4", "imu.csv", "telemetry.csv", "rtk.csv", "camera.yaml"},
                    {files.events, files.imu, files.ground_truth, files.calibration});
  const DatasetFolderSummary s = write_dataset_flight_folder(o.in, dir, options);
  std::printf("%s: %s sequence, %lld events, %lld IMU samples, %lld poses\n", o.out.c_str(),
              std::string(to_string(files.layout)).c_str(), static_cast<long long>(s.events),
              static_cast<long long>(s.imu_samples), static_cast<long long>(s.poses));
  if (s.poses == 0) std::printf("%s: no poses, so no telemetry.csv or rtk.csv: add them to run it\n", o.out.c_str());
  if (s.poses > 0) std::fputs(provenance_text(s.provenance).c_str(), stdout);
  for (const std::string& name : s.removed) {
    std::printf("%s: removed the %s that was there (this sequence has no poses)\n", o.out.c_str(), name.c_str());
  }
}

void convert_ulog(const ConvertOptions& o, const CLI::App& cli) {
  const UlogMapping mapping = ulog_mapping(o.ulog, cli);
  namespace fs = std::filesystem;
  const fs::path dir = output_folder(o.out, {"imu.csv", "telemetry.csv", "rtk.csv"}, {o.in});
  std::error_code ec;
  const UlogFlight flight = read_ulog_flight(o.in, mapping);
  if (flight.logs.telemetry.empty()) {
    throw InputError(o.in,
                     "no telemetry: no '" + mapping.attitude_topic + "' sample lies within the airspeed's samples");
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError(o.out, "cannot create the folder: " + ec.message());
  write_imu_csv(dir / "imu.csv", flight.logs.imu);
  write_telemetry_csv(dir / "telemetry.csv", flight.logs.telemetry);
  bool removed_truth = false;
  if (!flight.logs.truth.empty()) {
    write_ground_truth_csv(dir / "rtk.csv", flight.logs.truth);
  } else if (fs::is_regular_file(dir / "rtk.csv", ec)) {
    // Another flight's truth must not stay beside this flight's logs.
    removed_truth = fs::remove(dir / "rtk.csv", ec);
  }
  std::printf(
      "%s: %zu IMU, %zu telemetry and %zu ground-truth samples (truth: %s; %lld of %lld GPS samples with an "
      "RTK fix)\n",
      o.out.c_str(), flight.logs.imu.size(), flight.logs.telemetry.size(), flight.logs.truth.size(),
      std::string(to_string(flight.truth_source)).c_str(), static_cast<long long>(flight.rtk_samples),
      static_cast<long long>(flight.gps_samples));
  if (flight.gyro_bias_samples > 0) {
    std::printf("%s: the gyro's rates less the EKF's bias (%lld samples, mean %.3f %.3f %.3f deg/s)\n", o.out.c_str(),
                static_cast<long long>(flight.gyro_bias_samples), flight.mean_gyro_bias[0] * 180 / std::numbers::pi,
                flight.mean_gyro_bias[1] * 180 / std::numbers::pi, flight.mean_gyro_bias[2] * 180 / std::numbers::pi);
  }
  if (removed_truth) std::printf("%s: removed the rtk.csv that was there (this log gives no truth)\n", o.out.c_str());
  for (const std::string& w : ulog_warnings(flight)) warn(o.in, w);
}

}  // namespace evalt::app
