#pragma once
// Formation and scenario files (DESIGN.md contracts), parsed with yaml-cpp and validated
// completely. Every violation throws InputError naming the file, the field and the value.

#include <optional>
#include <string>
#include <vector>

#include "sextant/core/control.h"
#include "sextant/core/graph.h"
#include "sextant/core/noise.h"
#include "sextant/core/rigidity.h"

namespace YAML {
class Node;
}

namespace sextant {

struct Formation {
  int dimension = 0;
  Graph graph;
  Configuration positions;  // p*: as given, or solved from bearings (centroid 0, scale 1)
  Bearings bearings;        // g*_k per edge k, as given or computed from positions
  bool from_bearings = false;
  std::string source;       // file it came from (for messages)
};

enum class Mode { kLockstep, kRealtime };
const char* mode_name(Mode mode);

enum class Integrator { kHold, kRk4 };
const char* integrator_name(Integrator integrator);

struct RuntimeOptions {
  Mode mode = Mode::kLockstep;
  double rate_hz = 100.0;          // realtime: world integration and control rate
  int domain = 0;                  // DDS domain id; overridden by CLI or SEXTANT_DOMAIN
  double step_timeout_s = 5.0;     // lockstep: wait for every command at most this long
  double max_command_age_s = 0.1;  // realtime: older commands are not applied
};

enum class FaultKind { kKill, kDrop, kDelay, kFreeze };
const char* fault_kind_name(FaultKind kind);

struct Fault {
  FaultKind kind = FaultKind::kKill;
  double at = 0.0;
  double until = 0.0;           // drop, delay, freeze
  int agent = -1;               // kill, freeze; -1 = every agent (drop, delay)
  double restart_after = -1.0;  // kill: < 0 means never restarted
  double probability = 0.0;     // drop
  double delay_ms = 0.0;        // delay
  double jitter_ms = 0.0;       // delay
  std::string topic;            // drop, delay: "sensing" or "command"
};

struct Scenario {
  std::string name;
  std::string path;
  Formation formation;
  Law law = Law::kFrameless;
  Gains gains;
  Configuration initial_positions;                 // d x n
  std::vector<Eigen::MatrixXd> initial_orientations; // R_W_Bi, d x d
  double dt = 0.01;
  double duration = 30.0;
  Integrator integrator = Integrator::kHold;
  int record_every = 1;                            // record every k-th step
  double convergence_tolerance = 1e-3;
  NoiseModel noise;
  RuntimeOptions runtime;
  std::vector<Fault> faults;

  long steps() const;
  int agents() const { return formation.graph.agents(); }
  int dimension() const { return formation.dimension; }
};

/// Reads a formation file (contract: dimension, positions | bearings, edges).
Formation load_formation(const std::string& path);
/// Parses a formation node; `file` and `prefix` (e.g. "formation.") name it in messages.
Formation parse_formation(const YAML::Node& node, const std::string& file,
                          const std::string& prefix);

/// Reads a scenario file; a formation given as a path is resolved relative to it.
Scenario load_scenario(const std::string& path);
/// Parses scenario text (for tests); `file` names it in messages and anchors relative paths.
Scenario parse_scenario_text(const std::string& text, const std::string& file);

}  // namespace sextant
