// `sextant view` refuses bad input with exit 2 and a message naming what is wrong, before it
// serves anything: a port in use, a directory that is not a run, a file that is not a
// recording, a recording cut short, no source at all. (What it serves is tested by the
// Foxglove client and headless Chromium: web/test, ctest label view.)
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "support/cli.h"

namespace sextant {
namespace {

using namespace ::sextant::testing;

#ifdef SEXTANT_HAVE_VIEW_TESTS
const fs::path kScenario = fs::path(SEXTANT_SOURCE_DIR) / "deploy/scenarios/fig04a_two_agents_2d.yaml";

/// A recorded run of the smallest gallery scenario.
fs::path recorded_run(const fs::path& dir) {
  const fs::path out = dir / "run";
  const CliRun run = sextant("sim " + kScenario.string() + " --out " + out.string() + " --quiet --no-plot", dir);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::exists(out / "run.mcap"));
  return out;
}

TEST(ViewCli, APortInUseExits2NamingIt) {
  const fs::path dir = test_dir();
  const fs::path run_dir = recorded_run(dir);
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(listener, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(::listen(listener, 1), 0);
  socklen_t length = sizeof address;
  ASSERT_EQ(::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length), 0);
  const int port = ntohs(address.sin_port);
  const CliRun run = sextant("view " + run_dir.string() + " --port " + std::to_string(port), dir);
  ::close(listener);
  EXPECT_EQ(run.exit_code, 2) << run.out << run.err;
  EXPECT_NE(run.err.find("127.0.0.1:" + std::to_string(port)), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("in use"), std::string::npos) << run.err;
}

TEST(ViewCli, ADirectoryThatIsNotARunExits2) {
  const fs::path dir = test_dir();
  fs::create_directories(dir / "empty");
  const CliRun run = sextant("view " + (dir / "empty").string() + " --port 0", dir);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("not a run directory"), std::string::npos) << run.err;
  const CliRun missing = sextant("view " + (dir / "nowhere").string() + " --port 0", dir);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no such file"), std::string::npos) << missing.err;
}

TEST(ViewCli, AFileThatIsNotARecordingExits2) {
  const fs::path dir = test_dir();
  write(dir / "run.mcap", "this is not an MCAP file at all, just text\n");
  const CliRun run = sextant("view " + (dir / "run.mcap").string() + " --port 0", dir);
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.err.find((dir / "run.mcap").string()), std::string::npos) << run.err;
}

TEST(ViewCli, ATruncatedRecordingExits2UnlessAllowed) {
  const fs::path dir = test_dir();
  const fs::path run_dir = recorded_run(dir);
  const std::string bytes = slurp(run_dir / "run.mcap");
  ASSERT_GT(bytes.size(), 1000u);
  fs::create_directories(dir / "cut");
  write(dir / "cut" / "run.mcap", bytes.substr(0, bytes.size() * 2 / 3));
  const CliRun run = sextant("view " + (dir / "cut").string() + " --port 0", dir);
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.err.find("cut short"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("--allow-truncated"), std::string::npos) << run.err;
}

TEST(ViewCli, NoSourceOrTwoSourcesExit2) {
  const fs::path dir = test_dir();
  const CliRun none = sextant("view --port 0", dir);
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("give a run directory"), std::string::npos) << none.err;
#ifdef SEXTANT_HAVE_DDS
  const CliRun both = sextant("view " + dir.string() + " --domain 3 --port 0", dir);
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("one of the two"), std::string::npos) << both.err;
#endif
  const CliRun bind = sextant("view " + dir.string() + " --bind not-an-address --port 0", dir);
  EXPECT_EQ(bind.exit_code, 2);
}
#endif

}  // namespace
}  // namespace sextant
