// Verify that every address of an endpoint string is checked before a server binds it (the
// "tcp://SOURCE;ADDRESS" form and numeric-looking host names included), that a non-loopback
// bind needs --allow-remote with CURVE or --insecure, that Shutdown is allowed only from
// loopback or ipc peers, and that spawned servers' sockets live in a fresh 0700 folder.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "protocol/curve.hpp"
#include "protocol/endpoint.hpp"
#include "protocol/transport.hpp"

using namespace capsim::protocol;
namespace fs = std::filesystem;

TEST(Endpoint, EveryAddressOfTheEndpointMustBeLoopback) {
  EXPECT_TRUE(is_local_endpoint("tcp://127.0.0.1:5555"));
  EXPECT_TRUE(is_local_endpoint("tcp://127.1.2.3:*"));
  EXPECT_TRUE(is_local_endpoint("tcp://[::1]:5555"));
  EXPECT_TRUE(is_local_endpoint("tcp://localhost:5555"));
  EXPECT_TRUE(is_local_endpoint("tcp://127.0.0.1:0;127.0.0.1:5605"));
  EXPECT_TRUE(is_local_endpoint("ipc:///tmp/x.sock"));
  // The source-address form: libzmq binds the part after ';'.
  EXPECT_FALSE(is_local_endpoint("tcp://127.0.0.1:0;0.0.0.0:5605"));
  EXPECT_FALSE(is_local_endpoint("tcp://0.0.0.0:0;127.0.0.1:5605"));
  EXPECT_FALSE(is_local_endpoint("tcp://*:5555"));
  EXPECT_FALSE(is_local_endpoint("tcp://eth0:5555"));                  // an interface name
  EXPECT_FALSE(is_local_endpoint("tcp://127.attacker.example:5555"));  // a host name, not 127/8
  EXPECT_FALSE(is_local_endpoint("tcp://[::]:5555"));
  EXPECT_TRUE(is_loopback_host("::ffff:127.0.0.1"));
  EXPECT_FALSE(is_loopback_host("::ffff:10.0.0.1"));
  EXPECT_FALSE(is_loopback_host("10.213.4.1"));
}

TEST(Endpoint, MalformedEndpointsAreRefused) {
  EXPECT_THROW(validate_endpoint("tcp://127.0.0.1:0;;0.0.0.0:1"), std::invalid_argument);
  EXPECT_THROW(validate_endpoint("tcp://;0.0.0.0:1"), std::invalid_argument);
  EXPECT_THROW(validate_endpoint("tcp://127.0.0.1:x"), std::invalid_argument);
  EXPECT_NO_THROW(validate_endpoint("tcp://127.0.0.1:0;127.0.0.1:5605"));
}

TEST(Endpoint, SourceAddressFormNeedsAllowRemote) {
  ServerOptions o;
  o.endpoint = "tcp://127.0.0.1:0;0.0.0.0:5605";
  try {
    o.validate();
    FAIL() << "bound every interface without --allow-remote";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0.0.0.0:5605"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--allow-remote"), std::string::npos) << e.what();
  }
}

TEST(Endpoint, RemoteBindNeedsCurveOrInsecureAndConsistentFlags) {
  const KeyPair server = generate_keypair(), client = generate_keypair();
  ServerOptions o;
  o.endpoint = "tcp://0.0.0.0:5555";
  o.allow_remote = true;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.curve_secret_key = server.secret_key;
  EXPECT_THROW(o.validate(), std::invalid_argument);  // CURVE without an allow-list
  o.curve_allowed_keys = {client.public_key};
  EXPECT_NO_THROW(o.validate());
  o.insecure = true;
  EXPECT_THROW(o.validate(), std::invalid_argument);  // contradictory
  ServerOptions p;
  p.insecure = true;  // loopback, no --allow-remote
  EXPECT_THROW(p.validate(), std::invalid_argument);
  ServerOptions q;
  q.curve_allowed_keys = {client.public_key};  // allow-list without a secret key
  EXPECT_THROW(q.validate(), std::invalid_argument);
}

TEST(Endpoint, ShutdownOnlyFromLoopbackOrIpcPeers) {
  EXPECT_TRUE(shutdown_allowed_from("127.0.0.1", "tcp://0.0.0.0:5555"));
  EXPECT_TRUE(shutdown_allowed_from("::1", "tcp://[::]:5555"));
  EXPECT_FALSE(shutdown_allowed_from("10.213.4.1", "tcp://0.0.0.0:5555"));
  EXPECT_TRUE(shutdown_allowed_from("", "ipc:///run/x.sock"));
  EXPECT_FALSE(shutdown_allowed_from("", "tcp://0.0.0.0:5555"));  // a tcp peer without an address
}

TEST(Endpoint, PrivateSocketDirIsFreshOwnerOnlyAndRemoved) {
  const fs::path base = fs::temp_directory_path() / ("capsim-psd-test-" + std::to_string(::getpid()));
  fs::create_directories(base);
  const char* saved_xdg = std::getenv("XDG_RUNTIME_DIR");
  const std::string xdg = saved_xdg ? saved_xdg : "";
  ::unsetenv("XDG_RUNTIME_DIR");
  ::setenv("TMPDIR", base.c_str(), 1);
  std::string kept;
  {
    PrivateSocketDir a, b;
    EXPECT_NE(a.path(), b.path());
    EXPECT_EQ(fs::path(a.path()).parent_path(), base);
    struct stat st {};
    ASSERT_EQ(::stat(a.path().c_str(), &st), 0);
    EXPECT_TRUE(S_ISDIR(st.st_mode));
    EXPECT_EQ(st.st_mode & 0777, 0700u);
    EXPECT_EQ(st.st_uid, ::getuid());
    EXPECT_EQ(a.endpoint("capsim-fluid"), "ipc://" + a.path() + "/capsim-fluid.sock");
    EXPECT_THROW(a.endpoint("../x"), std::invalid_argument);
    std::ofstream(a.path() + "/capsim-fluid.sock") << "left by a killed server";
    kept = a.path();
  }
  EXPECT_FALSE(fs::exists(kept));
  if (saved_xdg) ::setenv("XDG_RUNTIME_DIR", xdg.c_str(), 1);
  ::unsetenv("TMPDIR");
  fs::remove_all(base);
}
