// `sextant run` (the world and one process per agent over DDS, loopback) as the CLI shows it:
// the world's progress as JSON lines (`--json`, passed on to sextant-world) and `--quiet`; the
// options `campaign --distributed` passes on to it. Each test on its own DDS domain (55, 56;
// the integration tests have 39-72, the benchmarks 70) so that they run beside the others.
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "cli/svg.h"
#include "support/cli.h"

namespace sextant {
namespace {

using namespace ::sextant::testing;

constexpr int kDomain = 55;
constexpr int kCampaignDomain = 56;

/// Fig. 4(a) for one simulated second: 100 lockstep steps.
fs::path short_two_agents(const fs::path& dir) {
  const fs::path path = dir / "two_agents.yaml";
  const fs::path gallery =
      fs::path(SEXTANT_SOURCE_DIR) / "deploy/scenarios/fig04a_two_agents_2d.yaml";
  write(path, std::regex_replace(slurp(gallery), std::regex("duration: 15\\.0"), "duration: 1.0"));
  return path;
}

// Whether this sextant has the DDS runtime (`run` is a sub-command) is what the build says
// (SEXTANT_HAVE_DDS), never what `run` does: a broken `run` fails these tests.
#ifdef SEXTANT_HAVE_DDS
constexpr bool kHaveDds = true;
#else
constexpr bool kHaveDds = false;
#endif

TEST(RunCli, JsonProgressOfTheWorldAndQuiet) {
  if (!kHaveDds) GTEST_SKIP() << "built without the DDS runtime";
  const fs::path dir = test_dir();
  const fs::path scenario = short_two_agents(dir);
  const std::string common =
      "run " + scenario.string() + " --domain " + std::to_string(kDomain) + " --no-plot";

  const CliRun json = sextant(common + " --out " + (dir / "json").string() + " --json", dir);
  ASSERT_EQ(json.exit_code, 0) << json.out << json.err;
  EXPECT_EQ(json.out.find("step "), std::string::npos) << json.out;  // no text progress
  std::vector<nlohmann::json> progress;
  for (const std::string& line : lines_of(json.err)) {
    ASSERT_NO_THROW(progress.push_back(nlohmann::json::parse(line))) << line;
  }
  ASSERT_EQ(progress.size(), 10u) << json.err;
  long previous = 0;
  for (const nlohmann::json& p : progress) {
    EXPECT_EQ(p["steps"], 100);
    EXPECT_GT(p["step"].get<long>(), previous);
    EXPECT_GE(p["remaining_s"].get<double>(), 0.0);
    EXPECT_TRUE(p.contains("bearing_error") && p.contains("sync_error") && p.contains("t"));
    previous = p["step"].get<long>();
  }
  EXPECT_EQ(progress.back()["step"], 100);
  EXPECT_EQ(progress.back()["remaining_s"].get<double>(), 0.0);
  const nlohmann::json summary = read_json(dir / "json/summary.json");
  EXPECT_EQ(progress.back()["bearing_error"], summary["final_bearing_error"]);

  const CliRun quiet = sextant(common + " --out " + (dir / "quiet").string() + " --quiet", dir);
  ASSERT_EQ(quiet.exit_code, 0) << quiet.out << quiet.err;
  const std::vector<std::string> lines = lines_of(quiet.out);
  ASSERT_EQ(lines.size(), 1u) << quiet.out;
  EXPECT_NE(lines[0].find("outputs in " + (dir / "quiet").string()), std::string::npos);
  fs::remove_all(dir);
}

TEST(RunCli, DistributedCampaignOfAFlexibleTargetRunsWithAllowFlexible) {
  if (!kHaveDds) GTEST_SKIP() << "built without the DDS runtime";
  const fs::path dir = test_dir();
  // Fig. 2's trapezoid is not infinitesimally bearing rigid: `run` refuses it (exit 2) unless
  // --allow-flexible, which the campaign must pass on to every variant's run.
  const fs::path scenario = dir / "flexible.yaml";
  write(scenario, "name: flexible\nformation: " + std::string(SEXTANT_SOURCE_DIR) +
                      "/deploy/formations/fig2_trapezoid.yaml\n"
                      "integration:\n  dt: 0.01\n  duration: 0.05\n");
  const CliRun run =
      sextant("campaign " + scenario.string() + " --vary control.gain=1 --out " +
                  (dir / "campaign").string() + " --distributed --domain " +
                  std::to_string(kCampaignDomain) + " --allow-flexible --no-plot --quiet",
              dir);
  const nlohmann::json table = read_json(dir / "campaign/campaign.json");
  ASSERT_EQ(table["variants"].size(), 1u) << run.out << run.err;
  EXPECT_EQ(table["variants"][0]["exit_code"], 0) << run.out << run.err;
  EXPECT_TRUE(fs::exists(dir / "campaign/runs/000/summary.json"));
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sextant
