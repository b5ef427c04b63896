// `sextant plot` and `sextant bench`: they work on real outputs (a run's and a campaign's
// directory, PNG and SVG) and programs, and bad input exits 2 with a message.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli/svg.h"
#include "support/cli.h"

namespace sextant {
namespace {

using namespace ::sextant::testing;

TEST(ToolsCli, PlotRedrawsThePictureOfARun) {
  const fs::path dir = test_dir();
  const fs::path scenario = fs::path(SEXTANT_SOURCE_DIR) / "deploy/scenarios/fig04a_two_agents_2d.yaml";
  ASSERT_EQ(sextant("sim " + scenario.string() + " --out " + (dir / "run").string() +
                        " --no-plot --quiet",
                    dir)
                .exit_code,
            0);
  ASSERT_FALSE(fs::exists(dir / "run/run.png"));
  const CliRun plot = sextant("plot " + (dir / "run").string(), dir);
  EXPECT_EQ(plot.exit_code, 0) << plot.err;
  // A PNG (its signature and header chunk) of the figure plot_run.py draws: 13 x 4.8 inches
  // at 110 dpi.
  const std::string png = slurp(dir / "run/run.png");
  ASSERT_GE(png.size(), 24u) << "no PNG header";
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  auto big_endian = [&](size_t at) {
    std::uint32_t value = 0;
    for (size_t k = 0; k < 4; ++k) value = value << 8 | static_cast<unsigned char>(png[at + k]);
    return value;
  };
  EXPECT_EQ(big_endian(16), 1430u);  // width
  EXPECT_EQ(big_endian(20), 528u);   // height
  // What it shows, read from the same picture drawn as SVG: the run's two trajectories, its
  // sensing graph initially (dashed) and finally, both formations, the bearing error over
  // time, the scenario's name and whether it converged.
  const CliRun svg = sextant("plot " + (dir / "run").string() + " --format svg", dir);
  ASSERT_EQ(svg.exit_code, 0) << svg.err;
  const nlohmann::json facts = svg_facts(dir / "run/run.svg");
  ASSERT_FALSE(facts.is_null());
  EXPECT_EQ(ids_starting(facts, "trajectory-"),
            (std::vector<std::string>{"trajectory-0", "trajectory-1"}));
  for (const char* id :
       {"initial-edge-0", "final-edge-0", "initial-agents", "final-agents", "bearing-error"}) {
    EXPECT_TRUE(facts["ids"].contains(id)) << id;
  }
  EXPECT_TRUE(facts["ids"]["initial-edge-0"]["dashed"]);
  EXPECT_FALSE(facts["ids"]["final-edge-0"]["dashed"]);
  const std::string texts = facts["texts"].dump();
  EXPECT_NE(texts.find("fig04a-two-agents"), std::string::npos) << texts;
  const bool converged = read_json(dir / "run/summary.json")["converged"];
  EXPECT_TRUE(converged);  // Fig. 4(a) converges in its 15 s
  EXPECT_NE(std::find(facts["texts"].begin(), facts["texts"].end(),
                      converged ? "converged" : "not converged"),
            facts["texts"].end())
      << texts;
  fs::remove_all(dir);
}

TEST(ToolsCli, PlotDrawsACampaignDirectory) {
  if (!have_matplotlib()) GTEST_SKIP() << "python3 matplotlib not available";
  const fs::path dir = test_dir();
  const fs::path scenario =
      fs::path(SEXTANT_SOURCE_DIR) / "deploy/scenarios/fig04a_two_agents_2d.yaml";
  const fs::path out = dir / "campaign";
  ASSERT_EQ(sextant("campaign " + scenario.string() + " --vary control.gain=1,2 --out " +
                        out.string() + " --no-plot --quiet",
                    dir)
                .exit_code,
            0);
  ASSERT_FALSE(fs::exists(out / "campaign.svg"));
  const CliRun svg = sextant("plot " + out.string() + " --format svg", dir);
  EXPECT_EQ(svg.exit_code, 0) << svg.err;
  EXPECT_EQ(svg.out, (out / "campaign.svg").string() + "\n");
  const nlohmann::json facts = svg_facts(out / "campaign.svg");
  ASSERT_FALSE(facts.is_null());
  EXPECT_EQ(facts["root"], "svg");
  // One group (no second varied field): its bearing and sync error lines over control.gain.
  EXPECT_TRUE(facts["ids"].contains("final_bearing_error-0"));
  EXPECT_TRUE(facts["ids"].contains("final_sync_error-0"));
  EXPECT_NE(facts["texts"].dump().find("control.gain"), std::string::npos);
  // A run's --scenario makes no sense for a campaign.
  const CliRun scenario_given =
      sextant("plot " + out.string() + " --scenario " + scenario.string(), dir);
  EXPECT_EQ(scenario_given.exit_code, 2);
  EXPECT_NE(scenario_given.err.find("campaign"), std::string::npos) << scenario_given.err;
  fs::remove_all(dir);
}

TEST(ToolsCli, PlotOfADirectoryWithoutARunExitsTwo) {
  const fs::path dir = test_dir();
  const CliRun plot = sextant("plot " + dir.string(), dir);
  EXPECT_EQ(plot.exit_code, 2);
  EXPECT_NE(plot.err.find("trajectory.csv is missing"), std::string::npos) << plot.err;
  EXPECT_NE(plot.err.find("campaign.csv is missing"), std::string::npos) << plot.err;
  fs::remove_all(dir);
}

TEST(ToolsCli, PlotOfABadFormatExitsTwo) {
  const fs::path dir = test_dir();
  const CliRun plot = sextant("plot " + dir.string() + " --format gif", dir);
  EXPECT_EQ(plot.exit_code, 2);
  EXPECT_NE(plot.err.find("--format"), std::string::npos) << plot.err;
  fs::remove_all(dir);
}

TEST(ToolsCli, BenchListsTheBenchmarkProgramsAndRunsOne) {
#ifndef SEXTANT_HAVE_BENCHMARKS
  GTEST_SKIP() << "built with SEXTANT_BUILD_BENCHMARKS=OFF";
#endif
  const fs::path dir = test_dir();
  const CliRun list = sextant("bench --list", dir);
  EXPECT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("sim_bench"), std::string::npos) << list.out;
  const CliRun run = sextant("bench sim_bench --filter 'BM_LawOnly/8$' --min-time 0.01", dir);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("BM_LawOnly/8"), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("BM_SimulatorStep"), std::string::npos) << run.out;
  fs::remove_all(dir);
}

TEST(ToolsCli, BenchOfAnUnknownProgramExitsTwo) {
  const fs::path dir = test_dir();
  const CliRun run = sextant("bench no_such_bench", dir);
  EXPECT_EQ(run.exit_code, 2);
#ifdef SEXTANT_HAVE_BENCHMARKS
  EXPECT_NE(run.err.find("unknown benchmark program 'no_such_bench'"), std::string::npos) << run.err;
#else
  // A build without benchmarks (the sanitizer build of CI) says so instead.
  EXPECT_NE(run.err.find("bench: no benchmark programs in "), std::string::npos) << run.err;
#endif
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sextant
