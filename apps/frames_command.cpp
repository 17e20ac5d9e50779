// `evalt frames FILE.aedat4 --out DIR`: a DAVIS recording's APS frames as PNG images, for
// looking at the scene or as a real ground texture (`simulate --texture`).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "evalt/core/atomic_file.hpp"
#include "evalt/core/error.hpp"
#include "evalt/io/events/aedat4.hpp"

namespace evalt::app {
namespace {

/// An image as PNG bytes; 16-bit frames stay 16-bit (PNG holds them losslessly).
std::string png_bytes(const cv::Mat& image, const std::string& name) {
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", image, png)) throw InputError(name, "cannot encode the frame as PNG");
  return {png.begin(), png.end()};
}

}  // namespace

Command add_frames_command(CLI::App& app) {
  struct Options {
    std::string in, out;
    bool eight_bit = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cli =
      app.add_subcommand("frames", "Write the APS frames of an AEDAT4 file (a DAVIS camera's images) as PNG");
  cli->add_option("FILE", o->in, "AEDAT4 file with a frame stream")->required();
  cli->add_option("--out", o->out, "folder for frame_NNNNN.png and frames.csv (index, time, exposure)")->required();
  cli->add_flag("--8bit", o->eight_bit,
                "scale 16-bit frames to 8 bits: from 0..1023 (a DAVIS's 10-bit ADC) when no value is above it, else "
                "from 0..65535");
  cli->footer(
      "Examples:\n  evalt frames davis.aedat4 --out frames/\n  evalt frames davis.aedat4 --out texture/ --8bit\n");
  return {cli, [o] {
            namespace fs = std::filesystem;
            const fs::path dir = o->out;
            std::error_code ec;
            if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
              throw InputError(o->out, "exists and is not a folder");
            Aedat4Reader reader(o->in);
            bool has_frames = false;
            for (const Aedat4Stream& s : reader.streams()) has_frames = has_frames || s.type == "FRME";
            if (!has_frames) throw InputError(o->in, "no frame stream (FRME) in the file");
            fs::create_directories(dir, ec);
            if (ec) throw InputError(o->out, "cannot create the folder: " + ec.message());
            check_outputs(std::vector{dir / "frames.csv"}, std::vector<fs::path>{o->in});
            AtomicOutputFile index(dir / "frames.csv");
            index.write("index,t_us,exposure_begin_us,exposure_end_us,offset_x,offset_y,width,height,file\n");
            Aedat4Frame frame;
            cv::Mat scaled;
            int n = 0;
            while (reader.read_frame(frame)) {
              char name[32];
              std::snprintf(name, sizeof name, "frame_%05d.png", n);
              const cv::Mat* image = &frame.image;
              if (o->eight_bit && frame.image.depth() == CV_16U) {
                double lo = 0, hi = 0;
                cv::minMaxLoc(frame.image.reshape(1), &lo, &hi);
                // A 10-bit ADC's values stored as they are fill 0..1023 only.
                const double top = hi > 1023 ? 65535 : 1023;
                frame.image.convertTo(scaled, CV_8U, 255.0 / top);
                image = &scaled;
              }
              AtomicOutputFile png(dir / name);
              png.write(png_bytes(*image, (dir / name).string()));
              png.commit();
              index.write(std::to_string(n) + "," + std::to_string(frame.t) + "," +
                          std::to_string(frame.exposure_begin_t) + "," + std::to_string(frame.exposure_end_t) + "," +
                          std::to_string(frame.offset.x) + "," + std::to_string(frame.offset.y) + "," +
                          std::to_string(frame.image.cols) + "," + std::to_string(frame.image.rows) + "," + name +
                          "\n");
              ++n;
            }
            index.commit();
            std::printf("%s: %d frames\n", o->out.c_str(), n);
          }};
}

}  // namespace evalt::app
