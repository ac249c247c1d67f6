// CURVE security of remote links (ZeroMQ's CurveZMQ: Curve25519 keys, every frame encrypted and
// authenticated): key pairs, key files, and the ZAP handler (ZeroMQ RFC 27) through which a
// server admits only the client public keys it lists. Keys are Z85 text, 40 characters for 32
// bytes. The ZAP handler itself is the transport's (protocol/zmq_transport.hpp).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace capsim::protocol {

struct KeyPair {
  std::string public_key;  ///< Z85, 40 characters
  std::string secret_key;  ///< Z85, 40 characters
};

/// True when the libzmq in use was built with CURVE (zmq_has("curve")).
bool curve_available();
/// A fresh key pair (zmq_curve_keypair). Throws std::runtime_error without CURVE.
KeyPair generate_keypair();
/// The public key belonging to a Z85 secret key (zmq_curve_public).
std::string public_key_of(const std::string& secret_key);
/// True for 40 characters that decode as Z85 to 32 bytes.
bool is_z85_key(const std::string& key);
/// Write PREFIX.public (0644) and PREFIX.secret (0600), one Z85 line each. Refuses (throws
/// std::runtime_error) when either exists: a key pair is never overwritten.
void write_keypair(const std::string& prefix, const KeyPair& keys);
/// The key in `path` (first non-blank line, surrounding blanks ignored). For `secret` files the
/// mode must not let group or others read it (as ssh does for private keys). Throws
/// std::invalid_argument naming the file.
std::string read_key_file(const std::string& path, bool secret);
/// One Z85 public key per line; blank lines and lines starting with '#' are skipped. Throws
/// std::invalid_argument naming the file and line, or when the file lists no key at all.
std::vector<std::string> read_allowed_keys(const std::string& path);

/// Told of every handshake the server's ZAP handler (protocol/zmq_transport.hpp) refuses.
using RefusalNotify = std::function<void(const std::string&)>;

}  // namespace capsim::protocol
