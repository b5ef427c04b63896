#pragma once
// The in-process reference simulator: N AgentControllers feeding the step loop by function
// calls. `sextant sim` runs it; the distributed runtime runs the same StepLoop.

#include <string>
#include <vector>

#include "sextant/model/step_loop.h"

namespace sextant {

/// Commands of every agent for a world's current state: sense -> AgentController::command.
std::vector<Twist> command_all(const WorldModel& world,
                               const std::vector<AgentController>& controllers);

/// The controllers of every agent of a scenario as a CommandSource: the commands of a round
/// are computed in process from the round's sensing (only for agents whose answer gets
/// through, as over DDS).
class ControllerCommands : public CommandSource {
 public:
  ControllerCommands(const Scenario& scenario, const StepLoop& loop);
  bool commands(const Round& round, std::vector<Twist>& commands) override;

 private:
  const StepLoop& loop_;
  std::vector<AgentController> controllers_;
  // Kept from round to round so that a round allocates nothing: agent i's measurements (one
  // buffer each, as the number of neighbours differs), and the intermediate values.
  std::vector<std::vector<NeighbourMeasurement>> sensed_;
  SenseWorkspace sense_workspace_;
  LawWorkspace law_workspace_;
};

/// Runs a scenario to its duration with the scenario's integrator, applying its scripted
/// faults to the commands of every step (FaultInjector); their events go to `events`. Throws
/// InputError for faults with the rk4 integrator (check_faults_supported).
SimulationResult simulate(const Scenario& scenario, const StepObserver& observer,
                          const FaultEventSink& events = nullptr);

/// A simulation recorded into a run directory.
struct RecordedSimulation {
  nlohmann::json summary;  // summary.json's content
  bool diverged = false;
};

/// The reference run of `sextant sim` (and of `campaign`'s variants and the Python module's
/// simulate): simulate() recorded into `out` by a RunRecorder in mode "sim" (trajectory.csv,
/// errors.csv, events.jsonl, summary.json, and run.mcap unless `mcap` is false). `observer`
/// (may be empty) is told of every step after the recorder (progress lines); returning false
/// stops the run there, recorded so far. Throws InputError for faults with the rk4 integrator
/// or an `out` that cannot be written.
RecordedSimulation record_simulation(const Scenario& scenario, const std::string& out,
                                     const StepObserver& observer = nullptr, bool mcap = true);

}  // namespace sextant
