// The `dem analyze` measures over binary dumps (analysis/, issue 6). Each adder registers its
// subcommands under `analyze`; the chosen one sets `action`, which main() runs inside its
// error handling (so an input error gets exit status 2 and a clear message).
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace dem::cli {

using Action = std::function<int()>;

/// stress, fabric, coordination, forces, rotations, shape, info (tools/dem/cmd_analyze_micro.cpp).
void add_micro_commands(CLI::App& analyze, Action& action);
/// strain (tools/dem/cmd_analyze_strain.cpp).
void add_strain_command(CLI::App& analyze, Action& action);

}  // namespace dem::cli
