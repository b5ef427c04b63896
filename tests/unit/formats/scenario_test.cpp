// Scenario and formation files (DESIGN.md contracts): the gallery parses and describes what
// the paper's captions say; every bad file is an InputError naming the file and the field; a
// field left out takes the default of its struct, which is the one docs/scenarios.md states;
// each fault kind parses to its own type.
#include "sextant/formats/scenario_file.h"

#include <gtest/gtest.h>

#include <sstream>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sextant/base/error.h"
#include "sextant/model/assumptions.h"
#include "support/files.h"
#include "support/frameworks.h"

namespace sextant {
namespace {

namespace fs = std::filesystem;
using testing::test_dir;
using testing::write;

const char* kValid = R"(name: unit
formation:
  dimension: 2
  positions: [[0, 0], [1, 0], [1, 1], [0, 1]]
  edges: [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]
control: {law: frameless, gain: 1.0}
initial:
  positions: {random: {seed: 3, spread: 2.0}}
  orientations: {random: {seed: 4, max_angle_deg: 60}}
integration: {dt: 0.01, duration: 1.0}
)";

std::string replaced(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// The message of the InputError that parsing `text` raises ("" if none).
std::string error_of(const std::string& text, const std::string& file = "/tmp/bad.yaml") {
  try {
    parse_scenario_text(text, file);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_MESSAGE_HAS(message, part) \
  EXPECT_NE((message).find(part), std::string::npos) << "message: " << (message)

double rotation_angle(const Eigen::MatrixXd& R) {
  if (R.rows() == 2) return std::abs(so2_log(Eigen::Matrix2d(R)));
  return so3_log(Eigen::Matrix3d(R)).norm();
}

TEST(Unit, ScenarioEveryGalleryScenarioParsesAndIsRigid) {
  // n and m of the captions of Zhao & Zelazo Figs. 4, 9-12.
  const std::map<std::string, std::pair<int, int>> captions = {
      {"fig04a_two_agents_2d", {2, 1}}, {"fig04b_square_2d", {4, 5}},
      {"fig09_global_2d", {8, 16}},     {"fig10_global_3d", {8, 13}},
      {"fig11_frameless_2d", {4, 5}},   {"fig12_frameless_3d", {8, 13}}};
  int count = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(SEXTANT_SOURCE_DIR) / "deploy/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    SCOPED_TRACE(entry.path().string());
    const Scenario s = load_scenario(entry.path().string());
    const int d = s.dimension(), n = s.agents();
    const Graph& graph = s.formation.graph;
    EXPECT_EQ(validate_edges(n, graph.edges()), "");
    EXPECT_TRUE(graph.connected());
    ASSERT_EQ(s.formation.positions.cols(), n);
    ASSERT_EQ(s.formation.bearings.cols(), graph.edge_count());
    EXPECT_LT((bearings_of(graph, s.formation.positions) - s.formation.bearings).norm(), 1e-9);
    EXPECT_TRUE(analyze_rigidity(graph, s.formation.positions).infinitesimally_rigid);
    ASSERT_EQ(s.initial_positions.rows(), d);
    ASSERT_EQ(s.initial_positions.cols(), n);
    ASSERT_EQ(static_cast<int>(s.initial_orientations.size()), n);
    for (const Eigen::MatrixXd& Q : s.initial_orientations) {
      EXPECT_LT((Q.transpose() * Q - Eigen::MatrixXd::Identity(d, d)).norm(), 1e-12);
      EXPECT_NEAR(Q.determinant(), 1.0, 1e-12);
      // Assumption 2 with Q0 = I (Remark 4): every rotation angle below pi / 2.
      if (s.law == Law::kFrameless) {
        EXPECT_LT(rotation_angle(Q), M_PI / 2);
      }
    }
    // And the test that `sim` and `run` make (sextant/model/assumptions.h) certifies it.
    EXPECT_EQ(check_assumption_2(s).certified, s.law == Law::kFrameless);
    EXPECT_GT(s.dt, 0.0);
    EXPECT_GE(s.steps(), 1);
    const auto caption = captions.find(entry.path().stem().string());
    if (caption != captions.end()) {
      EXPECT_EQ(n, caption->second.first);
      EXPECT_EQ(graph.edge_count(), caption->second.second);
    }
  }
  EXPECT_GE(count, 6);
}

TEST(Unit, ScenarioBearingFormationIsSolvedWithCentroidZeroScaleOne) {
  const Scenario s = load_scenario(std::string(SEXTANT_SOURCE_DIR) +
                                   "/deploy/scenarios/fig04b_square_2d.yaml");
  EXPECT_TRUE(s.formation.from_bearings);
  EXPECT_LT((bearings_of(s.formation.graph, s.formation.positions) - s.formation.bearings).norm(),
            1e-9);
  EXPECT_LT(centroid(s.formation.positions).norm(), 1e-12);
  EXPECT_NEAR(scale(s.formation.positions), 1.0, 1e-12);
  EXPECT_EQ(s.law, Law::kGlobal);
}

TEST(Unit, ScenarioValidTextParsesReproducibly) {
  const Scenario a = parse_scenario_text(kValid, "/tmp/a.yaml");
  const Scenario b = parse_scenario_text(kValid, "/tmp/b.yaml");
  EXPECT_EQ(a.name, "unit");
  EXPECT_EQ(a.dimension(), 2);
  EXPECT_EQ(a.agents(), 4);
  EXPECT_EQ(a.law, Law::kFrameless);
  EXPECT_EQ(a.steps(), 100);
  EXPECT_TRUE(testing::same(a.initial_positions, b.initial_positions));
  const Eigen::VectorXd c = centroid(a.formation.positions);
  for (int i = 0; i < a.agents(); ++i) {
    EXPECT_LE((a.initial_positions.col(i) - c).cwiseAbs().maxCoeff(), 2.0);
    EXPECT_LE(rotation_angle(a.initial_orientations[i]), 60.0 * M_PI / 180.0 + 1e-12);
    EXPECT_TRUE(testing::same(a.initial_orientations[i], b.initial_orientations[i]));
  }
  // Another seed, another start.
  const Scenario other = parse_scenario_text(replaced("seed: 3", "seed: 30"), "/tmp/c.yaml");
  EXPECT_FALSE(testing::same(other.initial_positions, a.initial_positions));
}

TEST(Unit, ScenarioUnknownFieldsAreErrors) {
  const std::string top = error_of(std::string(kValid) + "integraton: {dt: 0.1}\n");
  EXPECT_MESSAGE_HAS(top, "/tmp/bad.yaml");
  EXPECT_MESSAGE_HAS(top, "integraton");
  EXPECT_MESSAGE_HAS(top, "unknown field");
  const std::string nested = error_of(replaced("gain: 1.0", "gian: 1.0"));
  EXPECT_MESSAGE_HAS(nested, "control.gian");
  EXPECT_MESSAGE_HAS(nested, "unknown field");
  const std::string formation = error_of(replaced("  dimension: 2\n", "  dimension: 2\n  colour: red\n"));
  EXPECT_MESSAGE_HAS(formation, "formation.colour");
}

TEST(Unit, ScenarioBadNumbersAndRowsNameTheField) {
  const std::string row = error_of(replaced("[1, 0], [1, 1]", "[1, 0, 5], [1, 1]"));
  EXPECT_MESSAGE_HAS(row, "formation.positions[1]");
  EXPECT_MESSAGE_HAS(row, "2 numbers");
  const std::string nan = error_of(replaced("[[0, 0], [1, 0]", "[[0, .nan], [1, 0]"));
  EXPECT_MESSAGE_HAS(nan, "formation.positions[0][1]");
  EXPECT_MESSAGE_HAS(nan, "finite");
  const std::string text = error_of(replaced("[[0, 0], [1, 0]", "[[0, zero], [1, 0]"));
  EXPECT_MESSAGE_HAS(text, "formation.positions[0][1]");
  EXPECT_MESSAGE_HAS(text, "zero");
  const std::string dt = error_of(replaced("dt: 0.01", "dt: -0.01"));
  EXPECT_MESSAGE_HAS(dt, "integration.dt");
  EXPECT_MESSAGE_HAS(dt, "-0.01");
  const std::string zero_dt = error_of(replaced("dt: 0.01", "dt: 0"));
  EXPECT_MESSAGE_HAS(zero_dt, "integration.dt");
  const std::string law = error_of(replaced("law: frameless", "law: magic"));
  EXPECT_MESSAGE_HAS(law, "control.law");
  EXPECT_MESSAGE_HAS(law, "magic");
  const std::string method = error_of(replaced("duration: 1.0}", "duration: 1.0, method: euler}"));
  EXPECT_MESSAGE_HAS(method, "integration.method");
  const std::string count = error_of(replaced("positions: {random: {seed: 3, spread: 2.0}}",
                                              "positions: [[0, 0], [1, 1]]"));
  EXPECT_MESSAGE_HAS(count, "initial.positions");
  const std::string quaternion = error_of(replaced(
      "orientations: {random: {seed: 4, max_angle_deg: 60}}",
      "orientations: [[1, 0, 0, 0], [1, 0, 0, 0], [2, 0, 0, 0], [1, 0, 0, 0]]"));
  EXPECT_MESSAGE_HAS(quaternion, "initial.orientations[2]");
  const std::string tilted = error_of(replaced(
      "orientations: {random: {seed: 4, max_angle_deg: 60}}",
      "orientations: [[1, 0, 0, 0], [0, 1, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0]]"));
  EXPECT_MESSAGE_HAS(tilted, "initial.orientations[1]");
}

TEST(Unit, ScenarioBadEdgesNameTheEdge) {
  const std::string self_loop = error_of(replaced("[[0, 1], [1, 2]", "[[0, 1], [2, 2]"));
  EXPECT_MESSAGE_HAS(self_loop, "formation.edges");
  EXPECT_MESSAGE_HAS(self_loop, "edges[1]");
  EXPECT_MESSAGE_HAS(self_loop, "self-loop");
  const std::string duplicate = error_of(replaced("[0, 2]]", "[0, 2], [2, 0]]"));
  EXPECT_MESSAGE_HAS(duplicate, "edges[5]");
  EXPECT_MESSAGE_HAS(duplicate, "duplicate");
  const std::string range = error_of(replaced("[0, 2]]", "[0, 7]]"));
  EXPECT_MESSAGE_HAS(range, "edges[4]");
  EXPECT_MESSAGE_HAS(range, "out of range");
  const std::string coincident = error_of(replaced("[[0, 0], [1, 0]", "[[0, 0], [0, 0]"));
  EXPECT_MESSAGE_HAS(coincident, "formation.edges[0]");
  EXPECT_MESSAGE_HAS(coincident, "coincide");
  const std::string pair = error_of(replaced("[0, 2]]", "[0, 2, 3]]"));
  EXPECT_MESSAGE_HAS(pair, "formation.edges[4]");
}

TEST(Unit, ScenarioBadBearingsAreRefused) {
  const std::string bearings_square =
      "  bearings: [[0, 1], [1, 0], [0, -1], [-1, 0], [0.70710678118654752, "
      "0.70710678118654752]]\n";
  const std::string with_bearings =
      replaced("  positions: [[0, 0], [1, 0], [1, 1], [0, 1]]\n", bearings_square);
  EXPECT_EQ(error_of(with_bearings), "");
  auto bearings_error = [&](const std::string& from, const std::string& to) {
    std::string text = with_bearings;
    return error_of(text.replace(text.find(from), from.size(), to));
  };
  const std::string unit = bearings_error("[[0, 1], [1, 0]", "[[0, 2], [1, 0]");
  EXPECT_MESSAGE_HAS(unit, "formation.bearings[0]");
  EXPECT_MESSAGE_HAS(unit, "unit");
  // Edge 1 -> 2 reversed: the lines of a square, but no square has these bearings.
  const std::string infeasible = bearings_error("[0, 1], [1, 0], [0, -1]", "[0, 1], [-1, 0], [0, -1]");
  EXPECT_MESSAGE_HAS(infeasible, "formation.bearings");
  EXPECT_MESSAGE_HAS(infeasible, "infeasible");
  // Without the diagonal the bearings do not fix the shape (Thm 6 needs rigidity).
  std::string flexible = with_bearings;
  flexible.replace(flexible.find(", [0.70710678118654752, 0.70710678118654752]"),
                   std::string(", [0.70710678118654752, 0.70710678118654752]").size(), "");
  flexible.replace(flexible.find(", [0, 2]]"), std::string(", [0, 2]]").size(), "]");
  const std::string not_rigid = error_of(flexible);
  EXPECT_MESSAGE_HAS(not_rigid, "formation.bearings");
  EXPECT_MESSAGE_HAS(not_rigid, "rigid");
  const std::string count = bearings_error(", [0.70710678118654752, 0.70710678118654752]", "");
  EXPECT_MESSAGE_HAS(count, "formation.bearings");
  EXPECT_MESSAGE_HAS(count, "one bearing per edge");
}

TEST(Unit, ScenarioMalformedAndMissingFilesAreErrors) {
  const std::string malformed = error_of("formation: [unclosed\n  - x: {");
  EXPECT_MESSAGE_HAS(malformed, "/tmp/bad.yaml");
  EXPECT_MESSAGE_HAS(malformed, "malformed YAML");
  const fs::path dir = test_dir();
  const std::string missing = (dir / "nope.yaml").string();
  try {
    load_scenario(missing);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_MESSAGE_HAS(std::string(e.what()), missing);
    EXPECT_MESSAGE_HAS(std::string(e.what()), "cannot be read");
  }
  // A formation given by a path is read relative to the scenario; a missing one is named.
  write(dir / "square.yaml",
        "dimension: 2\npositions: [[0, 0], [1, 0], [1, 1], [0, 1]]\n"
        "edges: [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]\n");
  write(dir / "uses.yaml", "formation: square.yaml\nintegration: {dt: 0.01, duration: 1}\n");
  EXPECT_EQ(load_scenario((dir / "uses.yaml").string()).agents(), 4);
  write(dir / "dangling.yaml", "formation: absent.yaml\n");
  try {
    load_scenario((dir / "dangling.yaml").string());
    ADD_FAILURE() << "no error for a missing formation file";
  } catch (const InputError& e) {
    EXPECT_MESSAGE_HAS(std::string(e.what()), "absent.yaml");
  }
  // Errors inside a formation file name that file and its own fields.
  write(dir / "short_row.yaml",
        "dimension: 3\npositions: [[0, 0, 0], [1, 0]]\nedges: [[0, 1]]\n");
  try {
    load_formation((dir / "short_row.yaml").string());
    ADD_FAILURE() << "no error for a short row";
  } catch (const InputError& e) {
    EXPECT_MESSAGE_HAS(std::string(e.what()), "short_row.yaml");
    EXPECT_MESSAGE_HAS(std::string(e.what()), "positions[1]");
  }
  const std::string no_formation = error_of("integration: {dt: 0.01}\n");
  EXPECT_MESSAGE_HAS(no_formation, "formation");
  EXPECT_MESSAGE_HAS(no_formation, "required");
  fs::remove_all(dir);
}

// A formation and nothing else: every other field takes its default.
const char* kBare = R"(formation:
  dimension: 2
  positions: [[0, 0], [1, 0], [1, 1], [0, 1]]
  edges: [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]
)";

Scenario parsed(const std::string& text) { return parse_scenario_text(text, "/tmp/unit.yaml"); }

// Every field the parser sets besides the formation, compared exactly.
void expect_same_scenario(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.law, b.law);
  EXPECT_EQ(a.gains.position, b.gains.position);
  EXPECT_EQ(a.gains.orientation, b.gains.orientation);
  EXPECT_TRUE(testing::same(a.initial_positions, b.initial_positions));
  ASSERT_EQ(a.initial_orientations.size(), b.initial_orientations.size());
  for (size_t i = 0; i < a.initial_orientations.size(); ++i) {
    EXPECT_TRUE(testing::same(a.initial_orientations[i], b.initial_orientations[i])) << i;
  }
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.integrator, b.integrator);
  EXPECT_EQ(a.record_every, b.record_every);
  EXPECT_EQ(a.convergence_tolerance, b.convergence_tolerance);
  EXPECT_EQ(a.noise.bearing_std_rad, b.noise.bearing_std_rad);
  EXPECT_EQ(a.noise.orientation_std_rad, b.noise.orientation_std_rad);
  EXPECT_EQ(a.noise.seed, b.noise.seed);
  EXPECT_EQ(a.runtime.mode, b.runtime.mode);
  EXPECT_EQ(a.realtime_rate_hz(), b.realtime_rate_hz());  // the rate the clock keeps
  EXPECT_EQ(a.runtime.domain, b.runtime.domain);
  EXPECT_EQ(a.runtime.step_timeout_s, b.runtime.step_timeout_s);
  EXPECT_EQ(a.runtime.max_command_age_s, b.runtime.max_command_age_s);
  EXPECT_EQ(a.faults.size(), b.faults.size());
}

TEST(Unit, ScenarioOmittedBlocksTakeTheStructDefaults) {
  const Scenario defaults;
  const Scenario bare = parsed(kBare);
  EXPECT_EQ(bare.name, "unit");  // the file stem
  EXPECT_EQ(bare.law, defaults.law);
  EXPECT_EQ(bare.gains.position, defaults.gains.position);
  EXPECT_EQ(bare.gains.orientation, defaults.gains.orientation);
  EXPECT_EQ(bare.dt, defaults.dt);
  EXPECT_EQ(bare.duration, defaults.duration);
  EXPECT_EQ(bare.integrator, defaults.integrator);
  EXPECT_EQ(bare.record_every, defaults.record_every);  // a short run records every step
  EXPECT_EQ(bare.convergence_tolerance, defaults.convergence_tolerance);
  EXPECT_EQ(bare.noise.bearing_std_rad, defaults.noise.bearing_std_rad);
  EXPECT_EQ(bare.noise.orientation_std_rad, defaults.noise.orientation_std_rad);
  EXPECT_EQ(bare.noise.seed, defaults.noise.seed);
  EXPECT_EQ(bare.runtime.mode, defaults.runtime.mode);
  EXPECT_EQ(bare.runtime.rate_hz, defaults.runtime.rate_hz);
  EXPECT_EQ(bare.runtime.domain, defaults.runtime.domain);
  EXPECT_EQ(bare.runtime.step_timeout_s, defaults.runtime.step_timeout_s);
  EXPECT_EQ(bare.runtime.max_command_age_s, defaults.runtime.max_command_age_s);
  EXPECT_TRUE(bare.faults.empty());
  for (const Eigen::MatrixXd& Q : bare.initial_orientations) {
    EXPECT_TRUE(testing::same(Q, Eigen::MatrixXd::Identity(2, 2)));
  }
  // A block that is given but empty takes the same defaults as one left out: the parser's
  // fallbacks are the structs' (a default written twice would show here).
  const std::string empty_blocks =
      "control: {}\ninitial: {positions: {random: {}}}\nintegration: {}\nnoise: {}\n"
      "runtime: {}\nconvergence: {}\nfaults: []\n";
  expect_same_scenario(parsed(std::string(kBare) + empty_blocks), bare);
  // orientation_gain follows the gain given.
  const Scenario gain = parsed(std::string(kBare) + "control: {gain: 2.5}\n");
  EXPECT_EQ(gain.gains.orientation, 2.5);
}

TEST(Unit, ScenarioDocumentedDefaultsAreTheParsersDefaults) {
  // Writing the default that docs/scenarios.md states for a field gives the scenario that
  // leaving the field out gives.
  std::map<std::string, std::string> table;  // "runtime.rate_hz" -> "100"
  std::ifstream docs(std::string(SEXTANT_SOURCE_DIR) + "/docs/scenarios.md");
  ASSERT_TRUE(docs);
  for (std::string line; std::getline(docs, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    const size_t field_end = line.find("` | ", 3);
    if (field_end == std::string::npos) continue;
    const size_t cell = field_end + 4, cell_end = line.find(" |", cell);
    std::string value = line.substr(cell, cell_end - cell);
    if (value.size() > 2 && value.front() == '`' && value.back() == '`') {
      value = value.substr(1, value.size() - 2);
    }
    table[line.substr(3, field_end - 3)] = value;
  }
  const Scenario bare = parsed(kBare);
  for (const std::string field :
       {"control.law", "control.gain", "initial.positions", "integration.dt",
        "integration.duration", "integration.method", "noise.bearing_std_deg",
        "noise.orientation_std_deg", "noise.seed", "runtime.mode",
        "runtime.domain", "runtime.step_timeout_s", "runtime.max_command_age_s",
        "convergence.tolerance"}) {
    SCOPED_TRACE(field);
    ASSERT_EQ(table.count(field), 1u) << "no row for it in docs/scenarios.md";
    const size_t dot = field.find('.');
    const std::string text = std::string(kBare) + field.substr(0, dot) + ": {" +
                             field.substr(dot + 1) + ": " + table[field] + "}\n";
    expect_same_scenario(parsed(text), bare);
  }
  // runtime.rate_hz is 1 / dt unless given: the realtime clock keeps the wall clock, and
  // writing 1 / dt out gives the same clock.
  EXPECT_EQ(table["runtime.rate_hz"], "1 / integration.dt");
  EXPECT_EQ(bare.realtime_rate_hz(), 1.0 / bare.dt);
  EXPECT_EQ(bare.realtime_factor(), 1.0);
  expect_same_scenario(parsed(std::string(kBare) + "runtime: {rate_hz: " +
                              std::to_string(1.0 / bare.dt) + "}\n"),
                       bare);
  // The orientations' documented default is the identity; written out, it is the same.
  EXPECT_EQ(table["initial.orientations"], "identity");
  expect_same_scenario(
      parsed(std::string(kBare) +
             "initial: {orientations: [[1, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0], [1, 0, 0, 0]]}\n"),
      bare);
}

TEST(Unit, ScenarioRandomInitialStateDefaultsAreTheDocumentedOnes) {
  // {random: {}} draws with the defaults docs/scenarios.md gives: positions seed 1, spread 2;
  // orientations seed 2, max_angle_deg 80.
  const Scenario given = parsed(std::string(kBare) +
                                "initial:\n  positions: {random: {seed: 1, spread: 2.0}}\n"
                                "  orientations: {random: {seed: 2, max_angle_deg: 80}}\n");
  const Scenario defaulted = parsed(
      std::string(kBare) + "initial: {positions: {random: {}}, orientations: {random: {}}}\n");
  expect_same_scenario(defaulted, given);
  // Not the identity: the random orientations were drawn, within 80 degrees.
  for (const Eigen::MatrixXd& Q : defaulted.initial_orientations) {
    EXPECT_GT(rotation_angle(Q), 0.0);
    EXPECT_LE(rotation_angle(Q), 80.0 * M_PI / 180.0 + 1e-12);
  }
}

TEST(Unit, ScenarioLongRunsRecordAPeriodThatKeepsTheRecordShort) {
  // integration.record_every defaults to max(1, steps / 20000) (docs/scenarios.md).
  EXPECT_EQ(parsed(std::string(kBare) + "integration: {duration: 450}\n").record_every, 2);
  EXPECT_EQ(parsed(std::string(kBare) + "integration: {duration: 199.99}\n").record_every, 1);
  EXPECT_EQ(
      parsed(std::string(kBare) + "integration: {duration: 450, record_every: 1}\n").record_every,
      1);
}

TEST(Unit, ScenarioManyAgentsRecordAPeriodThatKeepsTheRecordSmall) {
  // At most about 200 000 agent-rows by default, at least 100 rows (docs/scenarios.md): 1000
  // agents for 30 s at dt 0.01 (3000 steps) record every 15th step, 256 every 3rd, 8 every one.
  auto line_of = [](int n, double duration) {
    std::ostringstream text;
    text << "formation:\n  dimension: 2\n  positions: [";
    for (int i = 0; i < n; ++i) text << (i ? ", " : "") << "[" << i << ", " << (i % 3) << "]";
    text << "]\n  edges: [";
    for (int i = 1; i < n; ++i) text << (i > 1 ? ", " : "") << "[" << i - 1 << ", " << i << "]";
    text << "]\nintegration: {duration: " << duration << "}\n";
    return text.str();
  };
  EXPECT_EQ(parsed(line_of(1000, 30.0)).record_every, 15);
  EXPECT_EQ(parsed(line_of(256, 30.0)).record_every, 3);
  EXPECT_EQ(parsed(line_of(8, 30.0)).record_every, 1);
  EXPECT_EQ(parsed(line_of(4000, 10.0)).record_every, 10);  // 100 rows at the least
}

// The one fault of `faults: [FAULT]` on the bare scenario.
Fault fault_of(const std::string& fault) {
  const Scenario s = parsed(std::string(kBare) + "faults: [" + fault + "]\n");
  EXPECT_EQ(s.faults.size(), 1u);
  return s.faults.at(0);
}

TEST(Unit, ScenarioKillFaultParses) {
  const Fault restarted = fault_of("{at: 2.0, kill: 3, restart_after: 1.5}");
  ASSERT_TRUE(std::holds_alternative<KillFault>(restarted));
  EXPECT_EQ(fault_kind(restarted), FaultKind::kKill);
  const KillFault& kill = std::get<KillFault>(restarted);
  EXPECT_EQ(kill.agent, 3);
  EXPECT_EQ(kill.at, 2.0);
  EXPECT_EQ(kill.restart_after, std::optional<double>(1.5));
  // Without restart_after it is never restarted.
  EXPECT_FALSE(std::get<KillFault>(fault_of("{at: 0.0, kill: 0}")).restart_after.has_value());
}

TEST(Unit, ScenarioDropFaultParses) {
  const Fault given = fault_of("{at: 1.0, until: 4.0, drop: 0.2, agent: 1, topic: command}");
  ASSERT_TRUE(std::holds_alternative<DropFault>(given));
  EXPECT_EQ(fault_kind(given), FaultKind::kDrop);
  const DropFault& drop = std::get<DropFault>(given);
  EXPECT_EQ(drop.at, 1.0);
  EXPECT_EQ(drop.until, 4.0);
  EXPECT_EQ(drop.probability, 0.2);
  EXPECT_EQ(drop.agent, std::optional<int>(1));
  EXPECT_EQ(drop.topic, FaultTopic::kCommand);
  // Defaults: every agent, the sensing topic (docs/scenarios.md), as the struct says.
  const DropFault defaulted = std::get<DropFault>(fault_of("{at: 1.0, until: 4.0, drop: 0.2}"));
  EXPECT_EQ(defaulted.agent, DropFault().agent);
  EXPECT_FALSE(defaulted.agent.has_value());
  EXPECT_EQ(defaulted.topic, DropFault().topic);
  EXPECT_STREQ(fault_topic_name(defaulted.topic), "sensing");
  // agent: -1 says every agent as well.
  EXPECT_FALSE(std::get<DropFault>(fault_of("{at: 1.0, until: 4.0, drop: 0.2, agent: -1}"))
                   .agent.has_value());
}

TEST(Unit, ScenarioDelayFaultParses) {
  const Fault given =
      fault_of("{at: 0.0, until: 10.0, delay_ms: 50, jitter_ms: 10, agent: 2, topic: command}");
  ASSERT_TRUE(std::holds_alternative<DelayFault>(given));
  EXPECT_EQ(fault_kind(given), FaultKind::kDelay);
  const DelayFault& delay = std::get<DelayFault>(given);
  EXPECT_EQ(delay.at, 0.0);
  EXPECT_EQ(delay.until, 10.0);
  EXPECT_EQ(delay.delay_ms, 50.0);
  EXPECT_EQ(delay.jitter_ms, 10.0);
  EXPECT_EQ(delay.agent, std::optional<int>(2));
  EXPECT_EQ(delay.topic, FaultTopic::kCommand);
  const DelayFault defaulted =
      std::get<DelayFault>(fault_of("{at: 0.0, until: 10.0, delay_ms: 50}"));
  EXPECT_EQ(defaulted.jitter_ms, DelayFault().jitter_ms);
  EXPECT_EQ(defaulted.jitter_ms, 0.0);
  EXPECT_FALSE(defaulted.agent.has_value());
  EXPECT_EQ(defaulted.topic, DelayFault().topic);
  EXPECT_STREQ(fault_topic_name(defaulted.topic), "sensing");
}

TEST(Unit, ScenarioFreezeFaultParses) {
  const Fault given = fault_of("{at: 5.0, until: 6.0, freeze: 2}");
  ASSERT_TRUE(std::holds_alternative<FreezeFault>(given));
  EXPECT_EQ(fault_kind(given), FaultKind::kFreeze);
  const FreezeFault& freeze = std::get<FreezeFault>(given);
  EXPECT_EQ(freeze.agent, 2);
  EXPECT_EQ(freeze.at, 5.0);
  EXPECT_EQ(freeze.until, 6.0);
}

TEST(Unit, ScenarioBadFaultsNameTheField) {
  const auto fault_error = [](const std::string& fault) {
    return error_of(std::string(kBare) + "faults: [" + fault + "]\n");
  };
  const std::string no_at = fault_error("{kill: 1}");
  EXPECT_MESSAGE_HAS(no_at, "faults[0].at");
  EXPECT_MESSAGE_HAS(no_at, "required");
  EXPECT_MESSAGE_HAS(fault_error("{at: 1.0, freeze: 1}"), "faults[0].until: is required");
  EXPECT_MESSAGE_HAS(fault_error("{at: 1.0, until: 0.5, drop: 0.1}"), "must be after 'at'");
  EXPECT_MESSAGE_HAS(fault_error("{at: 1.0, until: 2.0, kill: 1, freeze: 2}"), "exactly one of");
  EXPECT_MESSAGE_HAS(fault_error("{at: 1.0, kill: 4}"), "faults[0].kill");
  EXPECT_MESSAGE_HAS(fault_error("{at: 1.0, until: 2.0, drop: 0.5, topic: actuation}"),
                     "faults[0].topic: must be one of sensing | command");
  // Fields of another kind are unknown to this one.
  EXPECT_MESSAGE_HAS(fault_error("{at: 1.0, kill: 1, topic: sensing}"),
                     "faults[0].topic: unknown field");
  EXPECT_MESSAGE_HAS(fault_error("{at: 1.0, until: 2.0, freeze: 1, jitter_ms: 3}"),
                     "faults[0].jitter_ms: unknown field");
}

TEST(Unit, ScenarioEnumNamesAreTheModelsNames) {
  // The file's words are the model's names: each parses to its value, and a bad one lists them.
  for (const Law law : kLaws) {
    EXPECT_EQ(parsed(std::string(kBare) + "control: {law: " + law_name(law) + "}\n").law, law);
  }
  for (const Integrator method : kIntegrators) {
    EXPECT_EQ(
        parsed(std::string(kBare) + "integration: {method: " + integrator_name(method) + "}\n")
            .integrator,
        method);
  }
  for (const Mode mode : kModes) {
    EXPECT_EQ(
        parsed(std::string(kBare) + "runtime: {mode: " + mode_name(mode) + "}\n").runtime.mode,
        mode);
    EXPECT_EQ(parse_mode(mode_name(mode), "--mode"), mode);
  }
  EXPECT_MESSAGE_HAS(error_of(std::string(kBare) + "runtime: {mode: fast}\n"),
                     "runtime.mode: must be one of lockstep | realtime (got 'fast')");
  try {
    parse_mode("fast", "--mode");
    ADD_FAILURE() << "no error for an unknown mode";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--mode: unknown mode 'fast' (lockstep or realtime)");
  }
}

}  // namespace
}  // namespace sextant
