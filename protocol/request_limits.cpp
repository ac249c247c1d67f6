// Request bounds (see request_limits.hpp).
#include "protocol/request_limits.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/reflection.h>

#include <cmath>
#include <sstream>

#include "geometry/orientation.hpp"

namespace capsim::protocol {
namespace {
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using E = capsim::v1::Error;

void check_enum(const FieldDescriptor& f, int value, const std::string& name) {
  if (f.enum_type()->FindValueByNumber(value)) return;
  std::string known;
  for (int i = 0; i < f.enum_type()->value_count(); ++i)
    known += (i ? ", " : "") + std::string(f.enum_type()->value(i)->name());
  throw RequestError(E::BAD_ARGUMENT, name + ": unknown value " + std::to_string(value) + " (known: " + known + ")");
}

void check_double(double v, const std::string& name) {
  if (std::isfinite(v)) return;
  std::ostringstream m;
  m << "the reply would carry a non-finite value " << v << " in " << name;
  throw RequestError(E::NUMERICAL_FAILURE, m.str());
}
}  // namespace

void require_session_id(const Envelope& request) {
  if (request.session_id().size() > kMaxSessionIdBytes)
    throw RequestError(E::BAD_ARGUMENT, "session_id of " + std::to_string(request.session_id().size()) +
                                            " bytes is longer than the limit of " +
                                            std::to_string(kMaxSessionIdBytes) + " bytes");
}

void require_known_enums(const Message& m, const std::string& path) {
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor& f = *d->field(i);
    const std::string name = path + "." + std::string(f.name());
    if (f.cpp_type() == FieldDescriptor::CPPTYPE_ENUM) {
      if (!f.is_repeated()) check_enum(f, r->GetEnumValue(m, &f), name);
      else
        for (int k = 0; k < r->FieldSize(m, &f); ++k)
          check_enum(f, r->GetRepeatedEnumValue(m, &f, k), name + "[" + std::to_string(k) + "]");
    } else if (f.cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      if (!f.is_repeated()) {
        if (r->HasField(m, &f)) require_known_enums(r->GetMessage(m, &f), name);
      } else {
        for (int k = 0; k < r->FieldSize(m, &f); ++k)
          require_known_enums(r->GetRepeatedMessage(m, &f, k), name + "[" + std::to_string(k) + "]");
      }
    }
  }
}

void require_solver_limits(double tolerance, uint32_t max_iterations, const std::string& what) {
  if (tolerance != 0.0 && !(tolerance >= kMinSolverTolerance && std::isfinite(tolerance))) {
    std::ostringstream m;
    m << what << ".tolerance = " << tolerance << ": must be 0 (the server default) or in ["
      << kMinSolverTolerance << ", 1)";
    throw RequestError(E::BAD_ARGUMENT, m.str());
  }
  if (max_iterations > kMaxSolverIterations)
    throw RequestError(E::BAD_ARGUMENT, what + ".max_iterations = " + std::to_string(max_iterations) +
                                            ": must be 0 (the server default) or at most " +
                                            std::to_string(kMaxSolverIterations));
}

namespace {
void require_finite_fields(const Message& m, const std::string& path) {
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor& f = *d->field(i);
    const std::string name = (path.empty() ? "" : path + ".") + std::string(f.name());
    if (f.cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
      if (!f.is_repeated()) {
        check_double(r->GetDouble(m, &f), name);
        continue;
      }
      const auto values = r->GetRepeatedFieldRef<double>(m, &f);
      for (int k = 0; k < values.size(); ++k) check_double(values.Get(k), name + "[" + std::to_string(k) + "]");
    } else if (f.cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      if (!f.is_repeated()) {
        if (r->HasField(m, &f)) require_finite_fields(r->GetMessage(m, &f), name);
      } else {
        for (int k = 0; k < r->FieldSize(m, &f); ++k)
          require_finite_fields(r->GetRepeatedMessage(m, &f, k), name + "[" + std::to_string(k) + "]");
      }
    }
  }
}
}  // namespace

void require_finite_reply(const Message& reply) { require_finite_fields(reply, ""); }

void require_unfolded(const geo::Points& X, const geo::Points& X0, const geo::Triangles& T,
                      const std::vector<std::array<int, 3>>& neighbours, const std::string& what) {
  const geo::FoldCheck c = geo::find_folded_element(X, X0, T, neighbours);
  if (!c.ok) throw RequestError(E::NUMERICAL_FAILURE, what + ": " + c.message);
}

}  // namespace capsim::protocol
