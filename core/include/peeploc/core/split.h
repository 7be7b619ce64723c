// Splitting a list on one separator character, as the command-line lists
// ("a,b,c"), NMEA sentences and dotted key paths are split.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace peeploc {

// The fields between the separators, empty ones kept: "a,,b" -> {"a", "", "b"},
// "" -> {""}, "a," -> {"a", ""}.
inline std::vector<std::string> SplitOn(std::string_view text, char separator) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t end = text.find(separator, start);
    fields.emplace_back(text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) return fields;
    start = end + 1;
  }
}

}  // namespace peeploc
