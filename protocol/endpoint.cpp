#include "protocol/endpoint.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <stdexcept>

namespace capsim::protocol {

void validate_endpoint(const std::string& ep) {
  auto starts = [&](const char* p) { return ep.rfind(p, 0) == 0; };
  if (starts("ipc://")) {
    if (ep.size() <= 6) throw std::invalid_argument("endpoint '" + ep + "': empty ipc path");
    return;
  }
  if (starts("inproc://")) return;
  if (starts("tcp://")) {
    const std::string rest = ep.substr(6);
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 >= rest.size())
      throw std::invalid_argument("endpoint '" + ep + "': expected tcp://HOST:PORT");
    const std::string port = rest.substr(colon + 1);
    if (port != "*" && port.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument("endpoint '" + ep + "': port '" + port + "' is not a number or *");
    return;
  }
  throw std::invalid_argument("endpoint '" + ep + "': expected tcp://HOST:PORT, ipc://PATH or inproc://NAME");
}

bool is_local_endpoint(const std::string& ep) {
  if (ep.rfind("ipc://", 0) == 0 || ep.rfind("inproc://", 0) == 0) return true;
  if (ep.rfind("tcp://", 0) != 0) return false;
  const std::string rest = ep.substr(6);
  const std::string host = rest.substr(0, rest.rfind(':'));
  return host.rfind("127.", 0) == 0 || host == "localhost" || host == "[::1]" || host == "::1";
}

std::string private_ipc_endpoint(const std::string& tag) {
  static std::atomic<int> counter{0};
  const char* dir = std::getenv("XDG_RUNTIME_DIR");
  std::string base = (dir && *dir) ? dir : "/tmp";
  return "ipc://" + base + "/capsim-" + std::to_string(::getpid()) + "-" + tag + "-" +
         std::to_string(counter++) + ".sock";
}

}  // namespace capsim::protocol
