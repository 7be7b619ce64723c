// Phone inputs: NMEA GGA/RMC, GPS and trajectory CSV, the test-point log, UTM.
#include <gtest/gtest.h>

#include <cmath>

#include "common/error_text.h"
#include "peeploc/firmware_host/inputs.h"

namespace peeploc::fwhost {
namespace {

using ::peeploc::testing::ErrorText;

// Sentences with their checksums (XOR of the bytes between '$' and '*').
std::string WithChecksum(const std::string& body) {
  unsigned sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char buf[8];
  std::snprintf(buf, sizeof buf, "*%02X", sum);
  return "$" + body + buf + "\r\n";
}

TEST(Nmea, GgaWithRmcDateGivesUnixTimeAndHdopAccuracy) {
  const std::string text =
      WithChecksum("GPRMC,123519.00,A,4807.038,N,01131.000,E,0.0,0.0,230394,,") +
      WithChecksum("GPGGA,123519.00,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,") +
      WithChecksum("GNGGA,123520.50,4807.040,N,01131.002,E,1,08,2.0,545.4,M,46.9,M,,") +
      WithChecksum("GPGGA,123521.00,,,,,0,00,,,M,,M,,");  // no fix: skipped
  auto fixes = ParseNmea(text, "walk.nmea");
  ASSERT_TRUE(fixes.ok()) << fixes.error().ToString();
  ASSERT_EQ(fixes->size(), 2u);
  // 1994-03-23 12:35:19 UTC = 764426119 s since the epoch.
  EXPECT_EQ(fixes.value()[0].time_ns, 764'426'119'000'000'000LL);
  EXPECT_EQ(fixes.value()[1].time_ns - fixes.value()[0].time_ns, 1'500'000'000LL);
  EXPECT_NEAR(fixes.value()[0].lat_deg, 48.0 + 7.038 / 60.0, 1e-12);
  EXPECT_NEAR(fixes.value()[0].lon_deg, 11.0 + 31.0 / 60.0, 1e-12);
  EXPECT_DOUBLE_EQ(fixes.value()[0].accuracy_m, 0.9 * kNmeaUere_m);
  EXPECT_EQ(fixes.value()[1].line, 3);
}

TEST(Nmea, ErrorsNameTheLine) {
  EXPECT_EQ(
      ErrorText(ParseNmea(WithChecksum("GPRMC,123519,A,4807.038,N,01131.000,E,0,0,230394,,") +
                              "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*00\n",
                          "g.nmea")),
      "g.nmea:2: checksum mismatch");
  EXPECT_EQ(
      ErrorText(ParseNmea(
          WithChecksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), "g.nmea")),
      "g.nmea:1: GGA before any RMC: the date is unknown");
  EXPECT_EQ(ErrorText(ParseNmea(
                WithChecksum("GPRMC,000000,A,3352.000,S,15112.000,E,0,0,010120,,") +
                    WithChecksum("GPGGA,000001,3352.000,S,15112.000,X,1,08,0.9,1,M,1,M,,"),
                "g.nmea")),
            "g.nmea:2: GGA: bad longitude");
}

TEST(GpsCsv, ParsesAndRejectsWithFileLineColumn) {
  auto ok = ParseGpsCsv(
      "time_s,lat_deg,lon_deg,accuracy_m\n0.5,39.99,-0.07,4\n1.5,39.99,-0.07,25\n", "g.csv");
  ASSERT_TRUE(ok.ok()) << ok.error().ToString();
  ASSERT_EQ(ok->size(), 2u);
  EXPECT_EQ(ok.value()[0].time_ns, 500'000'000);
  EXPECT_DOUBLE_EQ(ok.value()[1].accuracy_m, 25.0);
  EXPECT_EQ(ErrorText(ParseGpsCsv("time_s,lat_deg,lon_deg,accuracy_m\n0.5,39.99,abc,4\n", "g.csv")),
            "g.csv:2:11: lon_deg: expected a finite number, got 'abc'");
  EXPECT_EQ(ErrorText(ParseGpsCsv("time_s,lat_deg,lon_deg\n0,1,2\n", "g.csv")),
            "g.csv: accuracy_m: missing column (header must name it)");
}

TEST(TrajectoryCsv, ParsesSourcesAndRequiresIncreasingTimes) {
  auto t = ParseTrajectoryCsv("time_ns,x_m,y_m,source\n0,1,2,gps\n10,3,4,pdr\n", "t.csv");
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  EXPECT_EQ(t.value()[0].source, 0);
  EXPECT_EQ(t.value()[1].source, 1);
  EXPECT_EQ(ErrorText(ParseTrajectoryCsv("time_s,x_m,y_m\n1,0,0\n# comment\n1,1,1\n", "t.csv")),
            "t.csv:4:1: time: times must increase strictly");
  EXPECT_EQ(ErrorText(ParseTrajectoryCsv("time_s,x_m,y_m\n1,0\n", "t.csv")),
            "t.csv:2:1: expected 3 fields, got 2");
  EXPECT_EQ(ErrorText(ParseTrajectoryCsv("time_s,x_m,y_m,source\n1,0,0,wifi\n", "t.csv")),
            "t.csv:2:7: source: expected gps or pdr, got 'wifi'");
}

TEST(TestPoints, ParsesAndRejectsOverlaps) {
  auto p = ParseTestPoints("id,x_m,y_m,start_s,end_s\nA,1,2,10,20\nB,3,4,21,30\n", "p.csv");
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(p.value()[1].id, "B");
  EXPECT_EQ(p.value()[1].start_ns, 21'000'000'000LL);
  EXPECT_EQ(
      ErrorText(ParseTestPoints("id,x_m,y_m,start_s,end_s\nA,1,2,10,20\nB,3,4,20,30\n", "p.csv")),
      "p.csv:3:1: start: window overlaps test point 'A' (line 2)");
  EXPECT_EQ(ErrorText(ParseTestPoints("id,x_m,y_m,start_s,end_s\nA,1,2,10,5\n", "p.csv")),
            "p.csv:2:1: end: ends before it starts");
}

TEST(Utm, LocalFrameMatchesKnownOffsets) {
  // Universitat Jaume I, Castellon (zone 30N). One arc-second of latitude is
  // ~30.87 m there; one of longitude ~30.87 * cos(40 deg) = 23.7 m.
  auto frame = MakeLocalFrame(39.9937, -0.0690);
  ASSERT_TRUE(frame.ok());
  EXPECT_EQ(frame->zone, 30);
  EXPECT_TRUE(frame->north);
  auto origin = ToLocal(frame.value(), 39.9937, -0.0690);
  ASSERT_TRUE(origin.ok());
  EXPECT_NEAR(origin->first, 0.0, 1e-9);
  EXPECT_NEAR(origin->second, 0.0, 1e-9);
  auto north = ToLocal(frame.value(), 39.9937 + 1.0 / 3600, -0.0690);
  ASSERT_TRUE(north.ok());
  // Meridian arc per arc-second at 40 deg: M = a(1-e^2)/(1-e^2 sin^2)^1.5 * pi/648000 = 30.86 m,
  // times the UTM scale (0.9996 at the central meridian, a little more 3 deg away).
  EXPECT_NEAR(north->second, 30.85, 0.03);
  // Grid convergence: 2.931 deg east of zone 30's central meridian (3 W), grid
  // north is turned by gamma = atan(tan(2.931 deg) sin(40 deg)) = 1.884 deg, so
  // true north has an easting component of -30.85 sin(gamma) = -1.014 m.
  EXPECT_NEAR(north->first, -1.014, 0.01);
  auto east = ToLocal(frame.value(), 39.9937, -0.0690 + 1.0 / 3600);
  ASSERT_TRUE(east.ok());
  // Parallel arc: N cos(lat) pi/648000 = 23.72 m, times the scale 1.0004.
  EXPECT_NEAR(east->first, 23.73, 0.03);
  // Across the zone boundary (0 deg E starts zone 31): still continuous.
  auto across = ToLocal(frame.value(), 39.9937, 0.0010);
  ASSERT_TRUE(across.ok());
  EXPECT_NEAR(across->first, 0.0700 * 3600 * 23.73, 6.0);
  EXPECT_FALSE(MakeLocalFrame(85.0, 0.0).ok());
}

}  // namespace
}  // namespace peeploc::fwhost
