// A small, strict command-line option parser: every option is declared with its
// help text, unknown options and missing values are errors that name them.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "peeploc/core/status.h"

namespace peeploc::app {

struct OptionSpec {
  std::string name;        // long name without dashes, e.g. "seed"
  char short_name = 0;     // e.g. 'o'
  std::string value_name;  // empty: a flag without a value
  std::string help;
};

struct CommandSpec {
  std::string name;
  std::string summary;      // one line for `peeploc --help`
  std::string usage;        // e.g. "SCENARIO -o FILE [--seed N]"
  std::string description;  // paragraph(s) for `peeploc <cmd> --help`
  std::vector<std::string> positionals;  // names of required positionals
  std::vector<OptionSpec> options;
  std::vector<std::string> optional_positionals = {};  // accepted after the required ones
};

struct ParsedArgs {
  std::vector<std::string> positionals;
  std::map<std::string, std::string> values;  // option -> value ("" for flags)
  bool help = false;

  bool Has(const std::string& name) const { return values.count(name) != 0; }
  std::optional<std::string> Get(const std::string& name) const;
  // Every value of a repeatable option, in command-line order (Get: the last).
  std::map<std::string, std::vector<std::string>> all_values;
  std::vector<std::string> GetAll(const std::string& name) const {
    auto it = all_values.find(name);
    return it == all_values.end() ? std::vector<std::string>{} : it->second;
  }
};

// Parses argv[first..argc) against the spec. --help/-h sets `help`.
Result<ParsedArgs> ParseArgs(const CommandSpec& spec, int argc, char** argv, int first);

// The help text of one command.
std::string CommandHelp(const CommandSpec& spec);

// An error with only a message (a usage mistake: no file, line or key).
Error UsageError(std::string message);

// Parses an unsigned integer option value; the error names the option.
Result<unsigned long long> ParseUnsigned(const std::string& option, const std::string& text);

// Parses an integer option value in [lo, hi]; the error names the option and
// the range: "option --threads: expected an integer in [1, 1024], got 'x'".
Result<unsigned long long> ParseUnsignedIn(const std::string& option, const std::string& text,
                                           unsigned long long lo, unsigned long long hi);

// The default of every command's -j/--threads: the cores online (at least 1).
int AllCores();

// --threads N (an integer in [1, 1024]) or `default_threads` when absent.
Result<int> ParseThreadsOption(const ParsedArgs& args, int default_threads);

}  // namespace peeploc::app
