// `peeploc paper --csv-dir DIR`: the paper tables and the pooled CDFs as CSV
// (analysis::PaperCsv; docs/results-schema.md, "Paper CSVs"), so a reader can
// regenerate the tables and CDF figures of docs/results.md from them.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "peeploc/analysis/report.h"

namespace peeploc::app {
namespace {

Error DirError(const std::string& path, const std::string& message) {
  return MakeError(message, "", path);
}

}  // namespace

Status PreparePaperCsvDir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return DirError(dir, "cannot create the CSV directory: " + ec.message());
  if (!std::filesystem::is_directory(dir, ec)) return DirError(dir, "not a directory");
  if (::access(dir.c_str(), W_OK) != 0) return DirError(dir, "the CSV directory is not writable");
  return Status::Ok();
}

Status WritePaperCsvs(const std::string& dir, std::span<const analysis::RunErrors> runs) {
  const analysis::PaperCsvText csv = analysis::PaperCsv(runs);
  const std::vector<std::pair<std::string, const std::string*>> files = {
      {dir + "/" + kPaperTableCsv, &csv.table}, {dir + "/" + kPaperCdfCsv, &csv.cdf}};
  // Both written to temporary files first and renamed only when both are
  // complete: an error leaves neither a partial file nor a temporary one.
  std::vector<std::string> temps;
  auto fail = [&](const std::string& path, const std::string& message) -> Status {
    for (const std::string& t : temps) std::remove(t.c_str());
    return DirError(path, message);
  };
  for (const auto& [path, text] : files) {
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    temps.push_back(tmp);
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << *text;
    out.close();
    if (!out) return fail(path, "cannot write CSV");
  }
  for (size_t i = 0; i < files.size(); ++i) {
    if (std::rename(temps[i].c_str(), files[i].first.c_str()) != 0) {
      for (size_t k = 0; k < i; ++k) std::remove(files[k].first.c_str());
      return fail(files[i].first, "cannot rename the temporary CSV into place");
    }
  }
  return Status::Ok();
}

}  // namespace peeploc::app
