// The outputs of a run, each at its own interval and only those the scene names:
// timeseries.csv, dump.bin (docs/dump-format.md) and summary.json at the end.
#pragma once
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "dem/dump.hpp"
#include "dem/scene/scene.hpp"
#include "dem/scene/triaxial.hpp"

namespace dem::scene {

/// Fills a dump frame from the simulation's current state.
void fill_frame(const Simulation& sim, dump::Frame& f);

/// Mean stress p = tr(sum f (x) l)/(3V), compression positive: over the specimen inside the
/// membrane's envelope in a triaxial scene, else over the walls' box (0 if they enclose none).
double mean_stress(const Scene& scene);
double contacts_per_particle(const Simulation& sim);

/// Creates the output folder: refuses an existing non-empty one unless overwrite.
void prepare_output_dir(const std::string& dir, bool overwrite);

class Outputs {
 public:
  /// Creates the files of a new run; with `resume`, creates nothing: load_state() reopens
  /// the files of a run being continued from a checkpoint.
  Outputs(const Scene& scene, std::string dir, bool resume = false);
  ~Outputs();
  /// Writes what is due at the simulation's current step (and step 0 at the start).
  void maybe_write(const Simulation& sim);
  void write_timeseries_row(const Simulation& sim);
  void write_frame(const Simulation& sim);
  /// One row of macro.csv (a triaxial scene; the file is opened with the first row).
  void write_macro(const MacroRow& row);
  /// The last time-series row and dump frame of a run, unless the intervals just wrote them.
  void write_final(const Simulation& sim);
  void close();
  const std::string& dir() const { return dir_; }
  /// Flushes every open file and fsyncs it, so that the lengths a checkpoint records are
  /// on disk before the checkpoint is.
  void sync();
  /// Checkpoint state: the length of every file written so far and the bookkeeping of what
  /// is due. Loading cuts each file back to its length (anything written after the
  /// checkpoint, such as a torn last frame or the final frame of a stopped run, goes) and
  /// reopens it to append; throws InputError naming a file that is missing or too short.
  void save_state(cereal::BinaryOutputArchive& ar) const;
  void load_state(cereal::BinaryInputArchive& ar);
  /// The files a run folder may hold (for --overwrite and for continuing in a new folder).
  static const std::vector<std::string>& file_names();

 private:
  const OutputConfig cfg_;
  std::string dir_;
  std::FILE* ts_ = nullptr;
  std::FILE* log_ = nullptr;  // membrane.csv: one row per membrane update
  std::FILE* macro_ = nullptr;
  std::size_t logged_ = 0;
  std::shared_ptr<membrane::Membrane> membrane_;
  void write_membrane_log();
  std::unique_ptr<dump::Writer> dump_;
  dump::Frame frame_;
  std::uint64_t last_frame_step_ = ~std::uint64_t(0);
  std::string path(const char* name) const;
};

}  // namespace dem::scene
