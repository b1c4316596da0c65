// `dem analyze macro RUN_DIR`: the stress-strain plot of a triaxial run (Fig. 4 of the
// paper) from its macro.csv, drawn by tools/plot_macro.py (matplotlib).
#pragma once
#include <string>
#include <vector>

namespace dem::cli {

/// Runs /usr/bin/python3 DEM_TOOLS_DIR/<script> args...; returns its exit status (127 if
/// python cannot be started).
int run_python_script(const std::string& script, const std::vector<std::string>& script_args);

/// Runs the plot script on the run folders; returns its exit status.
int cmd_analyze_macro(const std::vector<std::string>& runs, const std::string& out,
                      const std::string& paper);

}  // namespace dem::cli
