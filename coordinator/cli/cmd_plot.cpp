// `sextant plot DIR [--scenario FILE] [--format png|svg]`: draws the picture of a run's or a
// campaign's outputs again: DIR/run.<format> of `sim` / `run`, DIR/campaign.<format> of
// `campaign`. A run's directory with run.mcap alone is enough: its rows are read back into
// trajectory.csv and errors.csv (the same bytes the run wrote) in a directory of their own.
#include <stdlib.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "run_options.h"
#include "run_output.h"
#include "sextant/base/error.h"
#include "sextant/record/mcap_reader.h"

namespace sextant::cli {

namespace fs = std::filesystem;

namespace {

/// Why `dir` is no run's output directory ("" when it is one).
std::string not_a_run(const fs::path& dir) {
  for (const char* name : {"trajectory.csv", "errors.csv", "summary.json"}) {
    if (!fs::exists(dir / name)) return std::string(name) + " is missing";
  }
  return "";
}

/// x as the run's CSVs write it: printf's %.17g (RunRecorder), "nan" for JSON's null.
void append_csv(std::string& out, const nlohmann::json& value) {
  if (!value.is_number()) {
    out += "nan";
    return;
  }
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value.get<double>(),
                               std::chars_format::general, 17);
  out.append(buffer, r.ptr);
}

/// A directory of its own, removed with it.
class TemporaryDir {
 public:
  TemporaryDir() {
    std::string pattern = (fs::temp_directory_path() / "sextant-plot-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("cannot make a temporary directory " + pattern);
    }
    path_ = pattern;
  }
  ~TemporaryDir() {
    std::error_code error;
    fs::remove_all(path_, error);
  }
  TemporaryDir(const TemporaryDir&) = delete;
  TemporaryDir& operator=(const TemporaryDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// Writes what plot_run.py reads into `data` from the recording `mcap`: trajectory.csv and
/// errors.csv from /agents and /errors (17 significant digits of the recorded doubles: the
/// run's own bytes), summary.json (DIR's, else the file's sextant.summary, else for a file cut
/// short what sextant.run says of the run), and edges.yaml, the sensing graph for the picture.
/// Returns the path of edges.yaml.
fs::path export_run(const fs::path& dir, const fs::path& mcap, const fs::path& data) {
  const record::McapReader reader(mcap.string());
  const auto errors_channel = reader.channel(record::kErrorsTopic);
  const auto agents_channel = reader.channel(record::kAgentsTopic);
  if (!errors_channel || !agents_channel) {
    throw InputError(mcap.string() + ": no /agents or /errors channel: not a run's recording");
  }
  const std::map<std::string, std::string> run = reader.metadata("sextant.run");
  auto parse = [&](std::string_view text) {
    try {
      return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(mcap.string() + ": a message is not JSON: " + e.what());
    }
  };
  std::map<std::uint64_t, nlohmann::json> times;  // log time -> t, from /errors
  std::string errors = "t,bearing_error,sync_error\n";
  reader.read({0, UINT64_MAX, {record::kErrorsTopic}}, [&](const record::McapMessage& m) {
    const nlohmann::json e = parse(m.data);
    times[m.log_time] = e.value("t", nlohmann::json());
    append_csv(errors, e.value("t", nlohmann::json()));
    errors += ',';
    append_csv(errors, e.value("bearing_error", nlohmann::json()));
    errors += ',';
    append_csv(errors, e.value("sync_error", nlohmann::json()));
    errors += '\n';
    return true;
  });
  std::ofstream(data / "errors.csv") << errors;
  std::ofstream trajectory(data / "trajectory.csv");
  trajectory << "t,agent,px,py,pz,qw,qx,qy,qz\n";
  std::string rows;
  long written = 0;
  reader.read({0, UINT64_MAX, {record::kAgentsTopic}}, [&](const record::McapMessage& m) {
    const auto t = times.find(m.log_time);
    if (t == times.end()) return true;  // a row cut off before its errors (a file cut short)
    const nlohmann::json message = parse(m.data);
    rows.clear();
    int i = 0;
    for (const nlohmann::json& pose : message.value("poses", nlohmann::json::array())) {
      append_csv(rows, t->second);
      rows += ',' + std::to_string(i++);
      const nlohmann::json& p = pose["position"];
      const nlohmann::json& q = pose["orientation"];
      for (const nlohmann::json* value : {&p["x"], &p["y"], &p["z"], &q["w"], &q["x"], &q["y"], &q["z"]}) {
        rows += ',';
        append_csv(rows, *value);
      }
      rows += '\n';
    }
    trajectory << rows;
    ++written;
    return true;
  });
  if (written == 0) throw InputError(mcap.string() + ": no recorded row");
  if (fs::exists(dir / "summary.json")) {
    fs::copy_file(dir / "summary.json", data / "summary.json");
  } else {
    std::map<std::string, std::string> summary = reader.metadata("sextant.summary");
    nlohmann::json json;
    if (summary.count("json")) {
      json = parse(summary["json"]);
    } else {
      // Cut short: no summary was written; what the run was, from its start.
      json = {{"scenario", run.count("scenario") ? run.at("scenario") : ""},
              {"mode", run.count("mode") ? run.at("mode") : ""},
              {"law", run.count("law") ? run.at("law") : ""},
              {"dimension", run.count("dimension") ? std::stoi(run.at("dimension")) : 3},
              {"converged", false}};
    }
    std::ofstream(data / "summary.json") << json.dump(2) << '\n';
  }
  const fs::path edges = data / "edges.yaml";
  std::ofstream(edges) << "formation:\n  edges: " << (run.count("edges") ? run.at("edges") : "[]")
                       << '\n';
  return edges;
}

}  // namespace

void add_plot(CLI::App& app, Context& context) {
  struct Options {
    std::string dir;
    std::string scenario;
    std::string format = "png";
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "Draw run.png from a run's trajectory.csv, errors.csv and summary.json (or from its "
      "run.mcap alone), or campaign.png from a campaign's campaign.csv");
  cmd->add_option("dir", options->dir, "Output directory of `sim`, `run` or `campaign`")
      ->required();
  cmd->add_option("--scenario", options->scenario,
                  "Scenario file for the sensing graph (default: the one in summary.json; "
                  "runs only)");
  add_format_option(*cmd, options->format,
                    "DIR/run.<format> or DIR/campaign.<format> "
                    "(default png)");
  cmd->callback([options, &context] {
    const fs::path dir = options->dir;
    const std::string& format = options->format;
    if (fs::exists(dir / "campaign.csv")) {
      if (!options->scenario.empty()) {
        throw InputError("--scenario " + options->scenario + ": " + options->dir +
                         " is a campaign's directory; --scenario is for a run's");
      }
      if (!draw_campaign(dir.string(), format)) {
        context.exit_code = 1;
        return;
      }
      std::cout << (dir / ("campaign." + format)).string() << std::endl;
      return;
    }
    if (const std::string why = not_a_run(dir); !why.empty()) {
      if (!fs::exists(dir / "run.mcap")) {
        throw InputError(options->dir + ": neither a run's output directory (" + why +
                         " and there is no run.mcap) nor a campaign's (campaign.csv is missing)");
      }
      // The recording alone: its rows, summary and graph in a directory of their own.
      const TemporaryDir data;
      const fs::path edges = export_run(dir, dir / "run.mcap", data.path());
      const std::string scenario = options->scenario.empty() ? edges.string() : options->scenario;
      if (!draw_run(dir.string(), scenario, format, data.path().string())) {
        context.exit_code = 1;
        return;
      }
      std::cout << (dir / ("run." + format)).string() << std::endl;
      return;
    }
    std::string path = options->scenario;
    if (path.empty()) {
      std::ifstream in(dir / "summary.json");
      try {
        path = nlohmann::json::parse(in).value("scenario_path", "");
      } catch (const nlohmann::json::exception& e) {
        throw InputError(options->dir + "/summary.json: malformed JSON: " + e.what());
      }
    }
    if (!draw_run(dir.string(), path, format)) {
      context.exit_code = 1;
      return;
    }
    std::cout << (dir / ("run." + format)).string() << std::endl;
  });
}

}  // namespace sextant::cli
