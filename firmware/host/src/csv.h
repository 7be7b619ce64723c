// A strict little CSV reader for the phone's logs: a header row naming the
// columns, then rows of the same width; '#' starts a comment line; fields are
// not quoted. Errors name file:line:column (column = the field's first byte).
#pragma once

#include <initializer_list>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "peeploc/core/status.h"
#include "peeploc/firmware_host/inputs.h"

namespace peeploc::fwhost {

struct CsvRow {
  int line = 0;
  std::vector<std::string> fields;
  std::vector<int> columns;  // 1-based character column of each field
};

struct CsvTable {
  std::string file;
  std::map<std::string, size_t> index;  // header name -> field position
  std::vector<std::string> header;
  std::vector<CsvRow> rows;
  bool Has(const std::string& name) const { return index.count(name) != 0; }
};

Result<CsvTable> ParseCsv(const std::string& text, const std::string& file);

Error CsvError(const CsvTable& t, int line, int column, const std::string& key,
               const std::string& message);
// Field `name` of `row` as a finite double / an integer.
Result<double> CsvDouble(const CsvTable& t, const CsvRow& row, const std::string& name);
Result<long long> CsvInt(const CsvTable& t, const CsvRow& row, const std::string& name);
// time_ns, or time_s converted (rounded to the nearest ns) for base "time".
Result<long long> CsvTimeNs(const CsvTable& t, const CsvRow& row, const std::string& base);
// The named fields of `row` as finite doubles, read in order into their
// targets; the first bad field's error.
Status CsvDoubles(const CsvTable& t, const CsvRow& row,
                  std::initializer_list<std::pair<const char*, double*>> fields);
Status RequireColumns(const CsvTable& t, const std::vector<std::string>& names);
Status RequireTimeColumn(const CsvTable& t, const std::string& base);

// Appends `sample` (which has time_ns) to *out, read from `row`, unless its
// time does not come strictly after the last one's.
template <typename Sample>
Status AppendInTimeOrder(const CsvTable& t, const CsvRow& row, const Sample& sample, std::vector<Sample>* out) {
  if (!out->empty() && sample.time_ns <= out->back().time_ns) {
    return CsvError(t, row.line, 1, "time", "times must increase strictly");
  }
  out->push_back(sample);
  return Status::Ok();
}

// The file at `path` read and given to `parse(text, path)`.
template <typename Parse>
auto ParseFile(const std::string& path, Parse parse) -> decltype(parse(std::string(), path)) {
  auto text = ReadTextFile(path);
  if (!text.ok()) return text.error();
  return parse(text.value(), path);
}

}  // namespace peeploc::fwhost
