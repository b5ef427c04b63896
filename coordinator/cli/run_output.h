#pragma once
// What `sim`, `run` and `campaign` share after a run: the picture, the exit code, the console
// summary.

#include <nlohmann/json.hpp>
#include <string>

#include "sextant/app/progress.h"

namespace sextant {
struct Scenario;
}

namespace sextant::cli {

/// What `sim` writes and returns: exit code (0 done, 1 diverged) and summary.json's content.
struct SimOutcome {
  int exit_code = 0;
  nlohmann::json summary;
};

/// The in-process reference run of `sim` (and of each `campaign` variant): records into
/// `out` (trajectory.csv, summary.json, events.jsonl, errors.csv and, with `mcap`, run.mcap),
/// progress as `progress` says (app::StepProgress).
SimOutcome run_sim(const Scenario& scenario, const std::string& out,
                   const app::ProgressOptions& progress, bool mcap = true);

/// Makes the output directory `out` (and its parents) and checks that files can be written
/// there; throws InputError naming it and why not (exit 2, before anything runs).
void prepare_out_dir(const std::string& out);

/// Draws DIR/campaign.<format> (png or svg) from DIR/campaign.csv with plots/plot_campaign.py;
/// as draw_run, false with a warning when python3 or matplotlib is missing.
bool draw_campaign(const std::string& out_dir, const std::string& format);

/// Draws DIR/run.<format> (png or svg) from DIR/trajectory.csv, errors.csv and summary.json
/// (or those of `data_dir`, when given) with plots/plot_run.py. Returns false (with a warning)
/// when python3 or matplotlib is missing; never throws.
bool draw_run(const std::string& out_dir, const std::string& scenario_path,
              const std::string& format, const std::string& data_dir = "");

/// One line for the console: converged or not, errors, drifts.
std::string summary_line(const nlohmann::json& summary);

/// The last line of `sim` and `run`: summary_line and where the outputs are.
std::string final_line(const nlohmann::json& summary, const std::string& out_dir);

/// Sanitised stem of an output path argument for messages.
std::string default_out_dir(const std::string& scenario_path, const std::string& command);

}  // namespace sextant::cli
