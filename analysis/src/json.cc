// Tiny JSON writer (see json.h).
#include "peeploc/analysis/json.h"

#include <charconv>
#include <cmath>
#include <system_error>

#include "peeploc/core/status.h"

namespace peeploc::analysis {

std::string JsonQuote(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size() + 2);
  out.push_back('"');
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          out += "\\u00";
          out.push_back(kHex[c >> 4]);
          out.push_back(kHex[c & 0xF]);
        } else {
          out.push_back(ch);
        }
    }
  }
  out.push_back('"');
  return out;
}

namespace {

// An integer in decimal, as JSON writes it.
template <typename Integer>
void AppendDecimal(Integer value, std::string* out) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  PEEPLOC_CHECK(ec == std::errc(), "to_chars failed");
  out->append(buf, end);
}

}  // namespace

std::string JsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  PEEPLOC_CHECK(ec == std::errc(), "to_chars failed");
  return std::string(buf, end);
}

void JsonWriter::Newline(size_t depth) {
  if (indent_ <= 0) return;
  out_.push_back('\n');
  out_.append(depth * static_cast<size_t>(indent_), ' ');
}

void JsonWriter::BeforeValue() {
  if (stack_.empty()) {
    PEEPLOC_CHECK(!has_root_, "JSON: a second root value");
    has_root_ = true;
    return;
  }
  Level& top = stack_.back();
  if (top.frame == Frame::kObject) {
    PEEPLOC_CHECK(top.key_pending, "JSON: value in an object without a key");
    top.key_pending = false;
    return;
  }
  if (!top.empty) out_ += indent_ > 0 ? ", " : ",";
  top.empty = false;
}

JsonWriter& JsonWriter::Key(std::string_view key) {
  PEEPLOC_CHECK(!stack_.empty() && stack_.back().frame == Frame::kObject,
                "JSON: key outside an object");
  Level& top = stack_.back();
  PEEPLOC_CHECK(!top.key_pending, "JSON: two keys in a row");
  if (!top.empty) out_.push_back(',');
  top.empty = false;
  top.key_pending = true;
  Newline(stack_.size());
  out_ += JsonQuote(key);
  out_ += indent_ > 0 ? ": " : ":";
  return *this;
}

void JsonWriter::Open(Frame frame, char bracket) {
  BeforeValue();
  out_.push_back(bracket);
  stack_.push_back({frame});
}

JsonWriter& JsonWriter::BeginObject() {
  Open(Frame::kObject, '{');
  return *this;
}

JsonWriter& JsonWriter::EndObject() {
  PEEPLOC_CHECK(!stack_.empty() && stack_.back().frame == Frame::kObject,
                "JSON: EndObject without BeginObject");
  PEEPLOC_CHECK(!stack_.back().key_pending, "JSON: key without a value");
  const bool empty = stack_.back().empty;
  stack_.pop_back();
  if (!empty) Newline(stack_.size());
  out_.push_back('}');
  return *this;
}

JsonWriter& JsonWriter::BeginArray() {
  Open(Frame::kArray, '[');
  return *this;
}

JsonWriter& JsonWriter::EndArray() {
  PEEPLOC_CHECK(!stack_.empty() && stack_.back().frame == Frame::kArray,
                "JSON: EndArray without BeginArray");
  stack_.pop_back();
  out_.push_back(']');
  return *this;
}

JsonWriter& JsonWriter::String(std::string_view value) {
  BeforeValue();
  out_ += JsonQuote(value);
  return *this;
}

JsonWriter& JsonWriter::Number(double value) {
  BeforeValue();
  out_ += JsonNumber(value);
  return *this;
}

JsonWriter& JsonWriter::Int(int64_t value) {
  BeforeValue();
  AppendDecimal(value, &out_);
  return *this;
}

JsonWriter& JsonWriter::UInt(uint64_t value) {
  BeforeValue();
  AppendDecimal(value, &out_);
  return *this;
}

JsonWriter& JsonWriter::Bool(bool value) {
  BeforeValue();
  out_ += value ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::Null() {
  BeforeValue();
  out_ += "null";
  return *this;
}

}  // namespace peeploc::analysis
