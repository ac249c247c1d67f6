// Sessions a server caches by session_id (mesh topology, parameters, prepared solvers), with
// least-recently-set eviction so a long-lived server cannot grow without bound: at most
// `capacity` sessions and at most `max_bytes` accounted bytes (the id plus what the service
// says the session holds); the newest session is always kept, alone if it is larger than the
// budget. Lookup of a missing id throws RequestError{NO_SESSION}: the one answer to "evaluate
// before setup". Ids are non-empty and at most kMaxSessionIdBytes long (BAD_ARGUMENT).
#pragma once

#include <algorithm>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "protocol/envelope.hpp"
#include "protocol/request_limits.hpp"

namespace capsim::protocol {

template <class Session>
class SessionCache {
 public:
  explicit SessionCache(size_t capacity = 16, size_t max_bytes = size_t(1) << 30)
      : capacity_(capacity), max_bytes_(max_bytes) {}

  /// Cache `s` under `id`, accounted as id.size() + `bytes`; replaces an earlier one.
  void put(const std::string& id, std::unique_ptr<Session> s, size_t bytes = 0) {
    if (id.empty()) throw RequestError(capsim::v1::Error::BAD_ARGUMENT, "session_id must not be empty");
    if (id.size() > kMaxSessionIdBytes)
      throw RequestError(capsim::v1::Error::BAD_ARGUMENT,
                         "session_id longer than " + std::to_string(kMaxSessionIdBytes) + " bytes");
    erase(id);
    sessions_[id] = {std::move(s), id.size() + bytes};
    bytes_ += id.size() + bytes;
    order_.push_back(id);
    while (order_.size() > 1 && (order_.size() > capacity_ || bytes_ > max_bytes_)) erase(order_.front());
  }

  Session& get(const std::string& id, const char* setup_name) const {
    const auto it = sessions_.find(id);
    if (it == sessions_.end())
      throw RequestError(capsim::v1::Error::NO_SESSION, "no setup for session '" + id + "': send " + setup_name +
                                                            " first (a server forgets its sessions when it restarts)");
    return *it->second.first;
  }

  size_t size() const { return sessions_.size(); }
  /// Accounted bytes of the cached sessions.
  size_t bytes() const { return bytes_; }

 private:
  void erase(const std::string id) {  // by value: callers pass order_.front()
    const auto it = sessions_.find(id);
    if (it == sessions_.end()) return;
    bytes_ -= it->second.second;
    sessions_.erase(it);
    order_.erase(std::remove(order_.begin(), order_.end(), id), order_.end());
  }

  size_t capacity_, max_bytes_;
  size_t bytes_ = 0;
  std::map<std::string, std::pair<std::unique_ptr<Session>, size_t>> sessions_;
  std::deque<std::string> order_;
};

}  // namespace capsim::protocol
