// The bounded teardown of a server that was asked to stop (protocol/server_cli.hpp).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "protocol/server_cli.hpp"

using capsim::protocol::exit_unless_done_within;
using namespace std::chrono_literals;

TEST(ServerTeardown, AStuckTeardownEndsTheProcessWithExitCodeZero) {
  // The child blocks for ever after arming 200 ms, as a hung zmq_ctx_term would.
  EXPECT_EXIT(
      {
        exit_unless_done_within(200ms, "the test teardown");
        std::this_thread::sleep_for(60s);
      },
      ::testing::ExitedWithCode(0), "the test teardown did not finish within 200 ms; exiting without it");
}

TEST(ServerTeardown, AProcessThatEndsInTimeKeepsItsOwnExitCode) {
  EXPECT_EXIT(
      {
        exit_unless_done_within(5s, "the test teardown");
        std::exit(3);
      },
      ::testing::ExitedWithCode(3), "");
}
