// `sextant analyze FILE [--json] [--plot OUT [--format png|svg]] [--quiet]`: rigidity of a
// formation file (docs/scenarios.md): Zhao & Zelazo's rank tests, Tron et al.'s rigid
// components and edges to add. Large frameworks get stage lines with the elapsed time (the
// analysis is one computation of unknown length, so there is no remaining time to estimate).
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli.h"
#include "run_options.h"
#include "sextant/app/files.h"
#include "sextant/app/progress.h"
#include "sextant/base/error.h"
#include "sextant/rigidity/framework_analysis.h"
#include "sextant/formats/scenario_file.h"

namespace sextant::cli {

namespace {

/// From this many agents on, `analyze` prints stage lines (always with --json).
constexpr int kStageLinesFrom = 100;

/// The file --plot OUT writes: OUT itself when it ends in .png or .svg (then that is the
/// format, and a --format that says otherwise is refused), else OUT.<format>.
std::string plot_file(const std::string& out, std::string& format, bool format_given) {
  const std::string extension = std::filesystem::path(out).extension().string();
  if (extension.empty()) return out + "." + format;
  if (extension != ".png" && extension != ".svg") {
    throw InputError("--plot " + out + ": " + extension +
                     " is not a picture format of sextant (.png or .svg)");
  }
  if (format_given && extension != "." + format) {
    throw InputError("--plot " + out + " --format " + format + ": the file's extension says " +
                     extension.substr(1));
  }
  format = extension.substr(1);
  return out;
}

// Hands the framework to plots/plot_framework.py as JSON; returns false on failure.
bool plot_framework(const Formation& f, const FrameworkAnalysis& a, const std::string& out,
                    const std::string& format) {
  nlohmann::json j = analysis_json(a);
  j["positions"] = nlohmann::json::array();
  for (Eigen::Index i = 0; i < f.positions.cols(); ++i) {
    std::vector<double> row(f.positions.col(i).data(),
                            f.positions.col(i).data() + f.positions.rows());
    j["positions"].push_back(row);
  }
  j["edge_list"] = nlohmann::json::array();
  for (const Edge& e : f.graph.edges()) j["edge_list"].push_back({e.tail, e.head});
  j["title"] = std::filesystem::path(f.source).filename().string();
  const std::string input =
      (std::filesystem::temp_directory_path() /
       ("sextant-analyze-" + std::to_string(::getpid()) + ".json"))
          .string();
  {
    std::ofstream file(input);
    file << j.dump();
  }
  const bool drawn =
      app::run_plot_script("plot_framework.py", {input, out, "--format", format}, out + ".log");
  std::filesystem::remove(input);
  return drawn;
}

}  // namespace

void add_analyze(CLI::App& app, Context& context) {
  struct Options {
    std::string file;
    bool json = false;
    std::string plot;
    double threshold = -1.0;
    double angle = -1.0;
    std::string method = "auto";
    bool no_suggest = false;
    ProgressFlags progress;  // --json is the result's and the stage lines' (run_options.h)
    std::string format = "png";
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "analyze", "Bearing rigidity of a formation file: rank test (Zhao & Zelazo Thm 4), rigid "
                 "components (Tron et al. Cor 11) and edges to add (Prop 13)");
  cmd->add_option("file", options->file, "Formation file (YAML: dimension, positions | "
                                         "bearings, edges)")->required();
  cmd->add_flag("--json", options->json,
                "Print the JSON object of docs/rigidity.md (and any stage lines as JSON "
                "on stderr: docs/cli.md)");
  cmd->add_option("--plot", options->plot,
                  "Draw the framework (components in colours, suggested edges dashed) to OUT");
  CLI::Option* format = add_format_option(
      *cmd, options->format, "of --plot OUT, unless OUT ends in .png or .svg (then OUT.<format>)");
  cmd->add_option("--sv-threshold", options->threshold,
                  "Singular values of M = D C_d U at or below this are zero (Tron et al. "
                  "Sec. VI-A; in [0, 1]); default: numerical rank tolerance");
  cmd->add_option("--angle-tolerance", options->angle,
                  "Clustering tolerance on row directions of L [rad]; default from the "
                  "singular values");
  cmd->add_option("--method", options->method, "auto | dense | sparse (null space of M)")
      ->check(CLI::IsMember({"auto", "dense", "sparse"}));
  cmd->add_flag("--no-suggest", options->no_suggest, "Do not search for edges to add");
  add_quiet_flag(*cmd, options->progress, "the report (no stage lines)");
  cmd->callback([options, format, &context] {
    std::string plot_format = options->format;
    const std::string picture =
        options->plot.empty() ? "" : plot_file(options->plot, plot_format, format->count() > 0);
    options->progress.json = options->json;
    const auto started = std::chrono::steady_clock::now();
    const Formation f = load_formation(options->file);
    const int agents = static_cast<int>(f.positions.cols());
    app::ProgressOptions stage_options = options->progress.progress();
    stage_options.quiet = stage_options.quiet || (!options->json && agents < kStageLinesFrom);
    stage_options.every = 1;
    stage_options.estimate_remaining = false;
    stage_options.started = started;
    const app::StepProgress stages(picture.empty() ? 2 : 3, stage_options);
    const int edges = f.graph.edge_count();
    stages.report(1, {"analyze: read " + f.source + ": " + std::to_string(agents) + " agents, " +
                          std::to_string(edges) + " edges; rank test, rigid components" +
                          (options->no_suggest ? "" : ", edges to add") + " ...",
                      {{"stage", "read"},
                       {"agents", agents},
                       {"edges", edges},
                       {"dimension", f.positions.rows()}}});
    AnalysisOptions analysis_options;
    ComponentOptions& c = analysis_options.enforcement.components;
    c.singular_value_threshold = options->threshold;
    c.angle_tolerance = options->angle;
    if (options->method == "dense") c.method = ComponentOptions::Method::kDense;
    if (options->method == "sparse") c.method = ComponentOptions::Method::kSparse;
    analysis_options.suggest = !options->no_suggest;
    const FrameworkAnalysis a = analyze_framework(f.graph, f.positions, f.bearings,
                                                  analysis_options);
    stages.report(2, {std::string("analyze: analysed (") + (a.sparse ? "sparse" : "dense") + ")",
                      {{"stage", "analysis"}, {"method", a.sparse ? "sparse" : "dense"}}});
    if (options->json) {
      std::cout << analysis_json(a).dump() << std::endl;
    } else {
      std::cout << f.source << ": " << analysis_report(a, f.graph);
    }
    context.exit_code = 0;  // rigid or not, the analysis itself succeeded
    if (!picture.empty()) {
      if (!plot_framework(f, a, picture, plot_format)) {
        context.exit_code = 1;
        return;
      }
      stages.report(3, {"analyze: drew " + picture, {{"stage", "plot"}, {"file", picture}}});
    }
  });
}

}  // namespace sextant::cli
