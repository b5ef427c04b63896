// `sextant campaign SCENARIO --vary PATH=V1,V2,... --out DIR`: a fault, latency or noise
// campaign. Every combination of the varied values (their Cartesian product) becomes a
// scenario file DIR/variants/<k>.yaml, runs in-process (`sim`) or distributed (`run`, with
// --distributed), and adds a row to DIR/campaign.csv and DIR/campaign.json; DIR/campaign.png
// (or .svg) plots the final errors against the first varied value. Every variant is parsed and
// checked before the first one runs: a bad path or value exits 2 and nothing runs.

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <iomanip>
#include <optional>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.h"
#include "sextant/launcher/process_group.h"
#include "rigidity_gate.h"
#include "run_options.h"
#include "run_output.h"
#include "sextant/app/progress.h"
#include "sextant/base/error.h"
#include "sextant/model/faults.h"
#include "sextant/formats/scenario_file.h"

namespace sextant::cli {

namespace fs = std::filesystem;

namespace {

/// One --vary: a dotted path into the scenario YAML (list items by index, e.g.
/// faults.0.delay_ms) and the values it takes, as YAML scalars.
struct Axis {
  std::string path;
  std::vector<std::string> keys;
  std::vector<std::string> values;
};

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

Axis parse_axis(const std::string& spec) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--vary " + spec + ": expected PATH=VALUE[,VALUE...], e.g. " +
                     "faults.0.delay_ms=0,25,50");
  }
  Axis axis;
  axis.path = spec.substr(0, eq);
  axis.keys = split(axis.path, '.');
  axis.values = split(spec.substr(eq + 1), ',');
  for (const std::string& key : axis.keys) {
    if (key.empty()) throw InputError("--vary " + spec + ": empty component in " + axis.path);
  }
  for (const std::string& value : axis.values) {
    if (value.empty()) throw InputError("--vary " + spec + ": empty value");
  }
  return axis;
}

bool is_index(const std::string& key) {
  return !key.empty() && key.find_first_not_of("0123456789") == std::string::npos;
}

/// Sets `path` of `root` to the scalar `value`, creating maps on the way (a scenario may omit
/// a whole block such as noise:). A list item must exist.
void set_path(YAML::Node root, const Axis& axis, const std::string& value) {
  YAML::Node node = root;
  for (size_t k = 0; k < axis.keys.size(); ++k) {
    const std::string& key = axis.keys[k];
    const bool last = k + 1 == axis.keys.size();
    if (node.IsSequence()) {
      if (!is_index(key) || std::stoul(key) >= node.size()) {
        throw InputError("--vary " + axis.path + ": " + key + " is not an item of the list (it has " +
                         std::to_string(node.size()) + ")");
      }
      YAML::Node item = node[std::stoul(key)];
      if (last) {
        item = YAML::Load(value);
        return;
      }
      node.reset(item);
      continue;
    }
    if (node.IsScalar()) {
      throw InputError("--vary " + axis.path + ": " + axis.keys[k - 1] + " is a value, not a map");
    }
    if (last) {
      node[key] = YAML::Load(value);
      return;
    }
    YAML::Node child = node[key];
    if (!child.IsDefined() || child.IsNull()) node[key] = YAML::Node(YAML::NodeType::Map);
    node.reset(node[key]);
  }
}

struct Variant {
  std::string name;  // 000, 001, ...
  std::vector<std::string> values;  // one per axis
  fs::path file;
};

int run_distributed(const fs::path& variant, const fs::path& out, const ProcessOptions& process,
                    bool allow_flexible, bool mcap) {
  std::vector<std::string> args = {"/proc/self/exe", "run", variant.string(), "--out",
                                   out.string(), "--quiet", "--no-plot"};
  if (!mcap) args.push_back("--no-mcap");
  // The campaign checked the base's target formation (and was let through by this flag).
  if (allow_flexible) args.push_back("--allow-flexible");
  if (process.domain) args.insert(args.end(), {"--domain", std::to_string(*process.domain)});
  args.insert(args.end(), {"--scheduling", process.scheduling});
  if (process.rt_priority > 0) {
    args.insert(args.end(), {"--rt-priority", std::to_string(process.rt_priority)});
  }
  launcher::ProcessGroup children;  // ended with us (PR_SET_PDEATHSIG), like a run's processes
  return children.run("run " + variant.string(), args);
}

/// The progress line of the `done`-th of `total` variants, `v`: its values and outcome
/// (app::StepProgress adds the times).
app::ProgressDetail variant_progress(const Variant& v, size_t done, size_t total,
                                     const std::vector<Axis>& axes, int code,
                                     const nlohmann::json& summary) {
  app::ProgressDetail detail;
  std::ostringstream text;
  text << "variant " << v.name << " (" << done << "/" << total << ")";
  nlohmann::ordered_json values = nlohmann::ordered_json::object();
  for (size_t a = 0; a < axes.size(); ++a) {
    text << "  " << axes[a].path << "=" << v.values[a];
    values[axes[a].path] = v.values[a];
  }
  text << "  -> " << (summary.empty() ? "no summary" : summary_line(summary));
  detail.text = text.str();
  auto field = [&](const char* key) -> nlohmann::json {
    return summary.contains(key) ? summary[key] : nullptr;
  };
  detail.fields = {{"variant", v.name},
                   {"values", values},
                   {"exit_code", code},
                   {"converged", field("converged")},
                   {"t", field("duration")},
                   {"bearing_error", field("final_bearing_error")},
                   {"sync_error", field("final_sync_error")}};
  return detail;
}

std::string csv_field(const nlohmann::json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_null()) return "";
  return value.dump();
}

}  // namespace

void add_campaign(CLI::App& app, Context& context) {
  // allow_flexible, no_plot, quiet, json, format; domain, scheduling, rt_priority:
  // run_options.h
  struct Options : RunOutputOptions, ProcessOptions {
    std::string scenario;
    std::string out;
    std::vector<std::string> vary;
    bool distributed = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* campaign = app.add_subcommand(
      "campaign", "Run a scenario over every combination of varied fields (faults, latency, "
                  "noise, gains) and tabulate the outcomes in --out/campaign.csv");
  campaign->add_option("scenario", options->scenario, "Scenario file (YAML)")->required();
  campaign->add_option("--vary", options->vary,
                       "PATH=V1,V2,...: a dotted path into the scenario (list items by index) "
                       "and its values, e.g. faults.0.delay_ms=0,25,50 or noise.seed=1,2,3; "
                       "repeat for a Cartesian product")
      ->required();
  campaign->add_option("--out", options->out, "Output directory")->required();
  campaign->add_flag("--distributed", options->distributed,
                     "Run every variant with `sextant run` (processes over DDS) instead of "
                     "in-process `sim`");
  add_domain_option(*campaign, *options, Command::kCampaign);
  add_scheduling_options(*campaign, *options, Command::kCampaign);
  add_run_output_options(*campaign, *options, Command::kCampaign);
  campaign->callback([options, &context] {
#ifndef SEXTANT_HAVE_DDS
    if (options->distributed) {
      throw InputError("--distributed: this sextant was built without the DDS runtime "
                       "(SEXTANT_BUILD_DDS=OFF)");
    }
#endif
    const Scenario base = load_scenario(options->scenario);  // the base itself must be valid
    require_rigid_target(base.formation, options->allow_flexible);
    YAML::Node root = YAML::LoadFile(options->scenario);
    if (root["formation"].IsScalar()) {  // a formation file relative to the base scenario
      fs::path ref = root["formation"].as<std::string>();
      if (ref.is_relative()) ref = fs::absolute(fs::path(options->scenario).parent_path() / ref);
      root["formation"] = ref.string();
    }
    std::vector<Axis> axes;
    for (const std::string& spec : options->vary) axes.push_back(parse_axis(spec));
    size_t count = 1;
    for (const Axis& a : axes) count *= a.values.size();
    if (count > 10000) {
      throw InputError("--vary: " + std::to_string(count) + " combinations (at most 10000)");
    }

    // Every variant written and checked before the first runs.
    const fs::path out = options->out;
    prepare_out_dir(out.string());
    fs::create_directories(out / "variants");
    const std::string base_name = root["name"] ? root["name"].as<std::string>()
                                               : fs::path(options->scenario).stem().string();
    std::vector<Variant> variants;
    for (size_t k = 0; k < count; ++k) {
      Variant v;
      char name[16];
      std::snprintf(name, sizeof name, "%03zu", k);
      v.name = name;
      YAML::Node copy = YAML::Clone(root);
      size_t rest = k;
      for (size_t a = axes.size(); a-- > 0;) {  // the last axis varies fastest
        const std::string& value = axes[a].values[rest % axes[a].values.size()];
        rest /= axes[a].values.size();
        set_path(copy, axes[a], value);
        v.values.insert(v.values.begin(), value);
      }
      copy["name"] = base_name + "-" + v.name;
      v.file = out / "variants" / (v.name + ".yaml");
      {
        std::ofstream file(v.file);
        file << "# sextant campaign: " << options->scenario << " with";
        for (size_t a = 0; a < axes.size(); ++a) file << " " << axes[a].path << "=" << v.values[a];
        file << "\n" << YAML::Dump(copy) << "\n";
      }
      const Scenario checked = load_scenario(v.file.string());
      check_faults_supported(checked);
      variants.push_back(std::move(v));
    }

    nlohmann::json rows = nlohmann::json::array();
    std::ofstream csv(out / "campaign.csv");
    csv << "variant";
    for (const Axis& a : axes) csv << "," << a.path;
    const std::vector<std::string> metrics = {"exit_code",         "converged",
                                              "final_bearing_error", "final_sync_error",
                                              "min_distance",      "centroid_drift",
                                              "scale_drift",       "steps"};
    for (const std::string& m : metrics) csv << "," << m;
    csv << "\n";
    int failed = 0;
    app::ProgressOptions progress_options = options->progress();
    progress_options.every = 1;  // a line per variant
    const app::StepProgress progress(static_cast<long>(variants.size()), progress_options);
    for (const Variant& v : variants) {
      const fs::path run_out = out / "runs" / v.name;
      int code = 0;
      if (options->distributed) {
        code = run_distributed(v.file, run_out, *options, options->allow_flexible,
                               !options->no_mcap);
      } else {
        app::ProgressOptions silent;
        silent.quiet = true;
        code = run_sim(load_scenario(v.file.string()), run_out.string(), silent,
                       !options->no_mcap)
                   .exit_code;
      }
      nlohmann::json summary;
      if (fs::exists(run_out / "summary.json")) {
        std::ifstream in(run_out / "summary.json");
        summary = nlohmann::json::parse(in);
      }
      nlohmann::json row = {{"variant", v.name}, {"exit_code", code}};
      for (size_t a = 0; a < axes.size(); ++a) row[axes[a].path] = YAML::Load(v.values[a]).Scalar();
      for (const std::string& m : metrics) {
        if (m != "exit_code" && summary.contains(m)) row[m] = summary[m];
      }
      if (summary.contains("faults")) row["faults"] = summary["faults"];
      csv << v.name;
      for (const Axis& a : axes) csv << "," << row[a.path].get<std::string>();
      for (const std::string& m : metrics) csv << "," << (row.contains(m) ? csv_field(row[m]) : "");
      csv << "\n";
      csv.flush();
      rows.push_back(row);
      if (code != 0) ++failed;
      progress.report(static_cast<long>(rows.size()),
                      variant_progress(v, rows.size(), variants.size(), axes, code, summary));
    }
    std::ofstream(out / "campaign.json")
        << std::setw(2)
        << nlohmann::json{{"scenario", fs::absolute(options->scenario).string()},
                          {"distributed", options->distributed},
                          {"vary", options->vary},
                          {"variants", rows}}
        << "\n";
    if (!options->no_plot) draw_campaign(out.string(), options->format);
    std::cout << variants.size() << " variants, " << failed << " failed; table in "
              << (out / "campaign.csv").string() << std::endl;
    context.exit_code = failed > 0 ? 1 : 0;
  });
}

}  // namespace sextant::cli
