// GPS inputs: NMEA 0183 GGA/RMC and CSV fixes, and the UTM local frame
// (GeographicLib's UTMUPS, Karney 2011, accurate to 5 nm).
#include <GeographicLib/UTMUPS.hpp>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "csv.h"
#include "peeploc/core/text.h"
#include "peeploc/firmware_host/inputs.h"

namespace peeploc::fwhost {
namespace {

Error NmeaError(const std::string& file, int line, const std::string& message) {
  Error e;
  e.file = file;
  e.line = line;
  e.message = message;
  return e;
}

bool ParseNumber(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(*v);
}

// ddmm.mmmm / dddmm.mmmm with a hemisphere letter.
bool ParseAngle(const std::string& value, const std::string& hemi, int degree_digits, double* deg) {
  if (value.size() < static_cast<size_t>(degree_digits) + 2) return false;
  double d = 0, m = 0;
  if (!ParseNumber(value.substr(0, degree_digits), &d) ||
      !ParseNumber(value.substr(degree_digits), &m) || m >= 60) return false;
  *deg = d + m / 60.0;
  if (hemi == "S" || hemi == "W") *deg = -*deg;
  else if (hemi != "N" && hemi != "E") return false;
  return true;
}

// hhmmss(.sss) -> ns since midnight.
bool ParseTimeOfDay(const std::string& s, int64_t* ns) {
  if (s.size() < 6) return false;
  double h = 0, m = 0, sec = 0;
  if (!ParseNumber(s.substr(0, 2), &h) || !ParseNumber(s.substr(2, 2), &m) ||
      !ParseNumber(s.substr(4), &sec) || h > 23 || m > 59 || sec >= 61) return false;
  *ns = static_cast<int64_t>(h) * 3600 * 1'000'000'000LL + static_cast<int64_t>(m) * 60'000'000'000LL +
        static_cast<int64_t>(std::llround(sec * 1e9));
  return true;
}

// Days since 1970-01-01 of a civil date (H. Hinnant's days_from_civil).
int64_t DaysFromCivil(int64_t y, int64_t m, int64_t d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

bool ParseDate(const std::string& s, int64_t* days) {
  if (s.size() != 6) return false;
  for (char c : s) if (c < '0' || c > '9') return false;
  const int dd = std::atoi(s.substr(0, 2).c_str());
  const int mm = std::atoi(s.substr(2, 2).c_str());
  const int yy = std::atoi(s.substr(4, 2).c_str());
  if (dd < 1 || dd > 31 || mm < 1 || mm > 12) return false;
  // Two-digit year: 80..99 are 1980..1999 (GPS time began in 1980).
  *days = DaysFromCivil(yy >= 80 ? 1900 + yy : 2000 + yy, mm, dd);
  return true;
}

}  // namespace

Result<std::vector<GpsFix>> ParseNmea(const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool have_date = false;
  int64_t day_ns = 0;
  int64_t last_tod_ns = -1;
  std::vector<GpsFix> out;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] != '$') return NmeaError(file, number, "not an NMEA sentence (must start with '$')");
    std::string body = line.substr(1);
    const size_t star = body.find('*');
    if (star != std::string::npos) {
      const std::string given = body.substr(star + 1);
      body = body.substr(0, star);
      unsigned sum = 0;
      for (char c : body) sum ^= static_cast<unsigned char>(c);
      char* end = nullptr;
      const unsigned long want = std::strtoul(given.c_str(), &end, 16);
      if (given.size() != 2 || end != given.c_str() + 2 || want != sum) {
        return NmeaError(file, number, "checksum mismatch");
      }
    }
    const auto f = SplitList(body);
    if (f[0].size() != 5) continue;
    const std::string type = f[0].substr(2);
    if (type == "RMC") {
      if (f.size() < 10) return NmeaError(file, number, "RMC: expected at least 10 fields");
      int64_t days = 0;
      if (!ParseDate(f[9], &days))
        return NmeaError(file, number, "RMC: bad date " + QuoteValue(f[9], '\''));
      int64_t tod = 0;
      if (!ParseTimeOfDay(f[1], &tod))
        return NmeaError(file, number, "RMC: bad time " + QuoteValue(f[1], '\''));
      day_ns = days * 86'400'000'000'000LL;
      have_date = true;
      last_tod_ns = tod;
    } else if (type == "GGA") {
      if (f.size() < 9) return NmeaError(file, number, "GGA: expected at least 9 fields");
      if (f[6].empty() || f[6] == "0") continue;  // no fix
      int64_t tod = 0;
      if (!ParseTimeOfDay(f[1], &tod))
        return NmeaError(file, number, "GGA: bad time " + QuoteValue(f[1], '\''));
      if (!have_date) return NmeaError(file, number, "GGA before any RMC: the date is unknown");
      // A GGA just after midnight following an RMC of the previous day.
      if (last_tod_ns >= 0 && tod + 43'200'000'000'000LL < last_tod_ns) {
        day_ns += 86'400'000'000'000LL;
      }
      last_tod_ns = tod;
      GpsFix fix;
      fix.line = number;
      fix.time_ns = day_ns + tod;
      if (!ParseAngle(f[2], f[3], 2, &fix.lat_deg)) return NmeaError(file, number, "GGA: bad latitude");
      if (!ParseAngle(f[4], f[5], 3, &fix.lon_deg)) return NmeaError(file, number, "GGA: bad longitude");
      double hdop = 0;
      if (!ParseNumber(f[8], &hdop) || hdop <= 0)
        return NmeaError(file, number, "GGA: bad HDOP " + QuoteValue(f[8], '\''));
      fix.accuracy_m = hdop * kNmeaUere_m;
      if (!out.empty() && fix.time_ns <= out.back().time_ns) {
        return NmeaError(file, number, "GGA: time does not increase");
      }
      out.push_back(fix);
    }
  }
  if (out.empty()) return NmeaError(file, 0, "no GGA fixes");
  return out;
}

Result<std::vector<GpsFix>> ParseGpsCsv(const std::string& text, const std::string& file) {
  auto table = ParseCsv(text, file);
  if (!table.ok()) return table.error();
  const CsvTable& t = table.value();
  if (auto s = RequireTimeColumn(t, "time"); !s.ok()) return s.error();
  if (auto s = RequireColumns(t, {"lat_deg", "lon_deg", "accuracy_m"}); !s.ok()) return s.error();
  std::vector<GpsFix> out;
  for (const auto& row : t.rows) {
    GpsFix fix;
    fix.line = row.line;
    auto time = CsvTimeNs(t, row, "time");
    if (!time.ok()) return time.error();
    auto lat = CsvDouble(t, row, "lat_deg");
    if (!lat.ok()) return lat.error();
    auto lon = CsvDouble(t, row, "lon_deg");
    if (!lon.ok()) return lon.error();
    auto acc = CsvDouble(t, row, "accuracy_m");
    if (!acc.ok()) return acc.error();
    if (std::fabs(lat.value()) > 84 || std::fabs(lon.value()) > 180) {
      return CsvError(t, row.line, row.columns[t.index.at("lat_deg")], "lat_deg",
                      "outside the UTM domain (|lat| <= 84, |lon| <= 180)");
    }
    if (acc.value() < 0) {
      return CsvError(t, row.line, row.columns[t.index.at("accuracy_m")], "accuracy_m", "must be >= 0");
    }
    fix.time_ns = time.value();
    fix.lat_deg = lat.value();
    fix.lon_deg = lon.value();
    fix.accuracy_m = acc.value();
    if (!out.empty() && fix.time_ns <= out.back().time_ns) {
      return CsvError(t, row.line, 1, "time", "times must increase strictly");
    }
    out.push_back(fix);
  }
  if (out.empty()) return CsvError(t, 0, 0, "", "no GPS fixes");
  return out;
}

Result<std::vector<GpsFix>> LoadGps(const std::string& path) {
  auto text = ReadTextFile(path);
  if (!text.ok()) return text.error();
  const size_t first = text->find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text.value()[first] == '$') return ParseNmea(text.value(), path);
  return ParseGpsCsv(text.value(), path);
}

Result<LocalFrame> MakeLocalFrame(double lat_deg, double lon_deg) {
  if (!(std::fabs(lat_deg) <= 84) || !(std::fabs(lon_deg) <= 180)) {
    Error e;
    e.key = "origin";
    e.message = "outside the UTM domain (|lat| <= 84, |lon| <= 180)";
    return e;
  }
  LocalFrame f;
  double gamma = 0, k = 0;
  GeographicLib::UTMUPS::Forward(lat_deg, lon_deg, f.zone, f.north, f.origin_easting_m,
                                 f.origin_northing_m, gamma, k);
  return f;
}

Result<std::pair<double, double>> ToLocal(const LocalFrame& frame, double lat_deg, double lon_deg) {
  if (!(std::fabs(lat_deg) <= 84) || !(std::fabs(lon_deg) <= 180)) {
    Error e;
    e.message = "position outside the UTM domain";
    return e;
  }
  int zone = 0;
  bool north = true;
  double x = 0, y = 0, gamma = 0, k = 0;
  try {
    // Forced into the origin's zone: continuous across a zone boundary.
    GeographicLib::UTMUPS::Forward(lat_deg, lon_deg, zone, north, x, y, gamma, k, frame.zone);
  } catch (const std::exception& ex) {  // GeographicLib throws for far-out zones
    Error e;
    e.message = std::string("UTM conversion: ") + ex.what();
    return e;
  }
  // Northing of a southern-hemisphere point in a northern frame (or the
  // reverse) differs by the false northing of 10,000 km.
  if (north != frame.north) y += north ? 10'000'000.0 : -10'000'000.0;
  return std::make_pair(x - frame.origin_easting_m, y - frame.origin_northing_m);
}

}  // namespace peeploc::fwhost
