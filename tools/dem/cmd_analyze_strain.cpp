// Registers the `dem analyze` strain measures (issue 6; being built).
#include "analysis_commands.hpp"

namespace dem::cli {

void add_strain_command(CLI::App&, Action&) {}

}  // namespace dem::cli
