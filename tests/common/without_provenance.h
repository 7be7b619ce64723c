// A JSON document of ours without its trailing "provenance" member (software
// version, commit, command line: docs/results-schema.md), for tests that compare
// the documents of two command lines that differ by design.
#pragma once

#include <string>

namespace peeploc::test {

inline std::string WithoutProvenance(const std::string& json) {
  const size_t at = json.find(",\n  \"provenance\": {");
  return at == std::string::npos ? json : json.substr(0, at);
}

}  // namespace peeploc::test
