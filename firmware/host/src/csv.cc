// CSV reading for the phone's logs, and the trajectory and test-point formats.
#include "csv.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "peeploc/core/text.h"
#include "peeploc/core/units.h"
#include "peeploc/firmware_host/inputs.h"

namespace peeploc::fwhost {

Error CsvError(const CsvTable& t, int line, int column, const std::string& key,
               const std::string& message) {
  Error e;
  e.file = t.file;
  e.line = line;
  e.column = column;
  e.key = key;
  e.message = message;
  return e;
}

Result<CsvTable> ParseCsv(const std::string& text, const std::string& file) {
  CsvTable t;
  t.file = file;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    CsvRow row;
    row.line = number;
    size_t pos = 0;
    while (true) {
      const size_t comma = line.find(',', pos);
      std::string field = line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      size_t b = field.find_first_not_of(" \t");
      size_t e = field.find_last_not_of(" \t");
      row.columns.push_back(static_cast<int>(pos + (b == std::string::npos ? 0 : b)) + 1);
      row.fields.push_back(b == std::string::npos ? "" : field.substr(b, e - b + 1));
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    if (!have_header) {
      for (size_t i = 0; i < row.fields.size(); ++i) {
        if (row.fields[i].empty()) return CsvError(t, number, row.columns[i], "", "empty column name");
        if (!t.index.emplace(row.fields[i], i).second) {
          return CsvError(t, number, row.columns[i], row.fields[i], "duplicate column");
        }
      }
      t.header = row.fields;
      have_header = true;
      continue;
    }
    if (row.fields.size() != t.header.size()) {
      return CsvError(t, number, 1, "",
                      "expected " + std::to_string(t.header.size()) + " fields, got " +
                          std::to_string(row.fields.size()));
    }
    t.rows.push_back(std::move(row));
  }
  if (!have_header) return CsvError(t, 0, 0, "", "empty file: expected a header row");
  return t;
}

Status RequireColumns(const CsvTable& t, const std::vector<std::string>& names) {
  for (const auto& n : names) {
    if (!t.Has(n)) return CsvError(t, 0, 0, n, "missing column (header must name it)");
  }
  return Status::Ok();
}

Status CsvDoubles(const CsvTable& t, const CsvRow& row,
                  std::initializer_list<std::pair<const char*, double*>> fields) {
  for (const auto& [name, target] : fields) {
    auto value = CsvDouble(t, row, name);
    if (!value.ok()) return value.error();
    *target = value.value();
  }
  return Status::Ok();
}

Status RequireTimeColumn(const CsvTable& t, const std::string& base) {
  if (t.Has(base + "_s") || t.Has(base + "_ns")) return Status::Ok();
  return CsvError(t, 0, 0, base + "_s", "missing column (give " + base + "_s or " + base + "_ns)");
}

Result<double> CsvDouble(const CsvTable& t, const CsvRow& row, const std::string& name) {
  const size_t i = t.index.at(name);
  const std::string& s = row.fields[i];
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
    return CsvError(t, row.line, row.columns[i], name,
                    "expected a finite number, got " + QuoteValue(s, '\''));
  }
  return v;
}

Result<long long> CsvInt(const CsvTable& t, const CsvRow& row, const std::string& name) {
  const size_t i = t.index.at(name);
  const std::string& s = row.fields[i];
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE) {
    return CsvError(t, row.line, row.columns[i], name,
                    "expected an integer, got " + QuoteValue(s, '\''));
  }
  return v;
}

Result<long long> CsvTimeNs(const CsvTable& t, const CsvRow& row, const std::string& base) {
  if (t.Has(base + "_ns")) return CsvInt(t, row, base + "_ns");
  auto s = CsvDouble(t, row, base + "_s");
  if (!s.ok()) return s.error();
  if (std::fabs(s.value()) > 9.2e9) {
    const size_t i = t.index.at(base + "_s");
    return CsvError(t, row.line, row.columns[i], base + "_s", "time out of range");
  }
  return static_cast<long long>(SToNs(s.value()));
}

Result<std::string> ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Error e;
    e.file = path;
    e.message = "cannot open";
    return e;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result<std::vector<TrajectorySample>> ParseTrajectoryCsv(const std::string& text,
                                                         const std::string& file) {
  auto table = ParseCsv(text, file);
  if (!table.ok()) return table.error();
  const CsvTable& t = table.value();
  if (auto s = RequireTimeColumn(t, "time"); !s.ok()) return s.error();
  if (auto s = RequireColumns(t, {"x_m", "y_m"}); !s.ok()) return s.error();
  std::vector<TrajectorySample> out;
  for (const auto& row : t.rows) {
    TrajectorySample s;
    auto time = CsvTimeNs(t, row, "time");
    if (!time.ok()) return time.error();
    s.time_ns = time.value();
    if (auto st = CsvDoubles(t, row, {{"x_m", &s.x_m}, {"y_m", &s.y_m}}); !st.ok()) return st.error();
    if (t.Has("source")) {
      const size_t i = t.index.at("source");
      const std::string& v = row.fields[i];
      if (v == "gps" || v == "0") s.source = 0;
      else if (v == "pdr" || v == "1") s.source = 1;
      else
        return CsvError(t, row.line, row.columns[i], "source",
                        "expected gps or pdr, got " + QuoteValue(v, '\''));
    }
    if (auto st = AppendInTimeOrder(t, row, s, &out); !st.ok()) return st.error();
  }
  if (out.empty()) return CsvError(t, 0, 0, "", "no trajectory samples");
  return out;
}

Result<std::vector<TrajectorySample>> LoadTrajectory(const std::string& path) {
  return ParseFile(path, ParseTrajectoryCsv);
}

Result<std::vector<TestPointEntry>> ParseTestPoints(const std::string& text,
                                                    const std::string& file) {
  auto table = ParseCsv(text, file);
  if (!table.ok()) return table.error();
  const CsvTable& t = table.value();
  if (auto s = RequireColumns(t, {"id", "x_m", "y_m"}); !s.ok()) return s.error();
  if (auto s = RequireTimeColumn(t, "start"); !s.ok()) return s.error();
  if (auto s = RequireTimeColumn(t, "end"); !s.ok()) return s.error();
  std::vector<TestPointEntry> out;
  std::vector<int> lines;
  for (const auto& row : t.rows) {
    TestPointEntry p;
    p.id = row.fields[t.index.at("id")];
    if (p.id.empty()) return CsvError(t, row.line, row.columns[t.index.at("id")], "id", "empty id");
    if (auto st = CsvDoubles(t, row, {{"x_m", &p.x_m}, {"y_m", &p.y_m}}); !st.ok()) return st.error();
    auto start = CsvTimeNs(t, row, "start");
    if (!start.ok()) return start.error();
    auto end = CsvTimeNs(t, row, "end");
    if (!end.ok()) return end.error();
    p.start_ns = start.value();
    p.end_ns = end.value();
    if (p.end_ns < p.start_ns) return CsvError(t, row.line, 1, "end", "ends before it starts");
    for (size_t k = 0; k < out.size(); ++k) {
      if (p.start_ns <= out[k].end_ns && out[k].start_ns <= p.end_ns) {
        return CsvError(t, row.line, 1, "start",
                        "window overlaps test point '" + out[k].id + "' (line " +
                            std::to_string(lines[k]) + ")");
      }
    }
    out.push_back(p);
    lines.push_back(row.line);
  }
  return out;
}

Result<std::vector<TestPointEntry>> LoadTestPoints(const std::string& path) {
  return ParseFile(path, ParseTestPoints);
}

}  // namespace peeploc::fwhost
