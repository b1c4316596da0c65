// Registers the `dem analyze` micro measures (issue 6; being built).
#include "analysis_commands.hpp"

namespace dem::cli {

void add_micro_commands(CLI::App&, Action&) {}

}  // namespace dem::cli
