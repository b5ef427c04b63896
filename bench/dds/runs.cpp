// `sextant run` of the benchmark formation, for the families that time the runtime itself
// (dds_bench.h).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "dds_bench.h"

namespace dds_bench {
namespace {

std::string formation_scenario(int n, long steps) {
  std::mt19937 rng(1234 + n);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::ostringstream out;
  out.precision(17);
  out << "name: bench-" << n << "\nformation:\n  dimension: 3\n  positions:\n";
  for (int i = 0; i < n; ++i) {
    out << "    - [" << unit(rng) << ", " << unit(rng) << ", " << unit(rng) << "]\n";
  }
  out << "  edges: [";
  bool first = true;
  for (int i = 1; i < n; ++i) {
    // Two bearings already fix a new point; the third makes it robust.
    for (int j = std::max(0, i - 3); j < i; ++j) {
      out << (first ? "" : ", ") << "[" << j << ", " << i << "]";
      first = false;
    }
  }
  out << "]\ncontrol: {law: frameless, gain: 1.0}\n"
      << "initial:\n  positions: {random: {seed: 7, spread: 2.0}}\n"
      << "  orientations: {random: {seed: 8, max_angle_deg: 60}}\n"
      << "integration: {dt: 0.01, duration: " << steps * 0.01 << "}\n";
  return out.str();
}

}  // namespace

FormationDir::FormationDir(const std::string& name, int n, long steps)
    : dir_((std::filesystem::temp_directory_path() /
            ("sextant-" + name + "-" + std::to_string(::getpid())))
               .string()),
      scenario_(dir_ + "/formation-" + std::to_string(n) + ".yaml") {
  std::filesystem::create_directories(dir_);
  std::ofstream(scenario_) << formation_scenario(n, steps);
}

FormationDir::~FormationDir() {
  std::error_code error;
  std::filesystem::remove_all(dir_, error);
}

bool run_formation(benchmark::State& state, const FormationDir& files, int n,
                   const std::string& options, RunNumbers& numbers) {
  const std::string out = files.dir() + "/run-" + std::to_string(n);
  const std::string command = std::string("'") + SEXTANT_CLI + "' run '" + files.scenario() +
                              "' --out '" + out + "' --quiet --no-plot --domain " +
                              std::to_string(bench_domain() + 1) + options + " > '" +
                              files.dir() + "/run.log' 2>&1";
  const auto started = std::chrono::steady_clock::now();
  if (std::system(command.c_str()) != 0) {
    state.SkipWithError(("sextant run failed; see " + files.dir() + "/run.log").c_str());
    return false;
  }
  numbers.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::ifstream in(out + "/summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  numbers.step_us = summary.at("step_wall_us").get<double>();
  numbers.exchange_us = summary.at("exchange_us").get<double>();
  numbers.exchange_p50_us = summary.at("exchange_p50_us").get<double>();
  numbers.startup_s = summary.at("startup_s").get<double>();
  state.SetIterationTime(numbers.step_us * 1e-6);
  return true;
}

std::vector<pid_t> agent_processes(int domain) {
  std::vector<pid_t> pids;
  const std::string wanted = std::to_string(domain);
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "cmdline");
    std::vector<std::string> argv;
    for (std::string arg; std::getline(in, arg, '\0');) argv.push_back(arg);
    if (argv.empty() || std::filesystem::path(argv[0]).filename() != "sextant-agent") continue;
    for (size_t k = 0; k + 1 < argv.size(); ++k) {
      if (argv[k] == "--domain" && argv[k + 1] == wanted) pids.push_back(std::stoi(name));
    }
  }
  return pids;
}

}  // namespace dds_bench
