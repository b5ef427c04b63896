#include "sextant/model/simulator.h"

#include "sextant/model/record.h"

namespace sextant {

std::vector<Twist> command_all(const WorldModel& world,
                               const std::vector<AgentController>& controllers) {
  std::vector<Twist> commands(controllers.size());
  std::vector<NeighbourMeasurement> sensed;
  SenseWorkspace sense_workspace;
  LawWorkspace law_workspace;
  for (int i = 0; i < static_cast<int>(controllers.size()); ++i) {
    world.sense(i, sensed, sense_workspace);
    controllers[i].command(sensed, world.compass(i), law_workspace, commands[i]);
  }
  return commands;
}

ControllerCommands::ControllerCommands(const Scenario& scenario, const StepLoop& loop)
    : loop_(loop) {
  for (AgentSpec& spec : agent_specs(scenario)) controllers_.emplace_back(std::move(spec));
  sensed_.resize(controllers_.size());
}

bool ControllerCommands::commands(const Round& round, std::vector<Twist>& commands) {
  commands.resize(controllers_.size());
  for (int i = 0; i < static_cast<int>(controllers_.size()); ++i) {
    if (!loop_.answers(i)) {
      commands[i] = Twist();  // its sample would not get through: the faults decide
      continue;
    }
    round.world->sense(i, sensed_[i], sense_workspace_);
    controllers_[i].command(sensed_[i], round.world->compass(i), law_workspace_, commands[i]);
  }
  return true;
}

SimulationResult simulate(const Scenario& scenario, const StepObserver& observer,
                          const FaultEventSink& events) {
  StepLoop loop(scenario, events, {observer, nullptr, nullptr});
  ControllerCommands controllers(scenario, loop);
  run_loop(loop, controllers);
  return loop.finish();
}

RecordedSimulation record_simulation(const Scenario& scenario, const std::string& out,
                                     const StepObserver& observer, bool mcap) {
  RecorderOptions recording;
  recording.mcap = mcap;
  RunRecorder recorder(scenario, out, "sim", recording);
  const long steps = scenario.steps();
  recorder.event({{"event", "start"}, {"mode", "sim"}, {"agents", scenario.agents()},
                  {"steps", steps}},
                 0.0);
  // simulate(), with the loop at hand: the recorder takes the smallest distance between two
  // agents of each step from the loop's health check instead of computing it again.
  const StepLoop* running = nullptr;  // set before the loop runs
  StepLoop loop(
      scenario, [&](nlohmann::json line, double t) { recorder.event(std::move(line), t); },
      {[&](long step, double t, const WorldState& state) {
         recorder.observe(step, t, state, step == steps, running->min_distance());
         return observer ? observer(step, t, state) : true;
       },
       nullptr, nullptr});
  running = &loop;
  ControllerCommands controllers(scenario, loop);
  run_loop(loop, controllers);
  const SimulationResult result = loop.finish();
  if (result.diverged) {
    recorder.observe(result.steps, result.steps * scenario.dt, result.final_state, true);
    recorder.event({{"event", "diverged"}, {"step", result.steps}}, result.steps * scenario.dt);
  }
  recorder.event({{"event", "end"}, {"steps", result.steps}}, result.steps * scenario.dt);
  nlohmann::json extra = {{"diverged", result.diverged}};
  if (!result.faults.is_null()) extra["faults"] = result.faults;
  RecordedSimulation recorded;
  recorded.summary = recorder.finish(result.final_state, result.steps, extra);
  recorded.diverged = result.diverged;
  return recorded;
}

}  // namespace sextant
