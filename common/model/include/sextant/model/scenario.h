#pragma once
// The model of a run: the target formation and how it is run (DESIGN.md scenario contract).
// The files are read by sextant/formats/scenario_file.h.

#include <array>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "sextant/geometry/graph.h"
#include "sextant/model/control.h"
#include "sextant/model/noise.h"
#include "sextant/rigidity/rigidity.h"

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
inline constexpr std::array<Mode, 2> kModes = {Mode::kLockstep, Mode::kRealtime};
/// The mode called `name` ("lockstep" or "realtime"); throws InputError naming `field`.
Mode parse_mode(const std::string& name, const std::string& field);

enum class Integrator { kHold, kRk4 };
const char* integrator_name(Integrator integrator);
inline constexpr std::array<Integrator, 2> kIntegrators = {Integrator::kHold, Integrator::kRk4};

struct RuntimeOptions {
  Mode mode = Mode::kLockstep;
  /// Realtime: ticks of the world's clock per wall second, one dt each; 0 (the default) is
  /// 1 / dt, so that simulated time keeps the wall clock (Scenario::realtime_rate_hz).
  double rate_hz = 0.0;
  int domain = 0;                  // DDS domain id; overridden by CLI or SEXTANT_DOMAIN
  double step_timeout_s = 5.0;     // lockstep: wait for every command at most this long
  double max_command_age_s = 0.1;  // realtime: older commands are not applied
};

enum class FaultKind { kKill, kDrop, kDelay, kFreeze };
const char* fault_kind_name(FaultKind kind);

/// Where a drop or delay fault acts: on the sensing sample or on the command of an agent.
enum class FaultTopic { kSensing, kCommand };
const char* fault_topic_name(FaultTopic topic);
inline constexpr std::array<FaultTopic, 2> kFaultTopics = {FaultTopic::kSensing,
                                                           FaultTopic::kCommand};

// Scripted faults (scenario `faults:`, docs/scenarios.md "Faults"), one type per kind, times in
// scenario seconds. A fault acts on the steps k with at <= k dt < its end.

/// `kill: agent`: from `at` the agent answers nothing; with restart_after it answers again
/// from at + restart_after, else it stays down to the end of the run.
struct KillFault {
  static constexpr FaultKind kKind = FaultKind::kKill;
  int agent = 0;
  double at = 0.0;
  std::optional<double> restart_after;
};

/// `drop: probability`: over [at, until) each sample of an agent is lost with this probability.
struct DropFault {
  static constexpr FaultKind kKind = FaultKind::kDrop;
  double at = 0.0;
  double until = 0.0;
  double probability = 0.0;
  std::optional<int> agent;  // none: every agent
  FaultTopic topic = FaultTopic::kSensing;
};

/// `delay_ms: delay_ms`: over [at, until) an agent's commands act delay_ms +- jitter_ms late
/// (a sensing delay and a command delay alike).
struct DelayFault {
  static constexpr FaultKind kKind = FaultKind::kDelay;
  double at = 0.0;
  double until = 0.0;
  double delay_ms = 0.0;
  double jitter_ms = 0.0;
  std::optional<int> agent;  // none: every agent
  FaultTopic topic = FaultTopic::kSensing;
};

/// `freeze: agent`: over [at, until) the agent's commands are ignored (it does not move).
struct FreezeFault {
  static constexpr FaultKind kKind = FaultKind::kFreeze;
  int agent = 0;
  double at = 0.0;
  double until = 0.0;
};

using Fault = std::variant<KillFault, DropFault, DelayFault, FreezeFault>;
FaultKind fault_kind(const Fault& fault);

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
  /// The realtime clock's rate: runtime.rate_hz, or 1 / dt when it is not given.
  double realtime_rate_hz() const;
  /// Simulated seconds per wall second of a realtime run at realtime_rate_hz(): 1 when the
  /// clock keeps the wall clock, rate_hz * dt otherwise.
  double realtime_factor() const { return realtime_rate_hz() * dt; }
  int agents() const { return formation.graph.agents(); }
  int dimension() const { return formation.dimension; }
};

}  // namespace sextant
