#include "peeploc/app/options.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <sstream>
#include <utility>

namespace peeploc::app {

std::optional<std::string> ParsedArgs::Get(const std::string& name) const {
  auto it = values.find(name);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

namespace {
const OptionSpec* FindLong(const CommandSpec& spec, const std::string& name) {
  for (const auto& o : spec.options)
    if (o.name == name) return &o;
  return nullptr;
}
const OptionSpec* FindShort(const CommandSpec& spec, char c) {
  for (const auto& o : spec.options)
    if (o.short_name != 0 && o.short_name == c) return &o;
  return nullptr;
}
Error UsageError(const CommandSpec& spec, const std::string& message) {
  Error e;
  e.message = message + " (see `peeploc " + spec.name + " --help`)";
  return e;
}
}  // namespace

Result<ParsedArgs> ParseArgs(const CommandSpec& spec, int argc, char** argv, int first) {
  ParsedArgs out;
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      out.help = true;
      continue;
    }
    const OptionSpec* option = nullptr;
    std::string value;
    bool has_inline_value = false;
    if (arg.rfind("--", 0) == 0 && arg.size() > 2) {
      std::string name = arg.substr(2);
      const auto eq = name.find('=');
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_inline_value = true;
      }
      option = FindLong(spec, name);
      if (option == nullptr) return UsageError(spec, "unknown option --" + name);
    } else if (arg.size() == 2 && arg[0] == '-' && arg[1] != '-') {
      option = FindShort(spec, arg[1]);
      if (option == nullptr) return UsageError(spec, "unknown option " + arg);
    } else if (arg.size() > 2 && arg[0] == '-' && arg[1] != '-' &&
               FindShort(spec, arg[1]) != nullptr) {
      // A short option with its value attached, as getopt takes it: -j2 is
      // -j 2 and -ofile is -o file, in every command alike.
      option = FindShort(spec, arg[1]);
      if (option->value_name.empty())
        return UsageError(spec, "option -" + std::string(1, arg[1]) + " takes no value (got '" + arg + "')");
      value = arg.substr(2);
      has_inline_value = true;
    } else {
      out.positionals.push_back(arg);
      continue;
    }
    if (option->value_name.empty()) {
      if (has_inline_value) return UsageError(spec, "option --" + option->name + " takes no value");
      out.values[option->name] = "";
    } else {
      if (!has_inline_value) {
        if (i + 1 >= argc) return UsageError(spec, "option --" + option->name + " needs a value " + option->value_name);
        value = argv[++i];
      }
      out.values[option->name] = value;
      out.all_values[option->name].push_back(value);
    }
  }
  if (out.help) return out;
  if (out.positionals.size() < spec.positionals.size()) {
    return UsageError(spec, "missing " + spec.positionals[out.positionals.size()]);
  }
  const size_t max_positionals = spec.positionals.size() + spec.optional_positionals.size();
  if (out.positionals.size() > max_positionals) {
    return UsageError(spec, "unexpected argument '" + out.positionals[max_positionals] + "'");
  }
  return out;
}

std::string CommandHelp(const CommandSpec& spec) {
  std::ostringstream s;
  s << "usage: peeploc " << spec.name << " " << spec.usage << "\n\n" << spec.description << "\n";
  // Every option, --help last, with its help text in one column (26): an
  // option too long for it gets its help on the next line.
  std::vector<OptionSpec> options = spec.options;
  options.push_back({"help", 'h', "", "show this help"});
  s << "\noptions:\n";
  for (const auto& o : options) {
    std::string left = "  ";
    if (o.short_name) left += std::string("-") + o.short_name + ", ";
    left += "--" + o.name;
    if (!o.value_name.empty()) left += " " + o.value_name;
    s << left;
    if (left.size() < 26) s << std::string(26 - left.size(), ' ');
    else s << "\n" << std::string(26, ' ');
    s << o.help << "\n";
  }
  return s.str();
}

Result<unsigned long long> ParseUnsigned(const std::string& option, const std::string& text) {
  unsigned long long v = 0;
  const auto* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || text.empty()) {
    Error e;
    e.message = "option --" + option + ": expected a non-negative integer, got '" + text + "'";
    return e;
  }
  return v;
}

Error UsageError(std::string message) {
  Error e;
  e.message = std::move(message);
  return e;
}

Result<unsigned long long> ParseUnsignedIn(const std::string& option, const std::string& text,
                                           unsigned long long lo, unsigned long long hi) {
  auto v = ParseUnsigned(option, text);
  if (v.ok() && v.value() >= lo && v.value() <= hi) return v;
  return UsageError("option --" + option + ": expected an integer in [" + std::to_string(lo) +
                    ", " + std::to_string(hi) + "], got '" + text + "'");
}

Result<int> ParseThreadsOption(const ParsedArgs& args, int default_threads) {
  const auto text = args.Get("threads");
  if (!text) return default_threads;
  auto v = ParseUnsignedIn("threads", *text, 1, 1024);
  if (!v.ok()) return v.error();
  return static_cast<int>(v.value());
}

int AllCores() { return static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN))); }

}  // namespace peeploc::app
