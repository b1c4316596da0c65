// `dem info DUMP`: what a dump holds, read in one streaming pass.
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>
#include <string>

#include "commands_io.hpp"
#include "dem/dump.hpp"

namespace dem::cli {
namespace {

std::string human_bytes(std::uint64_t n) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(n);
  int u = 0;
  while (v >= 1024 && u < 4) {
    v /= 1024;
    ++u;
  }
  char s[32];
  std::snprintf(s, sizeof s, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return s;
}

// "5000", or "5000 (first frame) -> 4990 (last frame)" when they differ.
std::string range(std::size_t first, std::size_t last) {
  return first == last ? std::to_string(first)
                       : std::to_string(first) + " (first frame) -> " + std::to_string(last) +
                             " (last frame)";
}

}  // namespace

int cmd_info(const std::string& dump_path) {
  dem::dump::Summary s;
  try {
    s = dem::dump::summarize(dump_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem info: %s\n", e.what());
    return 1;
  }
  std::printf("%s: dem dump, format version %u, %s\n", s.path.c_str(),
              static_cast<unsigned>(dem::dump::kFormatVersion), human_bytes(s.file_bytes).c_str());
  std::printf("  frames:      %llu\n", static_cast<unsigned long long>(s.frames));
  if (s.frames > 0) {
    std::printf("  steps:       %llu .. %llu\n", static_cast<unsigned long long>(s.first_step),
                static_cast<unsigned long long>(s.last_step));
    std::printf("  time:        %.9g .. %.9g\n", s.first_time, s.last_time);
    std::printf("  particles:   %s\n", range(s.first_particles, s.last_particles).c_str());
    std::printf("  contacts:    %s\n", range(s.first_contacts, s.last_contacts).c_str());
    std::printf("  walls:       %zu", s.wall_names.size());
    for (std::size_t i = 0; i < s.wall_names.size(); ++i)
      std::printf("%s%s", i == 0 ? " (" : ", ", s.wall_names[i].c_str());
    std::printf("%s\n", s.wall_names.empty() ? "" : ")");
    if (s.wedge_angle != 0.0)
      std::printf("  wedge angle: %.9g rad (%.6g deg)\n", s.wedge_angle,
                  s.wedge_angle * 180.0 / std::numbers::pi);
    else
      std::printf("  wedge angle: none (no periodic images)\n");
  }
  if (s.torn_tail) {
    std::fflush(stdout);  // the warning after the summary, also when both go to one file
    std::fprintf(stderr,
                 "dem info: warning: %s\n"
                 "  (the writer crashed or is still running; the %llu frames before it are "
                 "whole)\n",
                 s.torn_message.c_str(), static_cast<unsigned long long>(s.frames));
  }
  return 0;
}

}  // namespace dem::cli
