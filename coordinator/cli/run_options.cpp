#include "run_options.h"

namespace sextant::cli {

app::ProgressOptions ProgressFlags::progress() const {
  app::ProgressOptions options;
  options.quiet = quiet;
  options.format = json ? app::ProgressFormat::kJson : app::ProgressFormat::kText;
  return options;
}

CLI::Option* add_format_option(CLI::App& cmd, std::string& format, const std::string& what) {
  return cmd.add_option("--format", format, "Picture format, png or svg: " + what)
      ->check(CLI::IsMember({"png", "svg"}));
}

void add_quiet_flag(CLI::App& cmd, ProgressFlags& flags, const std::string& final) {
  cmd.add_flag("--quiet", flags.quiet, "Print only " + final);
}

void add_json_flag(CLI::App& cmd, ProgressFlags& flags, const std::string& lines) {
  cmd.add_flag("--json", flags.json, "Progress as JSON on stderr, " + lines + " (docs/cli.md)");
}

void add_run_output_options(CLI::App& cmd, RunOutputOptions& options, Command command) {
  const std::string picture = command == Command::kCampaign ? "campaign" : "run";
  cmd.add_flag("--allow-flexible", options.allow_flexible,
               "Run even if the target formation is not infinitesimally bearing rigid");
  cmd.add_flag("--no-plot", options.no_plot, "Do not draw " + picture + ".png (or .svg)");
  cmd.add_flag("--no-mcap", options.no_mcap,
               command == Command::kCampaign
                   ? "Do not write run.mcap into each run's directory"
                   : "Do not write run.mcap, the recording for Foxglove (docs/recording.md)");
  add_quiet_flag(cmd, options, "the final summary line");
  add_json_flag(cmd, options,
                command == Command::kCampaign
                    ? "one object per variant (variant, its values, exit_code, converged, "
                      "step = variants done, steps, t, bearing_error, sync_error, elapsed_s, "
                      "remaining_s)"
                    : "one object a line (step, steps, t, bearing_error, sync_error, "
                      "elapsed_s, remaining_s)");
  add_format_option(cmd, options.format, picture + ".png or " + picture + ".svg (default png)");
}

void add_domain_option(CLI::App& cmd, ProcessOptions& options, Command command) {
  cmd.add_option("--domain", options.domain,
                 command == Command::kCampaign
                     ? "DDS domain id for --distributed"
                     : "DDS domain id (default: SEXTANT_DOMAIN, else runtime.domain)");
}

void add_scheduling_options(CLI::App& cmd, ProcessOptions& options, Command command) {
  const bool campaign = command == Command::kCampaign;
  cmd.add_option("--scheduling", options.scheduling,
                 campaign ? "Scheduling for --distributed: auto, normal, batch (see `run --help`)"
                          : "Scheduling of the world and every agent: batch (SCHED_BATCH), "
                            "normal, or auto: batch in lockstep, normal in realtime")
      ->check(CLI::IsMember({"auto", "normal", "batch"}));
  cmd.add_option("--rt-priority", options.rt_priority,
                 campaign ? "SCHED_RR priority for --distributed (see `run --help`)"
                          : "Run the world and every agent with SCHED_RR at this priority "
                            "instead (1-99; needs root, CAP_SYS_NICE or RLIMIT_RTPRIO; 0: "
                            "--scheduling)")
      ->check(CLI::Range(0, 99));
}

}  // namespace sextant::cli
