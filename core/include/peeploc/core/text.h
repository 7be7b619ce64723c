// Text helpers shared by every module's messages and files: the one number
// formatter, the one way an input value is echoed in an error, and the one
// BSSID parser.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace peeploc {

// The shortest decimal that reads back as exactly `value` (std::to_chars,
// 6 to 17 significant digits): "0.1", "1e-07", "2.5"; "nan", "inf", "-inf".
std::string FormatNumber(double value);

// Longest input value an error message echoes whole (in bytes).
inline constexpr size_t kMaxEchoedBytes = 80;

// `text` as an error message shows it: in `quote` characters, control bytes
// (NUL, CR, ESC, ...) written as \xNN, and, when longer than kMaxEchoedBytes,
// cut to its first bytes (not inside a UTF-8 sequence) plus "..." and its
// length: "\"aaaa...\" (2097152 bytes)". A 2 MB scalar must not come back
// whole on stderr.
std::string QuoteValue(std::string_view text, char quote = '"');

// `text` cut at every `separator`: "a,,b" is {"a", "", "b"}, "" is {""}. No
// trimming, no quoting (the interchange CSV parses RFC 4180 itself).
std::vector<std::string> SplitList(std::string_view text, char separator = ',');

// "aa:bb:cc:dd:ee:ff" (exactly six two-digit hex octets, either case, colon
// separated) into out; false, with out untouched, when malformed.
bool ParseBssid(std::string_view text, uint8_t out[6]);

}  // namespace peeploc
