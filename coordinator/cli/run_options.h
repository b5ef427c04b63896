#pragma once
// The options `sim`, `run` and `campaign` share, each declared once here: what is checked
// before a run (--allow-flexible), what is printed (--quiet, --json), the picture (--no-plot,
// --format), the recording (--no-mcap); and for `run` and `campaign --distributed` the DDS domain and the scheduling of
// the processes. `analyze` and `plot` take --format and --quiet / --json from here too.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "sextant/app/progress.h"

namespace sextant::cli {

/// --quiet and --json: the progress lines (sextant::app::StepProgress).
struct ProgressFlags {
  bool quiet = false;
  bool json = false;
  /// As StepProgress takes them.
  app::ProgressOptions progress() const;
};

/// What `sim`, `run` and `campaign` share (a command's options derive from it).
struct RunOutputOptions : ProgressFlags {
  bool allow_flexible = false;
  bool no_plot = false;
  bool no_mcap = false;        // --no-mcap: no DIR/run.mcap (docs/recording.md)
  std::string format = "png";  // --format: of the picture
};

/// Of `run` and `campaign --distributed` (a command's options derive from it).
struct ProcessOptions {
  std::optional<int> domain;
  std::string scheduling = "auto";  // --scheduling: auto, normal, batch
  int rt_priority = 0;  // SCHED_RR priority of the world and the agents; 0: --scheduling
};

/// Which command the options are declared on (their help texts differ).
enum class Command { kSim, kRun, kCampaign };

/// --format png|svg on `cmd`; `what`: the help's name of the picture.
CLI::Option* add_format_option(CLI::App& cmd, std::string& format, const std::string& what);

/// --quiet on `cmd`; `final`: what it still prints.
void add_quiet_flag(CLI::App& cmd, ProgressFlags& flags, const std::string& final);

/// --json on `cmd`; `lines`: what its JSON lines are, e.g. "a line per variant".
void add_json_flag(CLI::App& cmd, ProgressFlags& flags, const std::string& lines);

/// --allow-flexible, --no-plot, --no-mcap, --quiet, --json, --format of `sim`, `run`,
/// `campaign`.
void add_run_output_options(CLI::App& cmd, RunOutputOptions& options, Command command);

/// --domain of `run` and `campaign` (for --distributed).
void add_domain_option(CLI::App& cmd, ProcessOptions& options, Command command);

/// --scheduling and --rt-priority of `run` and `campaign` (for --distributed).
void add_scheduling_options(CLI::App& cmd, ProcessOptions& options, Command command);

}  // namespace sextant::cli
