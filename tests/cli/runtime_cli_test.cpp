// `stoft-runtime` as a user runs it: bad input exits 2 with one line naming the field, the
// SocketCAN transport fails at start where the kernel lacks CAN sockets with one line naming
// the interface and errno, and the decoder fuzz command prints its counts.

#include <gtest/gtest.h>

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <nlohmann/json.hpp>

#include "run_stoft.h"

namespace stoft::testing {
namespace {

const std::string kConfig = std::string(STOFT_SOURCE_DIR) + "/runtime/config/pearl.yaml";

TEST(RuntimeCli, SocketCanFailsAtStartNamingTheInterfaceAndErrno) {
  const int probe = ::socket(PF_CAN, SOCK_RAW, 1);
  const int probe_errno = errno;
  if (probe >= 0) {
    ::close(probe);
    GTEST_SKIP() << "this kernel has CAN sockets";
  }
  const RunResult r = run_stoft({"--config", kConfig, "--transport", "socketcan", "--duration", "1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(r.err, "stoft-runtime: socketcan: can0: socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: errno " +
                       std::to_string(probe_errno) + " (" + std::strerror(probe_errno) + ")\n");
}

TEST(RuntimeCli, BadInputExitsTwoNamingTheField) {
  std::string yaml = read_file(kConfig);
  yaml.replace(yaml.find("  max_tilt_deg: 45"), 17, "  max_tilt_deg: 45\n  max_roll: 3");
  RunResult r = run_stoft({"--config", write_file("bad.yaml", yaml)});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(r.err,
            "stoft-runtime: config: runtime.safety.max_roll: unknown key (see `stoft config schema "
            "--command runtime`)\n");

  r = run_stoft({"--config", kConfig, "--transport", "can"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "stoft-runtime: --transport: expected udp or socketcan, got 'can'\n");

  const std::string script = write_file("script.txt", "0 stand\n1 walk fast\n");
  r = run_stoft({"--config", kConfig, "--script", script});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "stoft-runtime: --script: " + script + ":2: 'fast' is not a number\n");

  r = run_stoft({"--config", kConfig, "--duration", "nan"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err_lines(), 1);
  r = run_stoft({});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err_lines(), 1);
}

// --set KEY=VALUE over the robot's file: a good value is taken (the fuzz command runs on the
// loaded configuration), an unknown key, a wrong type and an out-of-range value exit 2 naming
// the dotted key.
TEST(RuntimeCli, SetOverridesTheFileByDottedKey) {
  RunResult r = run_stoft({"--config", kConfig, "--set", "runtime.safety.watchdog_ms=4", "--set",
                           "controller.mpc_every=5", "--fuzz-frames", "100"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_stoft({"--config", kConfig, "--set", "runtime.watchdog_ms=4"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "stoft-runtime: --set runtime.watchdog_ms: unknown key (did you mean "
            "'runtime.safety.watchdog_ms'?)\n");
  r = run_stoft({"--config", kConfig, "--set", "runtime.loop.rate_hz=fast"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "stoft-runtime: --set runtime.loop.rate_hz: expected a finite number, got 'fast'\n");
  r = run_stoft({"--config", kConfig, "--set", "runtime.loop.rate_hz=5000"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "stoft-runtime: --set runtime.loop.rate_hz: must be in [100, 4000] Hz, got 5000.0\n");
}

TEST(RuntimeCli, FuzzCommandPrintsCounts) {
  const RunResult r = run_stoft({"--config", kConfig, "--fuzz-frames", "5000", "--seed", "4"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 5000);
  EXPECT_EQ(j["violations"], 0);
  EXPECT_EQ(j["decoded_in_range"].get<long>() + j["rejected"].get<long>(), 5000);
}

}  // namespace
}  // namespace stoft::testing
