// catenary-sim: runs the catenary model for design studies (docs/catenary-sim.md).
// Exit codes: 0 ok, 1 a run failed (e.g. the model diverged), 2 usage or input error.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include "commands.h"
#include "options.h"

int main(int argc, char** argv) {
  using namespace catenary::sim;
  CLI::App app{"catenary-sim: the catenary model of a multi-rope friction hoist for design studies"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("catenary-sim ") + CATENARY_VERSION);
  const Command commands[] = {add_modes_command(app), add_trip_command(app), add_sweep_command(app),
                              add_curve_command(app), add_envelope_command(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help: the help of the command asked for, on stdout
  } catch (const CLI::ParseError& e) {
    std::cerr << "catenary-sim: " << e.what() << "\nRun with --help for more information.\n";
    return kExitUsage;
  }
  for (const Command& c : commands) {
    if (!c.app->parsed()) continue;
    const std::string name = c.app->get_name();
    try {
      return c.run();
    } catch (const InputError& e) {
      std::cerr << "catenary-sim " << name << ": " << e.what() << '\n';
      return kExitUsage;
    } catch (const std::bad_alloc&) {
      std::cerr << "catenary-sim " << name << ": out of memory\n";
      return kExitRunFailed;
    } catch (const std::exception& e) {
      std::cerr << "catenary-sim " << name << ": " << e.what() << '\n';
      return kExitRunFailed;
    }
  }
  return kExitUsage;  // not reached: a subcommand is required
}
