// Helpers shared by the run commands (file name cmd_* so it is globbed into the CLI library).
#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "run_output.h"
#include "sextant/app/files.h"
#include "sextant/base/error.h"

namespace sextant::cli {

void prepare_out_dir(const std::string& out) {
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error) throw InputError(out + ": --out: cannot create the directory: " + error.message());
  if (!std::filesystem::is_directory(out, error)) {
    throw InputError(out + ": --out: not a directory");
  }
  // Writable for this process (root included: a read-only file system says no too).
  const std::string probe = out + "/.sextant-write-test";
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw InputError(out + ": --out: cannot write files there: " + std::strerror(errno));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

bool draw_run(const std::string& out_dir, const std::string& scenario_path,
              const std::string& format, const std::string& data_dir) {
  std::vector<std::string> arguments = {out_dir, scenario_path, "--format", format};
  if (!data_dir.empty()) arguments.insert(arguments.end(), {"--data", data_dir});
  return app::run_plot_script("plot_run.py", arguments, out_dir + "/plot.log");
}

bool draw_campaign(const std::string& out_dir, const std::string& format) {
  return app::run_plot_script("plot_campaign.py", {out_dir, "--format", format},
                              out_dir + "/plot.log");
}

std::string summary_line(const nlohmann::json& s) {
  std::ostringstream out;
  out << (s.value("converged", false) ? "converged" : "NOT converged") << ": "
      << s.value("steps", 0L) << " steps, bearing error " << s.value("final_bearing_error", 0.0)
      << ", sync error " << s.value("final_sync_error", 0.0) << ", centroid drift "
      << s.value("centroid_drift", 0.0) << ", scale drift " << s.value("scale_drift", 0.0)
      << ", min distance " << s.value("min_distance", 0.0);
  return out.str();
}

std::string final_line(const nlohmann::json& summary, const std::string& out_dir) {
  return summary_line(summary) + "; outputs in " + out_dir;
}

std::string default_out_dir(const std::string& scenario_path, const std::string& command) {
  return "out/" + std::filesystem::path(scenario_path).stem().string() + "-" + command;
}

}  // namespace sextant::cli
