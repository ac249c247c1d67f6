// Test helper: the Error code a call throws as protocol::RequestError (or −1 if it throws none),
// and the same with the error's message.
#pragma once

#include <string>
#include <utility>

#include "protocol/envelope.hpp"

namespace capsim::testing_support {

template <class F>
std::pair<capsim::v1::Error::Code, std::string> error_of(F&& f) {
  try {
    f();
  } catch (const protocol::RequestError& e) {
    return {e.code(), e.what()};
  }
  return {static_cast<capsim::v1::Error::Code>(-1), ""};
}

template <class F>
capsim::v1::Error::Code code_of(F&& f) {
  return error_of(std::forward<F>(f)).first;
}

}  // namespace capsim::testing_support
