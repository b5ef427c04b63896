// `sextant sim` end to end: every gallery scenario converges and writes the four outputs of
// the DESIGN.md contract; the CSV reads back to the in-process reference bit for bit; bad input
// exits 2 naming the field; a flexible target is refused unless --allow-flexible; --quiet,
// --json progress and the SVG picture (docs/cli.md).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli/svg.h"
#include "sextant/formats/scenario_file.h"
#include "sextant/geometry/geometry.h"
#include "sextant/model/simulator.h"
#include "support/cli.h"

namespace sextant {
namespace {

using namespace ::sextant::testing;


const fs::path kGallery = fs::path(SEXTANT_SOURCE_DIR) / "deploy/scenarios";

TEST(Unit, SimCliEveryGalleryScenarioConvergesAndWritesTheContract) {
  const fs::path dir = test_dir();
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kGallery)) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    const std::string name = entry.path().stem().string();
    SCOPED_TRACE(name);
    const fs::path out = dir / name;
    const CliRun run = sextant("sim " + entry.path().string() + " --out " + out.string() + " --quiet", dir);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const Scenario scenario = load_scenario(entry.path().string());

    const nlohmann::json summary = read_json(out / "summary.json");
    for (const char* key : {"converged", "final_bearing_error", "final_sync_error",
                            "centroid_drift", "scale_drift", "steps", "agents", "mode"}) {
      EXPECT_TRUE(summary.contains(key)) << key;
    }
    EXPECT_TRUE(summary.value("converged", false));
    EXPECT_LT(summary.value("final_bearing_error", 1.0), scenario.convergence_tolerance);
    EXPECT_EQ(summary.value("steps", 0L), scenario.steps());
    EXPECT_EQ(summary.value("agents", 0), scenario.agents());
    EXPECT_EQ(summary.value("mode", std::string()), "sim");
    // Thm 9 / 13: the centroid is fixed to round-off with the held step.
    EXPECT_LT(summary.value("centroid_drift", 1.0), 1e-12);
    // Assumption 2 holds for the gallery's law (19) starts, and is certified without a warning.
    ASSERT_TRUE(summary.contains("assumption_2"));
    const bool frameless = scenario.law == Law::kFrameless;
    EXPECT_EQ(summary["assumption_2"].value("applies", !frameless), frameless);
    EXPECT_EQ(summary["assumption_2"].value("certified", false), frameless);
    EXPECT_EQ(run.out.find("Assumption 2"), std::string::npos) << run.out;
    if (name == "fig12_frameless_3d") {
      EXPECT_LT(summary.value("final_bearing_error", 1.0), 1e-3);
    }

    std::ifstream csv(out / "trajectory.csv");
    std::string line;
    ASSERT_TRUE(std::getline(csv, line));
    EXPECT_EQ(line, "t,agent,px,py,pz,qw,qx,qy,qz");
    std::vector<std::vector<std::string>> rows;
    while (std::getline(csv, line)) rows.push_back(split(line));
    ASSERT_GE(rows.size(), static_cast<size_t>(2 * scenario.agents()));
    EXPECT_EQ(rows.size() % scenario.agents(), 0u);
    for (const auto& row : rows) ASSERT_EQ(row.size(), 9u);
    EXPECT_EQ(std::stod(rows.front()[0]), 0.0);
    const double duration = scenario.steps() * scenario.dt;
    EXPECT_NEAR(std::stod(rows.back()[0]), duration, 1e-12 * duration);
    EXPECT_NEAR(duration, scenario.duration, 1e-9 * scenario.duration);
    // The first rows are the start, exactly (17 significant digits read back to the double).
    for (int i = 0; i < scenario.agents(); ++i) {
      const auto& row = rows[i];
      EXPECT_EQ(std::stoi(row[1]), i);
      for (int a = 0; a < scenario.dimension(); ++a) {
        EXPECT_EQ(std::stod(row[2 + a]), scenario.initial_positions(a, i));
      }
      if (scenario.dimension() == 2) {
        EXPECT_EQ(std::stod(row[4]), 0.0);
        EXPECT_EQ(std::stod(row[6]), 0.0);
        EXPECT_EQ(std::stod(row[7]), 0.0);
      }
      const Eigen::Vector4d q(std::stod(row[5]), std::stod(row[6]), std::stod(row[7]),
                              std::stod(row[8]));
      EXPECT_NEAR(q.norm(), 1.0, 1e-15);
      EXPECT_LT((rotation_from_quaternion(q) - lift_to_3d(scenario.initial_orientations[i])).norm(),
                1e-15);
    }

    std::ifstream events(out / "events.jsonl");
    ASSERT_TRUE(events.good());
    while (std::getline(events, line)) {
      if (!line.empty()) {
        EXPECT_NO_THROW(nlohmann::json::parse(line)) << line;
      }
    }
    std::ifstream png(out / "run.png", std::ios::binary);
    char magic[4] = {};
    png.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << "run.png missing (python3-matplotlib?)";
  }
  EXPECT_GE(count, 6);
  fs::remove_all(dir);
}

TEST(Unit, SimCliTrajectoryReadsBackToTheInProcessReferenceBitForBit) {
  const fs::path dir = test_dir();
  const fs::path file = kGallery / "fig11_frameless_2d.yaml";
  ASSERT_EQ(sextant("sim " + file.string() + " --out " + (dir / "run").string() +
                        " --quiet --no-plot", dir).exit_code, 0);
  const Scenario scenario = load_scenario(file.string());
  const SimulationResult reference = simulate(scenario, nullptr);
  std::ifstream csv(dir / "run" / "trajectory.csv");
  std::string line;
  std::vector<std::vector<std::string>> rows;
  std::getline(csv, line);
  while (std::getline(csv, line)) rows.push_back(split(line));
  const int n = scenario.agents();
  ASSERT_GE(rows.size(), static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto& row = rows[rows.size() - n + i];
    EXPECT_EQ(std::stoi(row[1]), i);
    EXPECT_EQ(std::stod(row[2]), reference.final_state.positions(0, i));
    EXPECT_EQ(std::stod(row[3]), reference.final_state.positions(1, i));
    const Eigen::Vector4d q = quaternion_from_rotation(lift_to_3d(reference.final_state.orientations[i]));
    for (int a = 0; a < 4; ++a) EXPECT_EQ(std::stod(row[5 + a]), q(a));
  }
  fs::remove_all(dir);
}

TEST(Unit, SimCliHelpExitsZero) {
  const fs::path dir = test_dir();
  EXPECT_EQ(sextant("sim --help", dir).exit_code, 0);
  EXPECT_EQ(sextant("--help", dir).exit_code, 0);
  EXPECT_EQ(sextant("sim", dir).exit_code, 2);  // the scenario is required
  fs::remove_all(dir);
}

TEST(Unit, SimCliBadFilesExitTwoNamingTheField) {
  const fs::path dir = test_dir();
  const std::string good =
      "formation:\n  dimension: 2\n  positions: [[0, 0], [1, 0], [1, 1], [0, 1]]\n"
      "  edges: [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]\n"
      "integration: {dt: 0.01, duration: 0.1}\n";
  struct Case {
    std::string name, text, field;
  };
  const std::vector<Case> cases = {
      {"unknown", good + "colour: red\n", "colour"},
      {"row", "formation:\n  dimension: 2\n  positions: [[0, 0], [1, 0, 2]]\n  edges: [[0, 1]]\n",
       "formation.positions[1]"},
      {"self_loop", "formation:\n  dimension: 2\n  positions: [[0, 0], [1, 0]]\n  edges: [[1, 1]]\n",
       "formation.edges"},
      {"dt", good + "control: {law: frameless}\n", ""},  // valid: exit 0
      {"law", good + "control: {law: magic}\n", "control.law"},
      {"malformed", "formation: [unclosed\n", "malformed"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path file = dir / (c.name + ".yaml");
    write(file, c.text);
    const CliRun run = sextant("sim " + file.string() + " --out " + (dir / c.name).string() +
                                " --quiet --no-plot", dir);
    if (c.field.empty()) {
      EXPECT_EQ(run.exit_code, 0) << run.err;
      continue;
    }
    EXPECT_EQ(run.exit_code, 2);
    EXPECT_NE(run.err.find(c.field), std::string::npos) << run.err;
    EXPECT_NE(run.err.find(file.string()), std::string::npos) << run.err;
  }
  const CliRun missing = sextant("sim " + (dir / "absent.yaml").string() + " --quiet --no-plot", dir);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("absent.yaml"), std::string::npos) << missing.err;
  fs::remove_all(dir);
}

TEST(Unit, SimCliFlexibleTargetIsRefusedUnlessAllowed) {
  // The cube without its body diagonal: rank R = 18 < 3n - 4 = 20 (Thm 4).
  const fs::path dir = test_dir();
  const fs::path file = dir / "cube.yaml";
  write(file,
        "formation:\n  dimension: 3\n"
        "  positions: [[0, 0, 0], [0, 0, 1], [0, 1, 0], [0, 1, 1], [1, 0, 0], [1, 0, 1], "
        "[1, 1, 0], [1, 1, 1]]\n"
        "  edges: [[0, 1], [0, 2], [0, 4], [1, 3], [1, 5], [2, 3], [2, 6], [3, 7], [4, 5], "
        "[4, 6], [5, 7], [6, 7]]\n"
        "integration: {dt: 0.01, duration: 0.5}\n");
  const CliRun refused = sextant("sim " + file.string() + " --out " + (dir / "a").string() +
                                  " --quiet --no-plot", dir);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("rigid"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("formation"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir / "a" / "summary.json"));
  const CliRun allowed = sextant("sim " + file.string() + " --out " + (dir / "b").string() +
                                  " --allow-flexible --quiet --no-plot", dir);
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;  // the run itself succeeds
  const nlohmann::json summary = read_json(dir / "b" / "summary.json");
  EXPECT_EQ(summary["steps"], 50);  // all of its 0.5 s at dt 0.01
  EXPECT_EQ(summary["agents"], 8);
  EXPECT_FALSE(summary.value("interrupted", false));
  fs::remove_all(dir);
}

TEST(Unit, SimCliWarnsWhenAssumption2CannotBeCertified) {
  // A triangle under law (19) whose agent 1 starts a half turn (about z) from the others: no
  // Q_0 has Q_0^T Q_i positive definite for all three, so `sim` warns (on stdout, with the
  // scenario file) and summary.json says "certified": false; the run still takes place.
  const fs::path dir = test_dir();
  const fs::path file = dir / "half_turn.yaml";
  write(file,
        "formation:\n  dimension: 2\n  positions: [[0, 0], [1, 0], [0, 1]]\n"
        "  edges: [[0, 1], [1, 2], [2, 0]]\n"
        "control: {law: frameless}\n"
        "initial:\n  positions: [[0, 0], [2, 0.5], [0.3, 1.5]]\n"
        "  orientations: [[1, 0, 0, 0], [0, 0, 0, 1], [1, 0, 0, 0]]\n"
        "integration: {dt: 0.01, duration: 0.5}\n");
  const CliRun warned = sextant(
      "sim " + file.string() + " --out " + (dir / "out").string() + " --quiet --no-plot", dir);
  EXPECT_EQ(warned.exit_code, 0) << warned.err;
  EXPECT_NE(warned.out.find(file.string() + ": Zhao & Zelazo Assumption 2 cannot be certified"),
            std::string::npos)
      << warned.out;
  const nlohmann::json a2 = read_json(dir / "out" / "summary.json").at("assumption_2");
  EXPECT_TRUE(a2.at("applies").get<bool>());
  EXPECT_FALSE(a2.at("certified").get<bool>());
  EXPECT_LE(a2.at("min_eigenvalue").get<double>(), 0.0 + 1e-12);
  // Within a quarter turn of each other the same triangle runs without the warning.
  write(file,
        "formation:\n  dimension: 2\n  positions: [[0, 0], [1, 0], [0, 1]]\n"
        "  edges: [[0, 1], [1, 2], [2, 0]]\n"
        "control: {law: frameless}\n"
        "initial:\n  positions: [[0, 0], [2, 0.5], [0.3, 1.5]]\n"
        "  orientations: [[1, 0, 0, 0], [0.8, 0, 0, 0.6], [1, 0, 0, 0]]\n"
        "integration: {dt: 0.01, duration: 0.5}\n");
  const CliRun clean = sextant(
      "sim " + file.string() + " --out " + (dir / "out2").string() + " --quiet --no-plot", dir);
  EXPECT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_EQ(clean.out.find("Assumption 2"), std::string::npos) << clean.out;
  const nlohmann::json certified = read_json(dir / "out2" / "summary.json").at("assumption_2");
  EXPECT_TRUE(certified.at("certified").get<bool>());
  fs::remove_all(dir);
}

const fs::path kTwoAgents = kGallery / "fig04a_two_agents_2d.yaml";

TEST(Unit, SimCliQuietPrintsExactlyTheFinalLine) {
  const fs::path dir = test_dir();
  const CliRun run = sextant(
      "sim " + kTwoAgents.string() + " --out " + (dir / "out").string() + " --quiet --no-plot",
      dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::string> lines = lines_of(run.out);
  ASSERT_EQ(lines.size(), 1u) << run.out;
  EXPECT_EQ(lines[0].rfind("converged: ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("outputs in " + (dir / "out").string()), std::string::npos);
  EXPECT_EQ(run.err, "");
  fs::remove_all(dir);
}

TEST(Unit, SimCliProgressLinesHaveElapsedAndRemainingTime) {
  const fs::path dir = test_dir();
  const CliRun run = sextant(
      "sim " + kTwoAgents.string() + " --out " + (dir / "out").string() + " --no-plot", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::string> lines = lines_of(run.out);
  ASSERT_EQ(lines.size(), 11u) << run.out;  // a tenth of 1500 steps each, then the summary
  EXPECT_EQ(lines[0].rfind("step 150/1500  t=1.5  bearing error ", 0), 0u) << lines[0];
  for (size_t k = 0; k < 10; ++k) {
    EXPECT_NE(lines[k].find("  elapsed "), std::string::npos) << lines[k];
    EXPECT_NE(lines[k].find("  remaining "), std::string::npos) << lines[k];
  }
  EXPECT_NE(lines[9].find("step 1500/1500"), std::string::npos) << lines[9];
  EXPECT_NE(lines[9].find("remaining 0.0 s"), std::string::npos) << lines[9];
  fs::remove_all(dir);
}

TEST(Unit, SimCliJsonProgressCountsToTheEndOnStderr) {
  const fs::path dir = test_dir();
  // 1234 steps: the last is no multiple of the reporting period (123) and is reported too.
  const fs::path scenario = dir / "odd.yaml";
  write(scenario,
        std::regex_replace(slurp(kTwoAgents), std::regex("duration: 15\\.0"), "duration: 12.34"));
  const CliRun run = sextant(
      "sim " + scenario.string() + " --out " + (dir / "out").string() + " --json --no-plot", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(lines_of(run.out).size(), 1u) << run.out;  // stdout: the final line alone
  std::vector<nlohmann::json> progress;
  for (const std::string& line : lines_of(run.err)) {
    ASSERT_NO_THROW(progress.push_back(nlohmann::json::parse(line))) << line;
  }
  ASSERT_EQ(progress.size(), 11u) << run.err;
  long previous_step = 0;
  double previous_elapsed = 0.0;
  for (const nlohmann::json& p : progress) {
    for (const char* key :
         {"step", "steps", "t", "elapsed_s", "remaining_s", "bearing_error", "sync_error"}) {
      ASSERT_TRUE(p.contains(key)) << key << " in " << p;
    }
    EXPECT_EQ(p["steps"], 1234);
    EXPECT_GT(p["step"].get<long>(), previous_step);
    EXPECT_NEAR(p["t"].get<double>(), p["step"].get<long>() * 0.01, 1e-9);
    EXPECT_GE(p["elapsed_s"].get<double>(), previous_elapsed);
    EXPECT_GE(p["remaining_s"].get<double>(), 0.0);
    previous_step = p["step"].get<long>();
    previous_elapsed = p["elapsed_s"].get<double>();
  }
  EXPECT_EQ(progress.back()["step"], 1234);
  EXPECT_EQ(progress.back()["remaining_s"].get<double>(), 0.0);
  EXPECT_GT(progress.front()["remaining_s"].get<double>(), 0.0);  // 9/10 of the run to go
  // The errors are the run's: the last line's are summary.json's.
  const nlohmann::json summary = read_json(dir / "out/summary.json");
  EXPECT_EQ(progress.back()["bearing_error"], summary["final_bearing_error"]);
  fs::remove_all(dir);
}

TEST(Unit, SimCliDrawsAnSvgPicture) {
  if (!have_matplotlib()) GTEST_SKIP() << "python3 matplotlib not available";
  const fs::path dir = test_dir();
  const fs::path out = dir / "out";
  const CliRun run = sextant(
      "sim " + kTwoAgents.string() + " --out " + out.string() + " --quiet --format svg", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_FALSE(fs::exists(out / "run.png"));
  ASSERT_TRUE(fs::exists(out / "run.svg"));
  const nlohmann::json facts = svg_facts(out / "run.svg");
  ASSERT_FALSE(facts.is_null());
  EXPECT_EQ(facts["root"], "svg");
  // A trajectory per agent, the sensing graph initially and finally, the bearing error.
  EXPECT_EQ(ids_starting(facts, "trajectory-").size(), 2u);
  for (const char* id :
       {"initial-edge-0", "final-edge-0", "initial-agents", "final-agents", "bearing-error"}) {
    EXPECT_TRUE(facts["ids"].contains(id)) << id;
  }
  EXPECT_TRUE(facts["ids"]["initial-edge-0"]["dashed"]);
  EXPECT_FALSE(facts["ids"]["final-edge-0"]["dashed"]);
  const std::string texts = facts["texts"].dump();
  EXPECT_NE(texts.find("fig04a-two-agents"), std::string::npos) << texts;
  EXPECT_NE(texts.find("converged"), std::string::npos) << texts;
  fs::remove_all(dir);
}

TEST(Unit, SimCliBadFormatExitsTwo) {
  const fs::path dir = test_dir();
  const CliRun run = sextant(
      "sim " + kTwoAgents.string() + " --out " + (dir / "out").string() + " --format jpg", dir);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--format"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

#if defined(__SANITIZE_ADDRESS__)
#define SEXTANT_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SEXTANT_TEST_ASAN 1
#endif
#endif

TEST(Unit, SimCliCrashPrintsTheSignalAndTheStackAndDiesByIt) {
#ifdef SEXTANT_TEST_ASAN
  GTEST_SKIP() << "under AddressSanitizer its own handler reports a fatal signal";
#endif
  // A fatal signal must say so on stderr (a crash far away, in CI, is then diagnosable) and
  // still end the process by that signal, so that a parent (the launcher) sees a crash.
  const fs::path dir = test_dir();
  const fs::path scenario = dir / "long.yaml";
  write(scenario,
        std::regex_replace(slurp(kTwoAgents), std::regex("duration: 15\\.0"), "duration: 1.0e5"));
  const fs::path out = dir / "out";
  // Our own child, by its pid; its output directory exists once its handlers are installed.
  const std::string script =
      std::string(SEXTANT_CLI) + " sim " + scenario.string() + " --out " + out.string() +
      " --no-plot > " + (dir / "stdout.txt").string() + " 2> " + (dir / "stderr.txt").string() +
      " & pid=$!; while [ ! -d " + out.string() + " ]; do sleep 0.02; done; kill -SEGV $pid; " +
      "wait $pid; echo $? > " + (dir / "code.txt").string();
  ASSERT_EQ(std::system(("sh -c '" + script + "'").c_str()), 0);
  EXPECT_EQ(slurp(dir / "code.txt"), std::to_string(128 + SIGSEGV) + "\n");
  const std::string err = slurp(dir / "stderr.txt");
  EXPECT_NE(err.find("fatal signal: Segmentation fault; stack:"), std::string::npos) << err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sextant
