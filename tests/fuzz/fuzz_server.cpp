#include "tests/fuzz/fuzz_server.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "tests/fuzz/fuzz_frames.hpp"

namespace capsim::fuzz {
namespace {
using google::protobuf::FieldDescriptor;
using protocol::Envelope;

[[noreturn]] void broken(size_t frame, const std::string& why) {
  std::fprintf(stderr, "fuzz_server: reply to frame %zu: %s\n", frame, why.c_str());
  std::abort();
}

std::string non_finite_in_field(const google::protobuf::Message& m, const FieldDescriptor* f) {
  const auto* r = m.GetReflection();
  if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
    if (!f->is_repeated()) return find_non_finite(r->GetMessage(m, f));
    for (int i = 0; i < r->FieldSize(m, f); ++i)
      if (auto s = find_non_finite(r->GetRepeatedMessage(m, f, i)); !s.empty()) return s;
    return "";
  }
  if (f->cpp_type() != FieldDescriptor::CPPTYPE_DOUBLE) return "";
  if (!f->is_repeated()) return std::isfinite(r->GetDouble(m, f)) ? "" : f->full_name();
  for (int i = 0; i < r->FieldSize(m, f); ++i)
    if (!std::isfinite(r->GetRepeatedDouble(m, f, i))) return f->full_name() + "[" + std::to_string(i) + "]";
  return "";
}

void check_reply(size_t frame, std::string_view request_bytes, const Envelope& reply) {
  std::string bytes;
  if (!reply.SerializeToString(&bytes)) broken(frame, "does not serialise");
  Envelope back;
  if (!back.ParseFromString(bytes)) broken(frame, "does not parse back");
  if (reply.protocol_version() != protocol::kProtocolVersion) broken(frame, "wrong protocol_version");
  if (reply.body_case() == Envelope::BODY_NOT_SET) broken(frame, "has no body");
  if (reply.has_error() && reply.error().code() == capsim::v1::Error::INTERNAL)
    broken(frame, "Error{INTERNAL}: " + reply.error().message());
  if (auto where = find_non_finite(reply); !where.empty()) broken(frame, "non-finite value in " + where);
  Envelope request;
  if (!request_bytes.empty() && request.ParseFromArray(request_bytes.data(), static_cast<int>(request_bytes.size())) &&
      (reply.request_id() != request.request_id() || reply.session_id() != request.session_id()))
    broken(frame, "does not echo the request's ids");
}
}  // namespace

std::string find_non_finite(const google::protobuf::Message& message) {
  const auto* d = message.GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i)
    if (auto s = non_finite_in_field(message, d->field(i)); !s.empty()) return s;
  return "";
}

int fuzz_server(const uint8_t* data, size_t size, const protocol::Handler& handler, const std::string& name,
                const std::vector<std::string>& capabilities) {
  protocol::ServerOptions options;
  options.name = name;
  options.max_message_bytes = 1 << 20;
  const auto frames = split_frames(data, size);
  for (size_t i = 0; i < frames.size(); ++i) {
    bool shutdown = false;
    const Envelope reply = protocol::answer_frame_views({frames[i]}, handler, options, capabilities, &shutdown);
    check_reply(i, frames[i], reply);
    if (shutdown) break;
  }
  return 0;
}

}  // namespace capsim::fuzz
