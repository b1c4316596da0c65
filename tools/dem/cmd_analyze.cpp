#include "cmd_analyze.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "dem/scene/toml_reader.hpp"

namespace dem::cli {

int run_python_script(const std::string& script, const std::vector<std::string>& script_args) {
  std::vector<std::string> args{"/usr/bin/python3", std::string(DEM_TOOLS_DIR) + "/" + script};
  args.insert(args.end(), script_args.begin(), script_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(argv[0], argv.data());
    std::perror("dem analyze: /usr/bin/python3");
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) < 0) return 1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

int cmd_analyze_macro(const std::vector<std::string>& runs, const std::string& out,
                      const std::string& paper) {
  namespace fs = std::filesystem;
  for (const auto& r : runs)
    if (!fs::exists(fs::path(r) / "macro.csv"))
      throw scene::InputError(r + "/macro.csv: not found (the output folder of a triaxial run?)");
  std::vector<std::string> args(runs.begin(), runs.end());
  if (!out.empty()) args.insert(args.end(), {"--out", out});
  args.insert(args.end(), {"--paper", paper});
  return run_python_script("plot_macro.py", args);
}

}  // namespace dem::cli
