// sextant: the user's CLI. Wiring only: each command is in its own cmd_*.cpp.
#include "cli.h"
#include "sextant/app/main.h"

int main(int argc, char** argv) {
  CLI::App cli{"sextant: bearing-only formation control (Zhao & Zelazo 2016; Tron et al.)",
               "sextant"};
  cli.require_subcommand(1);
  sextant::cli::Context context;
  sextant::cli::add_analyze(cli, context);
  sextant::cli::add_sim(cli, context);
  sextant::cli::add_plot(cli, context);
  sextant::cli::add_campaign(cli, context);
  sextant::cli::add_generate(cli, context);
  sextant::cli::add_bench(cli, context);
#ifdef SEXTANT_HAVE_DDS
  sextant::cli::add_run(cli, context);
  sextant::cli::add_monitor(cli, context);
  sextant::cli::add_security(cli, context);
#endif
  sextant::cli::add_completion(cli, context);
  // The sub-commands run in their parse callbacks: app::run maps what they throw.
  return sextant::app::run(cli, argc, argv, [&] { return context.exit_code; });
}
