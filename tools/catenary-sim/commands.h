// The subcommands of catenary-sim. Each adds itself to the application and returns how to
// run it once the command line has been parsed; run() returns the exit code and throws
// InputError (exit 2) on bad input.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace catenary::sim {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_modes_command(CLI::App& parent);
Command add_trip_command(CLI::App& parent);
Command add_sweep_command(CLI::App& parent);
Command add_curve_command(CLI::App& parent);
Command add_envelope_command(CLI::App& parent);

}  // namespace catenary::sim
