// Runs a scene: the step loop with its outputs, progress with an ETA, the timing
// breakdown at the end, and summary.json.
#pragma once
#include <cstdio>
#include <string>

#include "dem/scene/scene.hpp"

namespace dem::scene {

struct RunOptions {
  std::string out_dir;  // empty: no files at all (benchmarks)
  int threads = 0;      // 0: OpenMP's default
  bool overwrite = false;
  bool quiet = false;                     // no progress and no breakdown on the terminal
  std::string restart;                    // a checkpoint to continue from (needs out_dir)
  std::uint64_t checkpoint_interval = 0;  // steps; 0: the scene's [output] setting
  std::FILE* log = stdout;
};

struct RunResult {
  double wall_seconds = 0.0;  // the step loop, as the peers' "Loop time"
  double particle_steps_per_second = 0.0;
  double contacts_per_particle = 0.0;
  double mean_stress_pa = 0.0;
  int stop_signal = 0;  // SIGINT or SIGTERM if the run was stopped by one, else 0
};

/// Makes SIGINT and SIGTERM stop a run after the step in progress, with every output closed
/// whole and summary.json written (marked "interrupted"); a second signal kills at once.
void install_stop_handlers();

/// The output folder of a run continued from `checkpoint`: its own folder (continued in
/// place), or a new folder that receives copies of the checkpointed run's files.
void prepare_restart_dir(const std::string& checkpoint, const std::string& dir, bool overwrite);

RunResult run_scene(Scene& scene, const RunOptions& opt);

/// Writes summary.json for a finished run.
void write_summary(const std::string& path, const Scene& scene, const RunResult& r, int threads);

}  // namespace dem::scene
