// A tiny JSON writer (RFC 8259) with no external dependency.
//
// The results JSON (docs/results-schema.md) is read by scripts, CI gates and
// people, so it must be exact and reproducible: numbers are printed as the
// shortest decimal that reads back to the same double (std::to_chars), so
// identical results give identical bytes; non-finite numbers (a statistic of no
// errors, a CI of one seed) become null; strings are escaped per RFC 8259
// (quote, backslash, and every control character below U+0020; the short forms
// \b \f \n \r \t where they exist, \u00XX otherwise). Bytes >= 0x80 pass through
// unchanged: the writer assumes UTF-8 input, as all our names are.
//
// Usage:
//   JsonWriter w;                   // indent 2; JsonWriter(0) for one line
//   w.BeginObject().Key("a").Number(1.5).Key("b").BeginArray().Int(1).EndArray();
//   w.EndObject();
//   std::string text = w.str();     // {\n  "a": 1.5,\n  "b": [1]\n}
//
// Objects are laid out one member per line; arrays stay on one line (ours hold
// seeds and per-seed numbers). Misuse (a value where a key is due, unbalanced
// End*) is a programming error and trips PEEPLOC_CHECK.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace peeploc::analysis {

// `text` as a quoted, escaped JSON string.
std::string JsonQuote(std::string_view text);

// `value` as a JSON number: shortest round-trip decimal, "null" if not finite.
std::string JsonNumber(double value);

class JsonWriter {
 public:
  explicit JsonWriter(int indent = 2) : indent_(indent) {}

  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(std::string_view key);
  JsonWriter& String(std::string_view value);
  JsonWriter& Number(double value);  // null when not finite
  JsonWriter& Int(int64_t value);
  JsonWriter& UInt(uint64_t value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();

  // The document; complete once every Begin* has its End*.
  const std::string& str() const { return out_; }
  bool complete() const { return stack_.empty() && has_root_; }

 private:
  enum class Frame : uint8_t { kObject, kArray };
  struct Level {
    Frame frame;
    bool empty = true;
    bool key_pending = false;  // objects: a Key() was written, value due
  };
  void BeforeValue();
  void Newline(size_t depth);
  // Begin*: the value's opening bracket and a new level of `frame`.
  void Open(Frame frame, char bracket);

  int indent_;
  std::string out_;
  std::vector<Level> stack_;
  bool has_root_ = false;
};

}  // namespace peeploc::analysis
