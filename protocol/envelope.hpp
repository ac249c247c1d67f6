// Envelope helpers and the typed request error of the capsim.v1 protocol (capsim.proto).
// The one convention that causes bugs: a reply always echoes the request's session_id and
// request_id, Error replies included.
#pragma once

#include <stdexcept>
#include <string>

#include "capsim.pb.h"

namespace capsim::protocol {

inline constexpr unsigned kProtocolVersion = 1;
using Envelope = capsim::v1::Envelope;
using ErrorCode = capsim::v1::Error::Code;

/// Thrown by validation and services; the server loop turns it into an Error reply.
class RequestError : public std::runtime_error {
 public:
  RequestError(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

/// An envelope carrying the request's ids and the current protocol version, with no body.
Envelope reply_to(const Envelope& request);
/// Error reply to `request`.
Envelope error_reply(const Envelope& request, ErrorCode code, const std::string& message);
/// A request envelope with a body still to be set.
Envelope make_request(const std::string& session_id, uint64_t request_id);
/// Name of the body case ("ping", "fluid_setup", …), for logs and error messages.
std::string body_name(const Envelope& e);
/// Human-readable name of an error code ("BAD_ARGUMENT").
std::string code_name(ErrorCode code);

}  // namespace capsim::protocol
