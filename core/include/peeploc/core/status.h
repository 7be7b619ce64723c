// Errors for bad input, and the always-on CHECK for invariants (STYLE.md, Errors).
//
// Library code does not throw across module boundaries for bad input: it
// returns Result<T>, whose error names the file, line, column and key path, so
// the command line can print `A.yaml:14:9: radio.noise.sigma_ns: must be >= 0,
// got -3` and exit with status 2.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace peeploc {

struct Error {
  std::string file;     // may be empty
  int line = 0;         // 1-based; 0 = unknown
  int column = 0;       // 1-based; 0 = unknown
  std::string key;      // dotted key path, may be empty
  std::string message;  // what is wrong

  // "file:line:column: key: message", leaving out the parts that are unknown.
  std::string ToString() const;
};

// The one way to build an Error: what is wrong, then as much of where as is
// known (an empty key or file, a 0 line or column, is left out of ToString).
// Echo an input value in `message` through QuoteValue (core/text.h).
Error MakeError(std::string message, std::string key = "", std::string file = "", int line = 0,
                int column = 0);

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}  // NOLINT
  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<T>(v_); }
  const T& value() const& { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  const Error& error() const { return std::get<Error>(v_); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Error> v_;
};

// Result for functions with no value.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT
  static Status Ok() { return {}; }
  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

[[noreturn]] void CheckFailed(const char* file, int line, const char* condition,
                              const std::string& message);

}  // namespace peeploc

// Always-on invariant check (not for bad input: that returns an Error).
#define PEEPLOC_CHECK(cond, msg)                                \
  do {                                                          \
    if (!(cond)) ::peeploc::CheckFailed(__FILE__, __LINE__, #cond, (msg)); \
  } while (0)
