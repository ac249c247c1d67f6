// The message of the error a call throws, for tests that check what a user is told.
#pragma once

#include <functional>
#include <string>

namespace capsim::test {

/// what() of the `Error` that `f` throws; `none` when it throws nothing. Any other exception
/// propagates (and fails the test), so a wrongly typed error is never taken for the right one.
template <class Error>
std::string error_of(const std::function<void()>& f, const std::string& none = "(no error)") {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return none;
}

}  // namespace capsim::test
