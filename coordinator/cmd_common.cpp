// Helpers shared by the run commands (file name cmd_* so it is globbed into the CLI library).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "run_output.h"

namespace sextant::cli {

namespace {

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

std::string plot_script(const char* name) {
  // Installed trees may set SEXTANT_SCRIPT_DIR; the build tree uses the source folder.
  const char* env = std::getenv("SEXTANT_SCRIPT_DIR");
  return std::string(env ? env : SEXTANT_PLOT_SCRIPT_DIR) + "/" + name;
}

}  // namespace

bool draw_run(const std::string& out_dir, const std::string& scenario_path) {
  const std::string script = plot_script("plot_run.py");
  if (!std::filesystem::exists(script)) {
    spdlog::warn("plot script {} not found; no picture drawn", script);
    return false;
  }
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string command = python + " " + quoted(script) + " " + quoted(out_dir) + " " +
                              quoted(scenario_path) + " > /dev/null 2> " +
                              quoted(out_dir + "/plot.log");
  const int status = std::system(command.c_str());
  if (status != 0) {
    spdlog::warn("drawing the run failed (python3 with matplotlib needed); see {}/plot.log",
                 out_dir);
    return false;
  }
  std::filesystem::remove(out_dir + "/plot.log");
  return true;
}

bool draw_campaign(const std::string& out_dir) {
  const std::string script = plot_script("plot_campaign.py");
  if (!std::filesystem::exists(script)) {
    spdlog::warn("plot script {} not found; no picture drawn", script);
    return false;
  }
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string command = python + " " + quoted(script) + " " + quoted(out_dir) +
                              " > /dev/null 2> " + quoted(out_dir + "/plot.log");
  if (std::system(command.c_str()) != 0) {
    spdlog::warn("drawing the campaign failed (python3 with matplotlib needed); see {}/plot.log",
                 out_dir);
    return false;
  }
  std::filesystem::remove(out_dir + "/plot.log");
  return true;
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

std::string default_out_dir(const std::string& scenario_path, const std::string& command) {
  return "out/" + std::filesystem::path(scenario_path).stem().string() + "-" + command;
}

}  // namespace sextant::cli
