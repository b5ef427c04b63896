// `sextant sim SCENARIO --out DIR`: the in-process reference simulation (no DDS).

#include <iostream>

#include "cli.h"
#include "rigidity_gate.h"
#include "run_options.h"
#include "run_output.h"
#include "sextant/app/progress.h"
#include "sextant/model/record.h"
#include "sextant/formats/scenario_file.h"
#include "sextant/model/faults.h"
#include "sextant/model/simulator.h"

namespace sextant::cli {

SimOutcome run_sim(const Scenario& scenario, const std::string& out,
                   const app::ProgressOptions& progress_options, bool mcap) {
  RecorderOptions recording;
  recording.mcap = mcap;
  RunRecorder recorder(scenario, out, "sim", recording);
  const long steps = scenario.steps();
  recorder.event({{"event", "start"}, {"mode", "sim"}, {"agents", scenario.agents()},
                  {"steps", steps}},
                 0.0);
  const app::StepProgress progress(steps, progress_options);
  // simulate(), with the loop at hand: the recorder takes the smallest distance between two
  // agents of each step from the loop's health check instead of computing it again.
  const StepLoop* running = nullptr;  // set before the loop runs
  StepLoop loop(
      scenario, [&](nlohmann::json line, double t) { recorder.event(std::move(line), t); },
      {[&](long step, double t, const WorldState& state) {
         recorder.observe(step, t, state, step == steps, running->min_distance());
         if (progress.due(step)) {
           const FormationErrors e = formation_errors(scenario, state);
           progress.report(step, t, e.bearing, e.sync);
         }
         return true;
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
  SimOutcome outcome;
  outcome.summary = recorder.finish(result.final_state, result.steps, extra);
  outcome.exit_code = result.diverged ? 1 : 0;
  return outcome;
}

void add_sim(CLI::App& app, Context& context) {
  struct Options : RunOutputOptions {
    std::string scenario;
    std::string out;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sim = app.add_subcommand(
      "sim", "Run a scenario in-process (the reference simulation; no DDS) and write "
             "trajectory.csv, errors.csv, summary.json, events.jsonl, run.mcap and run.png (or "
             "run.svg) into --out");
  sim->add_option("scenario", options->scenario, "Scenario file (YAML)")->required();
  sim->add_option("--out", options->out, "Output directory (default out/<scenario>-sim)");
  add_run_output_options(*sim, *options, Command::kSim);
  sim->callback([options, &context] {
    const Scenario scenario = load_scenario(options->scenario);
    check_faults_supported(scenario);  // before anything is written into --out
    require_rigid_target(scenario.formation, options->allow_flexible);
    warn_unless_assumption_2(scenario);
    const std::string out =
        options->out.empty() ? default_out_dir(options->scenario, "sim") : options->out;
    prepare_out_dir(out);
    const SimOutcome outcome = run_sim(scenario, out, options->progress(), !options->no_mcap);
    if (!options->no_plot) draw_run(out, options->scenario, options->format);
    std::cout << final_line(outcome.summary, out) << std::endl;
    context.exit_code = outcome.exit_code;
  });
}

}  // namespace sextant::cli
