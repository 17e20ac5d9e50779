#include "evalt/io/flights/sample_csv.hpp"

#include <gtest/gtest.h>

#include "evalt/core/error.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

std::string error_of(void (*read)(const std::filesystem::path&), const std::string& text) {
  test::TempDir dir;
  const auto p = dir.write("in.csv", text);
  try {
    read(p);
  } catch (const InputError& e) {
    std::string m = e.what();
    return m.substr(m.find("in.csv"));
  }
  return "";
}

void imu(const std::filesystem::path& p) { read_imu_csv(p); }
void telemetry(const std::filesystem::path& p) { read_telemetry_csv(p); }
void truth(const std::filesystem::path& p) { read_ground_truth_csv(p); }

TEST(ImuCsv, ReadsColumnsByNameInAnyOrder) {
  test::TempDir dir;
  const auto p = dir.write("imu.csv", "# gyro in rad/s\nt,ax,ay,az,gx,gy,gz,temp\n100,0.1,0.2,-9.81,1.5,-2.5,3,27\n");
  const auto s = read_imu_csv(p);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].t, 100);
  EXPECT_DOUBLE_EQ(s[0].gx, 1.5);
  EXPECT_DOUBLE_EQ(s[0].gy, -2.5);
  EXPECT_DOUBLE_EQ(s[0].gz, 3.0);
  EXPECT_DOUBLE_EQ(s[0].ax, 0.1);
  EXPECT_DOUBLE_EQ(s[0].ay, 0.2);
  EXPECT_DOUBLE_EQ(s[0].az, -9.81);
}

TEST(TelemetryCsv, OptionalColumnsMayBeAbsentOrEmpty) {
  test::TempDir dir;
  auto s = read_telemetry_csv(dir.write("a.csv", "t,airspeed,roll,pitch\n0,15.5,0.1,-0.05\n"));
  ASSERT_EQ(s.size(), 1u);
  EXPECT_DOUBLE_EQ(s[0].airspeed, 15.5);
  EXPECT_DOUBLE_EQ(s[0].roll, 0.1);
  EXPECT_DOUBLE_EQ(s[0].pitch, -0.05);
  EXPECT_FALSE(s[0].yaw.has_value());
  s = read_telemetry_csv(dir.write("b.csv", "t,airspeed,roll,pitch,yaw,groundspeed\n0,15,0,0,1.25,\n"));
  ASSERT_TRUE(s[0].yaw.has_value());
  EXPECT_DOUBLE_EQ(*s[0].yaw, 1.25);
  EXPECT_FALSE(s[0].groundspeed.has_value());
}

TEST(GroundTruthCsv, KeepsThePhase) {
  test::TempDir dir;
  const auto s = read_ground_truth_csv(dir.write("rtk.csv", "t,altitude,phase\n0,20.5,cruise\n100000,19.9,descent\n"));
  ASSERT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(s[1].altitude, 19.9);
  EXPECT_EQ(s[1].phase, "descent");
}

TEST(SampleCsv, RoundTripsExactly) {
  test::TempDir dir;
  const std::vector<ImuSample> imu_in = {{10, 0.1, -0.2, 1.0 / 3.0, 0, 9.80665, -1e-9}, {20, 1, 2, 3, 4, 5, 6}};
  write_imu_csv(dir / "imu.csv", imu_in);
  const auto imu_out = read_imu_csv(dir / "imu.csv");
  ASSERT_EQ(imu_out.size(), 2u);
  EXPECT_EQ(imu_out[0].gz, 1.0 / 3.0);  // shortest round-trip text: bit-exact
  EXPECT_EQ(imu_out[0].az, -1e-9);

  const std::vector<TelemetrySample> tel_in = {{0, 15.25, 0.5, -0.125, 2.0, std::nullopt}, {5, 16, 0, 0, {}, 14.5}};
  write_telemetry_csv(dir / "tel.csv", tel_in);
  const auto tel_out = read_telemetry_csv(dir / "tel.csv");
  ASSERT_EQ(tel_out.size(), 2u);
  EXPECT_EQ(tel_out[0].yaw, 2.0);
  EXPECT_FALSE(tel_out[0].groundspeed.has_value());
  EXPECT_FALSE(tel_out[1].yaw.has_value());
  EXPECT_EQ(tel_out[1].groundspeed, 14.5);
  EXPECT_FALSE(tel_out[1].vn.has_value());

  TelemetrySample moving{7, 15, 0.1, 0.05, -3.0, 15.5};
  moving.vn = 14.25;
  moving.ve = -4.5;
  moving.vd = 0.125;
  write_telemetry_csv(dir / "vel.csv", std::vector<TelemetrySample>{moving});
  EXPECT_EQ(test::read_text(dir / "vel.csv"),
            "t,airspeed,roll,pitch,yaw,groundspeed,vn,ve,vd\n7,15,0.1,0.05,-3,15.5,14.25,-4.5,0.125\n");
  const auto vel_out = read_telemetry_csv(dir / "vel.csv");
  ASSERT_EQ(vel_out.size(), 1u);
  EXPECT_EQ(vel_out[0].vn, 14.25);
  EXPECT_EQ(vel_out[0].ve, -4.5);
  EXPECT_EQ(vel_out[0].vd, 0.125);
  EXPECT_TRUE(vel_out[0].has_ground_velocity());

  const std::vector<GroundTruthSample> gt_in = {{0, 20.125, "cruise"}, {100000, 0.5, "landing"}};
  write_ground_truth_csv(dir / "rtk.csv", gt_in);
  EXPECT_EQ(test::read_text(dir / "rtk.csv"), "t,altitude,phase\n0,20.125,cruise\n100000,0.5,landing\n");
}

TEST(SampleCsv, TheStreamingReaderMapsEveryTimeThroughItsClock) {
  test::TempDir dir;
  const auto path = dir / "telemetry.csv";
  write_telemetry_csv(path,
                      std::vector<TelemetrySample>{{0, 15, 0, 0}, {10'000'000, 15, 0, 0}, {20'000'000, 15, 0, 0}});
  SampleCsvReader<TelemetrySample> reader(path, ClockMap{500, -50, 10'000'000});
  std::vector<std::int64_t> times;
  while (const TelemetrySample* s = reader.next()) times.push_back(s->t);
  EXPECT_EQ(times, (std::vector<std::int64_t>{500 + 500, 10'000'500, 20'000'500 - 500}));
}

TEST(SampleCsv, BadInputNamesFileLineAndProblem) {
  EXPECT_EQ(error_of(imu, ""), "in.csv: empty file: expected a header 't,gx,gy,gz,ax,ay,az'");
  EXPECT_EQ(error_of(imu, "t,gx,gy,gz,ax,ay\n"), "in.csv:1: header lacks column 'az' (expected 't,gx,gy,gz,ax,ay,az')");
  EXPECT_EQ(error_of(imu, "t,gx,gy,gz,ax,ay,az\n1,0,0,0,0,0,zero\n"),
            "in.csv:2: bad value 'zero' in column 'az': expected a finite number");
  EXPECT_EQ(error_of(imu, "t,gx,gy,gz,ax,ay,az\n1,0,0,0,0,0,nan\n"),
            "in.csv:2: bad value 'nan' in column 'az': expected a finite number");
  EXPECT_EQ(error_of(imu, "t,gx,gy,gz,ax,ay,az\n1,0,0,0\n"), "in.csv:2: row has 4 columns, the header 7");
  EXPECT_EQ(error_of(imu, "t,gx,gy,gz,ax,ay,az\n1.5,0,0,0,0,0,0\n"),
            "in.csv:2: bad timestamp '1.5': expected integer microseconds");
  EXPECT_EQ(error_of(telemetry, "t,airspeed,roll,pitch\n10,1,0,0\n# c\n5,1,0,0\n"),
            "in.csv:4: timestamp 5 goes back in time (previous 10)");
  EXPECT_EQ(error_of(telemetry, "t,airspeed,roll,pitch\n10,,0,0\n"), "in.csv:2: empty value in column 'airspeed'");
  EXPECT_EQ(error_of(truth, "t,alt\n0,1\n"), "in.csv:1: header lacks column 'altitude' (expected 't,altitude')");
}

TEST(SampleCsv, ValuesNoSensorReportsAreBadInputAtTheirLine) {
  const std::string imu_header = "t,gx,gy,gz,ax,ay,az\n", telemetry_header = "t,airspeed,roll,pitch,yaw,groundspeed\n";
  EXPECT_EQ(error_of(telemetry, telemetry_header + "0,20,0,0,0,20\n10,20,1e30,0,0,20\n"),
            "in.csv:3: roll 1e+30 rad is beyond +-3.14159");
  EXPECT_EQ(error_of(telemetry, telemetry_header + "0,20,0,1.6,0,20\n"), "in.csv:2: pitch 1.6 rad is beyond +-1.5708");
  EXPECT_EQ(error_of(telemetry, telemetry_header + "0,20,0,0,45,20\n"), "in.csv:2: yaw 45 rad is beyond +-6.28319");
  EXPECT_EQ(error_of(telemetry, telemetry_header + "0,2e4,0,0,0,20\n"),
            "in.csv:2: airspeed 20000 m/s is beyond +-400");
  EXPECT_EQ(error_of(telemetry, "t,airspeed,roll,pitch,yaw,groundspeed,vn,ve,vd\n0,20,0,0,0,20,0,0,-900\n"),
            "in.csv:2: vd -900 m/s is beyond +-400");
  EXPECT_EQ(error_of(imu, imu_header + "0,0,1e5,0,0,0,9.8\n"), "in.csv:2: gy 100000 rad/s is beyond +-70");
  EXPECT_EQ(error_of(imu, imu_header + "0,0,0,0,0,0,-1e9\n"), "in.csv:2: az -1e+09 m/s^2 is beyond +-2000");
  EXPECT_EQ(error_of(truth, "t,altitude\n0,20\n10,2e5\n"),
            "in.csv:3: altitude 200000 m is outside -1000..100000 m above the ground");
  // A clock jump of years between two rows is a damaged timestamp, not a gap in one flight.
  EXPECT_EQ(error_of(imu, imu_header + "1000,0,0,0,0,0,9.8\n94608000001000,0,0,0,0,0,9.8\n"),
            "in.csv:3: timestamp 94608000001000 us is 9.4608e+07 s after the previous row's: a damaged timestamp "
            "(samples of one flight are at most a day apart)");
  // The bounds leave every real flight alone: a loop's inverted roll, a steep dive, a spin's rates.
  test::TempDir dir;
  EXPECT_EQ(read_telemetry_csv(dir.write("t.csv", telemetry_header + "0,30,3.1,-1.5,6.2,35\n")).size(), 1u);
  EXPECT_EQ(read_imu_csv(dir.write("i.csv", imu_header + "0,30,-30,20,150,-150,90\n86400000000,0,0,0,0,0,9.8\n")).size(),
            2u);
}

TEST(SampleCsv, MissingFileIsAnInputError) { EXPECT_THROW(read_imu_csv("/nonexistent/imu.csv"), InputError); }

}  // namespace
}  // namespace evalt
