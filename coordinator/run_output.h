#pragma once
// What `sim` and `run` share after a run: the picture, the exit code, the console summary.

#include <nlohmann/json.hpp>
#include <string>

namespace sextant::cli {

/// Draws DIR/run.png from DIR/trajectory.csv and summary.json with coordinator/plot_run.py.
/// Returns false (with a warning) when python3 or matplotlib is missing; never throws.
bool draw_run(const std::string& out_dir, const std::string& scenario_path);

/// One line for the console: converged or not, errors, drifts.
std::string summary_line(const nlohmann::json& summary);

/// Sanitised stem of an output path argument for messages.
std::string default_out_dir(const std::string& scenario_path, const std::string& command);

}  // namespace sextant::cli
