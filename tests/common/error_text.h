// What a failed Result or Status says, for exact-message assertions.
#pragma once

#include <string>

namespace peeploc::testing {

// Error::ToString() of what `result` carries; "ok" when it succeeded, so that
// EXPECT_EQ(ErrorText(r), "the message") fails then too.
template <typename ResultT>
std::string ErrorText(const ResultT& result) {
  return result.ok() ? std::string("ok") : result.error().ToString();
}

}  // namespace peeploc::testing
