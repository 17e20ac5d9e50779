// Links against an installed evalt and runs the README's example on the bundled tiny flight:
// proves the exported package is usable and the README's code compiles and works.
#include <filesystem>
#include <string_view>

#include <evalt/io/events/aedat4.hpp>
#include <evalt/io/calibration/camera_yaml.hpp>
#include <evalt/io/flights/sample_csv.hpp>
#include <evalt/pipeline/pipeline.hpp>
#include <evalt/version.hpp>

namespace {
int estimates = 0;
void publish_height(std::int64_t, double) { ++estimates; }
void log_skip(std::int64_t, std::string_view) {}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::filesystem::path flight = argv[1];
  const auto imu_samples = evalt::read_imu_csv(flight / "imu.csv");
  const auto telemetry_samples = evalt::read_telemetry_csv(flight / "telemetry.csv");
  evalt::Aedat4Reader events(flight / "events.aedat4");
  evalt::EventBuffer event_batch;

  // --- as in README.md ---
  const evalt::CameraModel camera = evalt::read_camera_yaml(flight / "camera.yaml");
  evalt::PipelineConfig config;  // the thesis' values; or read_pipeline_config()
  evalt::Pipeline pipeline(config, camera, [](const evalt::SliceResult& r) {
    if (r.altitude_m)
      publish_height(r.t_us, *r.altitude_m);  // one result per slice
    else
      log_skip(r.t_us, to_string(r.skip_reason));  // no estimate, and why
  });
  pipeline.push_imu(imu_samples);
  pipeline.push_telemetry(telemetry_samples);
  while (events.read_events(event_batch)) pipeline.push_events(event_batch);
  pipeline.finish();
  // --- end of the README's example ---
  static_assert(EVALT_VERSION_MAJOR >= 0, "the installed version header is usable");
  return estimates > 50 ? 0 : 1;  // 2 s of flight: about 90 slices, nearly all with an estimate
}
