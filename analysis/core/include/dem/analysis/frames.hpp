// Reading dumps for the analyses: streaming frame selection, the per-frame view the
// measures share (id index, periodic-wedge weights of contacts and spheres), the platens and
// the axial strain of a frame. docs/analysis.md describes the conventions.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dem/analysis/region.hpp"
#include "dem/dump.hpp"

namespace dem::analysis {

/// Array index of each particle id of a frame.
class IdIndex {
 public:
  IdIndex() = default;
  explicit IdIndex(const dump::Frame& f);
  /// -1 when the id is not in the frame.
  std::int64_t find(std::uint64_t id) const;

 private:
  std::vector<std::int32_t> dense_;                             // ids < dense_.size()
  std::vector<std::pair<std::uint64_t, std::int32_t>> sparse_;  // sorted, for the others
};

/// One frame with what every measure needs: the array indices of each contact's spheres
/// and the periodic-wedge weights (docs/dump-format.md): a contact of a sphere on the axis
/// counts 1/n, a sphere touching its own image half way round 1/2, a sphere on the axis
/// 1/n in sums over spheres.
class FrameView {
 public:
  /// Throws std::runtime_error if a contact names a particle id the frame does not hold.
  explicit FrameView(const dump::Frame& f);

  const dump::Frame& frame() const { return *f_; }
  /// n = 2 pi / wedge_angle, or 0 without periodic images.
  int sectors() const { return sectors_; }
  std::size_t particles() const { return f_->particles(); }
  std::size_t contacts() const { return f_->contacts(); }

  Vec3 position(std::size_t i) const { return {f_->x[i], f_->y[i], f_->z[i]}; }
  /// Branch vector: from the second (image) centre to the first.
  Vec3 branch(std::size_t c) const { return {f_->c_bx[c], f_->c_by[c], f_->c_bz[c]}; }
  /// Total contact force on the first sphere (normal + tangential).
  Vec3 force(std::size_t c) const {
    return {f_->c_fnx[c] + f_->c_ftx[c], f_->c_fny[c] + f_->c_fty[c], f_->c_fnz[c] + f_->c_ftz[c]};
  }
  Vec3 normal_force(std::size_t c) const { return {f_->c_fnx[c], f_->c_fny[c], f_->c_fnz[c]}; }
  Vec3 contact_point(std::size_t c) const { return {f_->c_px[c], f_->c_py[c], f_->c_pz[c]}; }
  /// Array indices of the contact's spheres.
  std::int32_t first(std::size_t c) const { return i1_[c]; }
  std::int32_t second(std::size_t c) const { return i2_[c]; }
  /// Centre of the first sphere and of the second as the contact sees it (its image).
  Vec3 first_centre(std::size_t c) const { return position(i1_[c]); }
  Vec3 second_centre(std::size_t c) const { return position(i1_[c]) - branch(c); }

  /// Weight of a contact in sums over contacts (1, 1/2 or 1/n).
  double contact_weight(std::size_t c) const { return cw_[c]; }
  /// What the contact adds to the contact count of its first / second sphere: the weight,
  /// except for a sphere on the axis, which has a contact with every copy of a neighbour
  /// (weight x n = 1 for each listed copy).
  double end_weight_first(std::size_t c) const { return e1_[c]; }
  double end_weight_second(std::size_t c) const { return e2_[c]; }
  /// Weight of a sphere in sums over spheres (1, or 1/n on the axis).
  double particle_weight(std::size_t i) const { return pw_.empty() ? 1.0 : pw_[i]; }
  bool on_axis(std::size_t i) const { return !pw_.empty() && pw_[i] < 1.0; }

  const IdIndex& index() const { return index_; }

 private:
  const dump::Frame* f_;
  IdIndex index_;
  int sectors_ = 0;
  std::vector<std::int32_t> i1_, i2_;
  std::vector<double> cw_, e1_, e2_, pw_;
};

/// The platens: the lowest wall with normal +z and the highest with normal -z.
struct Platens {
  bool found = false;
  double bottom = 0.0, top = 0.0;
  double height() const { return top - bottom; }
};
Platens find_platens(const dump::Frame& f);
/// Lowest and highest points of the spheres (z -+ r); {0, 0} for an empty frame.
std::pair<double, double> sphere_extent_z(const dump::Frame& f);
/// The specimen's bottom and top: the platens if the dump has them, else the sphere extent.
std::pair<double, double> specimen_z_range(const dump::Frame& f);

/// Axial strain (H0 - H)/H0 of a frame from its platen gap H. H0 is the gap when
/// shearing started, taken from a triaxial run's macro.csv (height_m / (1 - axial_strain)
/// of its first row) or, without one, the gap of the first frame read.
class AxialStrain {
 public:
  /// Reads H0 from macro.csv; throws std::runtime_error naming the file on a bad file.
  static AxialStrain from_macro(const std::string& macro_csv);
  AxialStrain() = default;
  bool has_reference() const { return h0_ > 0.0; }
  double reference_height() const { return h0_; }
  const std::string& source() const { return source_; }
  /// The step of macro.csv's first row (shearing starts), -1 without macro.csv.
  long long first_step() const { return first_step_; }
  /// Sets H0 from this frame if none yet; NaN when the dump has no platens.
  double of(const dump::Frame& f);

 private:
  double h0_ = 0.0;
  long long first_step_ = -1;
  std::string source_;  // "macro.csv path" or "first frame"
};

/// Which frames to analyse, parsed from a comma-separated list (docs/analysis.md):
/// all | first | last | K (index from 0; negative from the end) | A..B (inclusive) |
/// every=N | step=S | strain=E (the frame nearest to axial strain E; of the frames from
/// AxialStrain::first_step() on, when macro.csv gives one).
class FrameSelection {
 public:
  FrameSelection() = default;  // all
  /// Throws std::invalid_argument naming the bad item.
  static FrameSelection parse(const std::string& spec);
  bool all() const { return all_; }
  /// Whether the selection needs a first pass (frame count, steps or strains).
  bool needs_first_pass() const;
  /// Resolves the selection against the frames' steps and axial strains (from a first
  /// pass), giving sorted unique indices. Throws naming an item that matches no frame.
  std::vector<std::size_t> resolve(const std::vector<std::uint64_t>& steps,
                                   const std::vector<double>& strains) const;
  const std::string& text() const { return text_; }
  /// For selections that need no first pass: is frame `index` selected (last: is_last).
  bool selected(std::size_t index, bool is_last) const;

 private:
  struct Item {
    enum Kind { first, last, index, range, every, step, strain } kind;
    long long a = 0, b = 0;
    double e = 0.0;
    std::string text;
  };
  bool all_ = true;
  std::vector<Item> items_;
  std::string text_ = "all";
};

/// Streams the selected frames of a dump: fn(frame, index) for each, one or two frames in
/// memory. A torn last frame (a run still writing, or one that crashed) ends the stream
/// with a warning on stderr; any other damage throws std::runtime_error naming the file and
/// the frame. An exception thrown by fn is rethrown with "FILE: frame K (step S): "
/// prepended. `strain` (may be null) gives the axial strains for strain= items. Returns the
/// number of frames passed to fn.
std::size_t for_each_frame(const std::string& path, const FrameSelection& sel, AxialStrain* strain,
                           const std::function<void(const dump::Frame&, std::size_t)>& fn);

}  // namespace dem::analysis
