#include "peeploc/core/text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace peeploc {

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  for (int precision = 6; precision <= 17; ++precision) {
    auto result = std::to_chars(buf, buf + sizeof(buf), value, std::chars_format::general, precision);
    double back = 0.0;
    std::from_chars(buf, result.ptr, back);
    if (back == value || precision == 17) return std::string(buf, result.ptr);
  }
  return {};
}

std::string QuoteValue(std::string_view text, char quote) {
  const bool cut = text.size() > kMaxEchoedBytes;
  size_t shown = cut ? kMaxEchoedBytes - 3 : text.size();
  // Do not split a UTF-8 sequence: back up over continuation bytes (10xxxxxx).
  while (cut && shown > 0 && (static_cast<unsigned char>(text[shown]) & 0xC0) == 0x80) --shown;
  std::string out(1, quote);
  for (size_t i = 0; i < shown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (cut) out += "...";
  out += quote;
  if (cut) out += " (" + std::to_string(text.size()) + " bytes)";
  return out;
}

std::vector<std::string> SplitList(std::string_view text, char separator) {
  std::vector<std::string> out;
  while (true) {
    const size_t at = text.find(separator);
    out.emplace_back(text.substr(0, at));
    if (at == std::string_view::npos) return out;
    text.remove_prefix(at + 1);
  }
}

bool ParseBssid(std::string_view text, uint8_t out[6]) {
  if (text.size() != 17) return false;
  uint8_t octets[6];
  for (size_t i = 0; i < 6; ++i) {
    if (i > 0 && text[3 * i - 1] != ':') return false;
    const char* first = text.data() + 3 * i;
    // Exactly two hex digits (from_chars alone would take a sign or one digit).
    if (!std::isxdigit(static_cast<unsigned char>(first[0])) ||
        !std::isxdigit(static_cast<unsigned char>(first[1]))) {
      return false;
    }
    unsigned v = 0;
    std::from_chars(first, first + 2, v, 16);
    octets[i] = static_cast<uint8_t>(v);
  }
  std::copy(octets, octets + 6, out);
  return true;
}

}  // namespace peeploc
