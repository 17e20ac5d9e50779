// Reads the bags that ROS's own writer made (tests/io/bags/write_rosbag.py) and compares every
// event, IMU sample and pose with the values the script wrote beside them.
//   rosbag_acceptance_check DIR
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "evalt/core/error.hpp"
#include "evalt/io/bags/bag_reader.hpp"

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
  if (!ok) {
    std::printf("FAILED: %s\n", what.c_str());
    ++failures;
  }
}

std::vector<std::vector<std::string>> csv(const std::string& path) {
  std::ifstream f(path);
  if (!f) {
    std::printf("FAILED: cannot open %s\n", path.c_str());
    std::exit(1);
  }
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(f, line);  // the column names
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// Python's repr of a float reads back to the same double.
double number(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const auto events = csv(dir + "/events.csv"), imu = csv(dir + "/imu.csv"), poses = csv(dir + "/poses.csv");
  int bags = 0;
  for (const std::string compression : {"none", "bz2", "lz4"}) {
    for (const std::string cut : {"", "_cut"}) {
      const std::string path = dir + "/flight_" + compression + cut + ".bag";
      const std::string at = path + ": ";
      try {
        evalt::BagReader reader(path);
        ++bags;
        check(reader.container().indexed() == cut.empty(), at + "indexed() is " + (cut.empty() ? "false" : "true"));
        check(reader.container().compression() == compression, at + "compression " + reader.container().compression());
        check(reader.resolution() == cv::Size(346, 260), at + "resolution");
        const evalt::EventBuffer got = evalt::read_all(reader);
        check(got.size() == events.size(),
              at + std::to_string(got.size()) + " events, " + std::to_string(events.size()) + " written");
        for (std::size_t i = 0; i < got.size() && i < events.size(); ++i) {
          const evalt::Event want{std::stoll(events[i][0]), static_cast<std::uint16_t>(std::stoi(events[i][1])),
                                  static_cast<std::uint16_t>(std::stoi(events[i][2])),
                                  static_cast<std::uint8_t>(std::stoi(events[i][3]))};
          if (!(got[i] == want)) {
            check(false, at + "event " + std::to_string(i) + " differs");
            break;
          }
        }
        const auto samples = reader.imu();
        check(samples.size() == imu.size(), at + std::to_string(samples.size()) + " IMU samples");
        for (std::size_t i = 0; i < samples.size() && i < imu.size(); ++i) {
          const auto& r = imu[i];
          const auto& s = samples[i];
          if (s.t != std::stoll(r[0]) || s.gx != number(r[1]) || s.gy != number(r[2]) || s.gz != number(r[3]) ||
              s.ax != number(r[4]) || s.ay != number(r[5]) || s.az != number(r[6])) {
            check(false, at + "IMU sample " + std::to_string(i) + " differs");
            break;
          }
        }
        const auto p = reader.poses();
        check(p.size() == poses.size(), at + std::to_string(p.size()) + " poses");
        for (std::size_t i = 0; i < p.size() && i < poses.size(); ++i) {
          const auto& r = poses[i];
          if (p[i].t != std::stoll(r[0]) || p[i].px != number(r[1]) || p[i].py != number(r[2]) ||
              p[i].pz != number(r[3]) || p[i].qx != number(r[4]) || p[i].qy != number(r[5]) ||
              p[i].qz != number(r[6]) || p[i].qw != number(r[7])) {
            check(false, at + "pose " + std::to_string(i) + " differs");
            break;
          }
        }
        check(reader.time_source() == "header stamp", at + "time source " + reader.time_source());
      } catch (const evalt::Error& e) {
        check(false, e.what());
      }
    }
  }
  std::printf("%d bags of %zu events, %zu IMU samples, %zu poses: %s\n", bags, events.size(), imu.size(), poses.size(),
              failures == 0 ? "all equal" : "FAILED");
  return failures == 0 ? 0 : 1;
}
