// `sextant analyze FILE [--json] [--plot OUT]` end to end: the JSON object of docs/rigidity.md on
// the paper's formations, exit 0 whether rigid or not, exit 2 naming the field on bad input,
// the plot (PNG and SVG: a colour per rigid component, suggested edges dashed), the stage
// lines, and the launch gate's report.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli/svg.h"
#include "support/cli.h"
#include "support/frameworks.h"

namespace sextant {
namespace {

using namespace ::sextant::testing;

/// `sextant ARGS` in this test's directory.
CliRun run(const std::string& args) { return sextant(args, test_dir()); }

std::string formation(const std::string& name) {
  return std::string(SEXTANT_SOURCE_DIR) + "/deploy/formations/" + name;
}

/// Writes `text` into this test's directory; returns the path.
std::string write_file(const std::string& name, const std::string& text) {
  const fs::path path = test_dir() / name;
  write(path, text);
  return path.string();
}

TEST(AnalyzeCli, JsonContractOnARigidFormation) {
  const CliRun r = run("analyze " + formation("square_diagonal_2d.yaml") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"agents", "edges", "dimension", "rank", "required_rank",
                          "infinitesimally_rigid", "globally_rigid", "rigidity_eigenvalue",
                          "rigid_components", "interdependent_sets", "suggested_edges"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["agents"], 4);
  EXPECT_EQ(j["edges"], 5);
  EXPECT_EQ(j["rank"], 5);           // 2n - 3 (Zhao & Zelazo Thm 4)
  EXPECT_EQ(j["required_rank"], 5);
  EXPECT_TRUE(j["infinitesimally_rigid"]);
  EXPECT_TRUE(j["globally_rigid"]);  // Thm 5
  EXPECT_GT(j["rigidity_eigenvalue"].get<double>(), 0.0);
  EXPECT_EQ(j["rigid_components"], nlohmann::json::parse("[[0,1,2,3,4]]"));
  EXPECT_TRUE(j["suggested_edges"].empty());
}

TEST(AnalyzeCli, FlexibleFormationExitsZeroWithComponentsAndSuggestions) {
  const CliRun r = run("analyze " + formation("fig2_trapezoid.yaml") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["infinitesimally_rigid"]);
  EXPECT_EQ(j["rank"], 4);
  EXPECT_EQ(j["rigid_components"], nlohmann::json::parse("[[0],[1],[2],[3]]"));
  EXPECT_EQ(j["interdependent_sets"], nlohmann::json::parse("[[0],[1,3],[2]]"));
  // 2-D: as many new edges as the rank deficiency (here one diagonal).
  ASSERT_EQ(j["suggested_edges"].size(), 1u);
  const auto e = j["suggested_edges"][0];
  EXPECT_EQ(std::abs(e[0].get<int>() - e[1].get<int>()), 2);
}

TEST(AnalyzeCli, ReadableReportByDefault) {
  const CliRun r = run("analyze " + formation("fig7_two_cliques_one_edge.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("NOT infinitesimally bearing rigid"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 maximal rigid components"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("add 2 edges"), std::string::npos) << r.out;
}

TEST(AnalyzeCli, ThresholdRecoversFig4Segmentation) {
  const CliRun exact = run("analyze " + formation("fig4b_almost_parallel_links.yaml") + " --json");
  const CliRun cut = run("analyze " + formation("fig4b_almost_parallel_links.yaml") +
                         " --json --sv-threshold 0.05");
  ASSERT_EQ(exact.exit_code, 0);
  ASSERT_EQ(cut.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(exact.out)["rigid_components"].size(), 1u);
  EXPECT_EQ(nlohmann::json::parse(cut.out)["rigid_components"].size(), 5u);
}

TEST(AnalyzeCli, BadInputExitsTwoNamingTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"dimension: 2\npositions: [[0,0],[1,0]\nedges: [[0,1]]\n", "malformed YAML"},
      {"dimension: 2\npositions: [[0,0],[1,0,3]]\nedges: [[0,1]]\n", "positions[1]"},
      {"dimension: 2\npositions: [[0,0],[1,0]]\nedges: [[1,1]]\n", "self-loop"},
      {"dimension: 2\npositions: [[0,0],[1,0],[0,1]]\nedges: [[0,1],[1,0]]\n", "duplicate"},
      {"dimension: 2\npositions: [[0,0],[1,0]]\nedges: [[0,2]]\n", "edges[0]"},
      {"dimension: 2\npositions: [[0,0],[0,0]]\nedges: [[0,1]]\n", "edges[0]"},
      {"dimension: 2\npositions: [[0,0],[.nan,0]]\nedges: [[0,1]]\n", "positions[1][0]"},
      {"dimension: 2\npositions: [[0,0],[.inf,0]]\nedges: [[0,1]]\n", "positions[1][0]"},
      {"dimension: 2\nagents: 3\nbearings: [[1,0],[0,2],[-0.6,0.8]]\nedges: [[0,1],[1,2],[2,0]]\n",
       "bearings[1]"},
      {"dimension: 2\nagents: 3\nbearings: [[1,0],[0,1],[1,0]]\nedges: [[0,1],[1,2],[2,0]]\n",
       "infeasible"},
      // Squared distances of coordinates near 1e153 overflow (the analysis aborted with an
      // internal error); positions are bounded by 1e100.
      {"dimension: 2\npositions: [[0,0],[1e153,0],[0,1e153]]\nedges: [[0,1],[1,2],[2,0]]\n",
       "positions[1][0]"},
  };
  int index = 0;
  for (const auto& [text, needle] : cases) {
    const std::string file = write_file("bad" + std::to_string(index++) + ".yaml", text);
    const CliRun r = run("analyze " + file + " --json");
    EXPECT_EQ(r.exit_code, 2) << text;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << needle << " in: " << r.err;
  }
  EXPECT_EQ(run("analyze /nonexistent/formation.yaml").exit_code, 2);
}

TEST(AnalyzeCli, PositionsFarFromUnitScaleAreAnalysedLikeTheirScaledCopyOrRefused) {
  // Bearings do not depend on the scale: a triangle with a pendant agent at 1e99 (near the
  // bound of 1e100, its squared distances 1e198) gets the verdict, rank and components of the
  // same at 1; at 1e-170 (squared distances underflow to 0) the agents coincide to the
  // parser's tolerance, which refuses it naming the edge: never an internal error.
  const std::string shape = "[[0,0],[S,0],[0,S],[S,S]]\nedges: [[0,1],[1,2],[2,0],[1,3]]\n";
  std::map<std::string, CliRun> runs;
  for (const std::string scale : {"1", "1e99", "1e-170"}) {
    std::string text = "dimension: 2\npositions: " + shape;
    for (size_t at; (at = text.find('S')) != std::string::npos;) text.replace(at, 1, scale);
    runs[scale] = run("analyze " + write_file("scaled" + scale + ".yaml", text) + " --json");
  }
  ASSERT_EQ(runs["1"].exit_code, 0) << runs["1"].err;
  ASSERT_EQ(runs["1e99"].exit_code, 0) << runs["1e99"].err;
  const nlohmann::json unit = nlohmann::json::parse(runs["1"].out);
  const nlohmann::json large = nlohmann::json::parse(runs["1e99"].out);
  for (const char* key : {"infinitesimally_rigid", "rank", "rigid_components"}) {
    EXPECT_EQ(large[key], unit[key]) << key;
  }
  EXPECT_FALSE(unit["infinitesimally_rigid"].get<bool>());
  EXPECT_EQ(runs["1e-170"].exit_code, 2);
  EXPECT_NE(runs["1e-170"].err.find("edges[0]"), std::string::npos) << runs["1e-170"].err;
}

TEST(AnalyzeCli, BearingFileIsSolvedAndAnalyzed) {
  const std::string file = write_file(
      "triangle.yaml",
      "dimension: 2\nagents: 3\nbearings: [[1,0],[-0.6,0.8],[-0.6,-0.8]]\nedges: [[0,1],[1,2],[2,0]]\n");
  const CliRun r = run("analyze " + file + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["infinitesimally_rigid"]);
}

TEST(AnalyzeCli, RigidFrameworkOfAThousandAgentsHasAPositiveOrUnresolvedEigenvalue) {
  // A random minimally rigid framework (Henneberg steps, n = 1000; lambda_{d+2} about 2.5e-16):
  // Thm 11 says lambda_{d+2} > 0, so beside "rigid" it is positive, or null with the reason,
  // never 0 (it was 0.0).
  std::mt19937_64 rng(1);
  const std::string file =
      write_file("henneberg_1000.yaml", formation_yaml(random_henneberg_framework(rng, 1000)));
  const CliRun r = run("analyze " + file + " --json --no-suggest");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["infinitesimally_rigid"]);
  EXPECT_EQ(j["rank"], 2 * 1000 - 3);
  ASSERT_TRUE(j.contains("rigidity_eigenvalue"));
  if (j["rigidity_eigenvalue"].is_null()) {
    EXPECT_FALSE(j.value("rigidity_eigenvalue_unresolved", "").empty());
  } else {
    EXPECT_GT(j["rigidity_eigenvalue"].get<double>(), 0.0);
  }
}

TEST(AnalyzeCli, AgentsSharingAPositionAreNotGloballyRigidWhenTheyCanMoveApart) {
  // The path 0-1-2-3 with p3 = p0: rank R = 3 < rank R^K = 5 (the pair 0, 3 has no bearing),
  // so not globally rigid (Zhao & Zelazo Thm 2): agent 3 can slide along g_23.
  const std::string file = write_file(
      "coincident.yaml",
      "dimension: 2\npositions: [[0,0],[1,0],[1,1],[0,0]]\nedges: [[0,1],[1,2],[2,3]]\n");
  const CliRun r = run("analyze " + file + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rank"], 3);
  EXPECT_FALSE(j["infinitesimally_rigid"]);
  EXPECT_FALSE(j["globally_rigid"]);
}

TEST(AnalyzeCli, PlotWritesAPicture) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3 matplotlib not available";
  }
  for (const char* name : {"fig7_tree_of_cliques.yaml", "fig7_two_cliques_three_parallel_3d.yaml"}) {
    const std::string out = (test_dir() / (std::string(name) + ".png")).string();
    const CliRun r = run("analyze " + formation(name) + " --plot " + out);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(out));
    EXPECT_GT(std::filesystem::file_size(out), 1000u);
  }
}

TEST(AnalyzeCli, SimRefusesAFlexibleTargetWithTheReport) {
  const std::string scenario = write_file(
      "flexible_scenario.yaml", "name: flexible\nformation: " + formation("fig2_trapezoid.yaml") +
                                    "\nintegration:\n  dt: 0.01\n  duration: 0.02\n");
  const std::string out = (test_dir() / "sim-out").string();
  const CliRun refused = run("sim " + scenario + " --out " + out + " --no-plot");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("not infinitesimally bearing rigid"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("rank deficiency 1"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("maximal rigid components"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("add 1 edge"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--allow-flexible"), std::string::npos) << refused.err;
  const CliRun allowed =
      run("sim " + scenario + " --out " + out + " --no-plot --quiet --allow-flexible");
  EXPECT_NE(allowed.exit_code, 2) << allowed.err;
}

TEST(AnalyzeCli, SvgPlotColoursEachRigidComponentAndDashesTheSuggestedEdges) {
  if (!have_matplotlib()) GTEST_SKIP() << "python3 matplotlib not available";
  // A zigzag path of 25 agents: each of its 24 edges a component of its own, more than the
  // 20 colours of tab20.
  std::ostringstream zigzag;
  zigzag << "dimension: 2\npositions:\n";
  for (int i = 0; i < 25; ++i) zigzag << "  - [" << i << ", " << i % 2 << "]\n";
  zigzag << "edges:\n";
  for (int i = 0; i + 1 < 25; ++i) zigzag << "  - [" << i << ", " << i + 1 << "]\n";
  size_t suggested_total = 0;
  // The 2-D ones by their extension, the 3-D one by --format (without an extension: OUT.svg).
  for (const std::string& file : {formation("fig7_tree_of_cliques.yaml"),
                                  formation("fig7_two_cliques_three_parallel_3d.yaml"),
                                  write_file("zigzag.yaml", zigzag.str())}) {
    SCOPED_TRACE(file);
    const CliRun json = run("analyze " + file + " --json");
    ASSERT_EQ(json.exit_code, 0) << json.err;
    const nlohmann::json analysis = nlohmann::json::parse(json.out);
    const bool by_extension = analysis["dimension"] == 2;
    const fs::path stem = test_dir() / (fs::path(file).stem().string() + "-picture");
    const fs::path svg = stem.string() + ".svg";
    const std::string plot = by_extension ? svg.string() : stem.string() + " --format svg";
    const CliRun r = run("analyze " + file + " --plot " + plot);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(fs::exists(stem));
    const nlohmann::json facts = svg_facts(svg);
    ASSERT_FALSE(facts.is_null());
    EXPECT_EQ(facts["root"], "svg");
    // Every edge of the file drawn in its component's colour, undashed; as many colours as
    // components (Tron et al. Cor 11).
    const std::vector<std::string> edges = ids_starting(facts, "edge-");
    EXPECT_EQ(edges.size(), analysis["edges"].get<size_t>());
    std::set<std::string> colours;
    std::map<std::string, std::string> colour_of_component;
    for (const std::string& id : edges) {
      const nlohmann::json& group = facts["ids"][id];
      ASSERT_EQ(group["strokes"].size(), 1u) << id;
      EXPECT_FALSE(group["dashed"]) << id;
      const std::string colour = group["strokes"][0];
      const std::string component = id.substr(id.find("-component-"));
      auto [it, fresh] = colour_of_component.emplace(component, colour);
      EXPECT_EQ(it->second, colour) << id << ": one colour per component";
      colours.insert(colour);
    }
    EXPECT_EQ(colours.size(), analysis["rigid_components"].size());
    EXPECT_EQ(colour_of_component.size(), analysis["rigid_components"].size());
    // Every suggested edge (Prop 13) dashed.
    const std::vector<std::string> suggested = ids_starting(facts, "suggested-");
    EXPECT_EQ(suggested.size(), analysis["suggested_edges"].size());
    for (const std::string& id : suggested) {
      EXPECT_TRUE(facts["ids"][id]["dashed"]) << id;
      EXPECT_EQ(colours.count(facts["ids"][id]["strokes"][0]), 0u) << id;
    }
    suggested_total += suggested.size();
    EXPECT_TRUE(facts["ids"].contains("agents"));
  }
  EXPECT_GT(suggested_total, 0u);
  fs::remove_all(test_dir());
}

TEST(AnalyzeCli, BadPictureFormatExitsTwo) {
  const std::string file = formation("fig5_square_2d.yaml");
  const fs::path dir = test_dir();
  const CliRun unknown =
      run("analyze " + file + " --plot " + (dir / "a.svg").string() + " --format tiff");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("--format"), std::string::npos) << unknown.err;
  const CliRun contradicts =
      run("analyze " + file + " --plot " + (dir / "a.png").string() + " --format svg");
  EXPECT_EQ(contradicts.exit_code, 2);
  EXPECT_NE(contradicts.err.find("a.png --format svg"), std::string::npos) << contradicts.err;
  const CliRun extension = run("analyze " + file + " --plot " + (dir / "a.pdf").string());
  EXPECT_EQ(extension.exit_code, 2);
  EXPECT_NE(extension.err.find(".pdf"), std::string::npos) << extension.err;
  EXPECT_FALSE(fs::exists(dir / "a.png") || fs::exists(dir / "a.svg") || fs::exists(dir / "a.pdf"));
  fs::remove_all(dir);
}

TEST(AnalyzeCli, JsonStageLinesOnStderrLeaveTheContractOnStdout) {
  const std::string file = formation("fig7_tree_of_cliques.yaml");
  const CliRun r = run("analyze " + file + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines_of(r.out).size(), 1u);
  EXPECT_TRUE(nlohmann::json::parse(r.out).contains("rigid_components"));
  const std::vector<std::string> lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 2u) << r.err;
  const std::vector<std::string> stages = {"read", "analysis"};
  double previous = 0.0;
  for (size_t k = 0; k < lines.size(); ++k) {
    const nlohmann::json stage = nlohmann::json::parse(lines[k]);
    EXPECT_EQ(stage["stage"], stages[k]);
    EXPECT_EQ(stage["step"], k + 1);
    EXPECT_EQ(stage["steps"], 2);
    EXPECT_GE(stage["elapsed_s"].get<double>(), previous);
    previous = stage["elapsed_s"].get<double>();
  }
  EXPECT_EQ(nlohmann::json::parse(lines[0])["agents"], 12);
  const CliRun quiet = run("analyze " + file + " --json --quiet");
  EXPECT_EQ(quiet.exit_code, 0);
  EXPECT_EQ(quiet.err, "");
  EXPECT_EQ(quiet.out, r.out);
  fs::remove_all(test_dir());
}

TEST(AnalyzeCli, LargeFrameworkGetsStageLinesWithTheElapsedTime) {
  // A triangulated 10 x 10 grid: 100 agents, rigid (every cell two triangles).
  std::ostringstream yaml;
  yaml << "dimension: 2\npositions:\n";
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) yaml << "  - [" << i << ", " << j + 0.1 * i << "]\n";
  }
  yaml << "edges:\n";
  auto id = [](int i, int j) { return 10 * i + j; };
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      if (i + 1 < 10) yaml << "  - [" << id(i, j) << ", " << id(i + 1, j) << "]\n";
      if (j + 1 < 10) yaml << "  - [" << id(i, j) << ", " << id(i, j + 1) << "]\n";
      if (i + 1 < 10 && j + 1 < 10)
        yaml << "  - [" << id(i, j) << ", " << id(i + 1, j + 1) << "]\n";
    }
  }
  const std::string file = write_file("grid.yaml", yaml.str());
  const CliRun r = run("analyze " + file);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_GE(lines.size(), 3u) << r.out;
  EXPECT_EQ(lines[0].rfind("analyze: read " + file + ": 100 agents, 261 edges", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("analyze: analysed", 0), 0u) << lines[1];
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_NE(lines[k].find("  elapsed "), std::string::npos) << lines[k];
    EXPECT_EQ(lines[k].find("remaining"), std::string::npos) << lines[k];
  }
  EXPECT_NE(r.out.find("infinitesimally bearing rigid"), std::string::npos) << r.out;
  const CliRun quiet = run("analyze " + file + " --quiet");
  EXPECT_EQ(quiet.out.find("analyze: "), std::string::npos) << quiet.out;
  // Small frameworks print their report alone, as before.
  const CliRun small = run("analyze " + formation("fig5_square_2d.yaml"));
  EXPECT_EQ(small.out.find("analyze: "), std::string::npos) << small.out;
  fs::remove_all(test_dir());
}

}  // namespace
}  // namespace sextant
