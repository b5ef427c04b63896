// `sextant analyze FILE [--json]`: the bearing rigidity report of a formation file.
// (Basic rank report; the rigid components and suggested edges of Tron et al. extend it.)
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "sextant/core/rigidity.h"
#include "sextant/core/scenario.h"

namespace sextant::cli {

void add_analyze(CLI::App& app, Context& context) {
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("analyze", "Bearing rigidity analysis of a formation file");
  cmd->add_option("file", *file, "Formation file (YAML)")->required();
  cmd->add_flag("--json", *json, "Print one JSON object");
  cmd->callback([file, json, &context] {
    const Formation f = load_formation(*file);
    const RigidityReport r = analyze_rigidity(f.graph, f.positions);
    const nlohmann::json out = {{"agents", r.agents},
                                {"edges", r.edges},
                                {"dimension", r.dimension},
                                {"rank", r.rank},
                                {"required_rank", r.required_rank},
                                {"infinitesimally_rigid", r.infinitesimally_rigid},
                                {"globally_rigid", r.globally_rigid},
                                {"rigidity_eigenvalue", r.rigidity_eigenvalue}};
    std::cout << (*json ? out.dump() : out.dump(2)) << std::endl;
    context.exit_code = 0;
  });
}

}  // namespace sextant::cli
