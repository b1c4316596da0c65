#include "dem/scene/outputs.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "dem/membrane/membrane.hpp"
#include "dem/scene/toml_reader.hpp"
#include "dem/state_io.hpp"

namespace dem::scene {

namespace fs = std::filesystem;

void fill_frame(const Simulation& sim, dump::Frame& f) {
  const ParticleStore& p = sim.particles();
  const std::size_t nr = p.n_real;
  f.clear();
  f.step = sim.counters().step;
  f.time = sim.counters().time;
  const GhostSource* gs = sim.ghost_source();
  f.wedge_angle = gs && gs->images().n > 1 ? 2.0 * M_PI / gs->images().n : 0.0;
  for (std::size_t q = 0; q < nr; ++q) {
    f.id.push_back(p.id[q]);
    f.material.push_back(p.material[q]);
    f.x.push_back(p.x[q]), f.y.push_back(p.y[q]), f.z.push_back(p.z[q]);
    f.radius.push_back(p.radius[q]);
    f.vx.push_back(p.vx[q]), f.vy.push_back(p.vy[q]), f.vz.push_back(p.vz[q]);
    f.wx.push_back(p.wx[q]), f.wy.push_back(p.wy[q]), f.wz.push_back(p.wz[q]);
    f.rotx.push_back(p.rotx[q]), f.roty.push_back(p.roty[q]), f.rotz.push_back(p.rotz[q]);
  }
  const PairList& pl = sim.pairs();
  for (std::size_t k = 0; k < pl.size(); ++k) {
    // Two real spheres are written in the history key's order (the lower id first, as the
    // pair list had them before 18 December 2026), so that a contact keeps its orientation
    // from frame to frame whatever the spheres' order in the arrays.
    std::int32_t i = pl.i[k], j = pl.j[k];
    double sign = 1.0;
    if (std::size_t(j) < nr && !sim.key_first(i, j)) {
      std::swap(i, j);
      sign = -1.0;
    }
    const Vec3 l(p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]);
    const double r = l.norm(), delta = p.radius[i] + p.radius[j] - r;
    if (!(delta > 0.0)) continue;
    const Vec3 n = l / r;
    const Vec3 force = sign * Vec3(pl.fx[k], pl.fy[k], pl.fz[k]);
    const Vec3 fn = force.dot(n) * n, ft = force - fn;
    const Vec3 cp = Vec3(p.x[i], p.y[i], p.z[i]) - (p.radius[i] - 0.5 * delta) * n;
    f.c_id1.push_back(p.id[i]);
    f.c_id2.push_back(p.id[j]);
    f.c_image.push_back(std::size_t(j) >= nr ? p.ghost_image[j - nr] : 0);
    f.c_overlap.push_back(delta);
    f.c_fnx.push_back(fn.x()), f.c_fny.push_back(fn.y()), f.c_fnz.push_back(fn.z());
    f.c_ftx.push_back(ft.x()), f.c_fty.push_back(ft.y()), f.c_ftz.push_back(ft.z());
    f.c_bx.push_back(l.x()), f.c_by.push_back(l.y()), f.c_bz.push_back(l.z());
    f.c_px.push_back(cp.x()), f.c_py.push_back(cp.y()), f.c_pz.push_back(cp.z());
  }
  for (const auto& w : sim.walls) {
    f.wall_name.push_back(w.name);
    f.wall_px.push_back(w.point.x()), f.wall_py.push_back(w.point.y());
    f.wall_pz.push_back(w.point.z());
    f.wall_nx.push_back(w.normal.x()), f.wall_ny.push_back(w.normal.y());
    f.wall_nz.push_back(w.normal.z());
    f.wall_fx.push_back(w.force.x()), f.wall_fy.push_back(w.force.y());
    f.wall_fz.push_back(w.force.z());
    f.wall_tx.push_back(w.torque.x()), f.wall_ty.push_back(w.torque.y());
    f.wall_tz.push_back(w.torque.z());
  }
}

double mean_stress(const Scene& scene) {
  const Simulation& sim = scene.sim;
  // A triaxial scene's platens enclose no volume by themselves: its specimen is the volume
  // inside the membrane's envelope (SpecimenState).
  if (scene.triaxial) return scene.triaxial->measure(sim).mean_stress;
  const double v = sim.wall_enclosed_volume();
  if (!(v > 0.0)) return 0.0;
  return sim.contact_virial().trace() / (3.0 * v);
}

double contacts_per_particle(const Simulation& sim) {
  const std::size_t n = sim.particles().size();
  double weight = 0.0;  // spheres on a wedge's axis count 1/n
  for (std::size_t q = 0; q < n; ++q) weight += sim.particle_weight(q);
  return n ? 2.0 * sim.contact_count() / weight : 0.0;
}

void prepare_output_dir(const std::string& dir, bool overwrite) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw InputError(dir + ": exists and is not a folder");
    if (!fs::is_empty(dir, ec) && !overwrite)
      throw InputError(dir +
                       ": output folder exists and is not empty; choose another --out "
                       "or pass --overwrite");
    if (overwrite)
      for (const std::string& f : Outputs::file_names()) fs::remove(fs::path(dir) / f, ec);
  }
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create output folder: " + ec.message());
}

const std::vector<std::string>& Outputs::file_names() {
  static const std::vector<std::string> names = {
      "timeseries.csv", "dump.bin",           "summary.json",      "membrane.csv",
      "macro.csv",      "membrane_cells.csv", "stress_strain.png", "checkpoint.bin"};
  return names;
}

std::string Outputs::path(const char* name) const {
  return (fs::path(dir_) / name).string();
}

Outputs::Outputs(const Scene& scene, std::string dir, bool resume)
    : cfg_(scene.output), dir_(std::move(dir)), membrane_(scene.membrane) {
  const Simulation& sim = scene.sim;
  if (resume) return;  // load_state() reopens the files
  if (cfg_.timeseries_interval > 0) {
    const std::string path = (fs::path(dir_) / "timeseries.csv").string();
    ts_ = std::fopen(path.c_str(), "w");
    if (!ts_) throw InputError(path + ": cannot create");
    std::fprintf(ts_,
                 "step,time_s,kinetic_translational_J,kinetic_rotational_J,elastic_J,contacts");
    for (const auto& w : sim.walls)
      std::fprintf(ts_, ",%s_fx_N,%s_fy_N,%s_fz_N", w.name.c_str(), w.name.c_str(), w.name.c_str());
    if (membrane_)
      std::fprintf(ts_,
                   ",membrane_spheres,membrane_coverage_error,membrane_force_N,"
                   "radial_stress_Pa,confining_pressure_Pa,carried_stress_Pa");
    std::fprintf(ts_, "\n");
  }
  if (cfg_.dump_interval > 0) {
    dump_ = std::make_unique<dump::Writer>();
    dump_->open((fs::path(dir_) / "dump.bin").string());
  }
}

Outputs::~Outputs() {
  // A destructor must not throw: an error here was already reported by close() on the
  // normal path; on an unwinding path the original error is the one to report.
  try {
    close();
  } catch (...) {
  }
}

void Outputs::write_timeseries_row(const Simulation& sim) {
  if (!ts_) return;
  std::fprintf(ts_, "%llu,%.10e,%.10e,%.10e,%.10e,%.1f",
               static_cast<unsigned long long>(sim.counters().step), sim.counters().time,
               sim.kinetic_energy_translational(), sim.kinetic_energy_rotational(),
               sim.elastic_energy(), sim.contact_count());
  for (const auto& w : sim.walls)
    std::fprintf(ts_, ",%.10e,%.10e,%.10e", w.force.x(), w.force.y(), w.force.z());
  if (membrane_)
    std::fprintf(ts_, ",%zu,%.3e,%.10e,%.10e,%.10e,%.10e", membrane_->sphere_count(),
                 membrane_->last_update().coverage_error, membrane_->total_force(sim),
                 membrane_->radial_stress(sim), membrane_->params().pressure,
                 membrane_->carried_stress(sim));
  std::fprintf(ts_, "\n");
  std::fflush(ts_);
}

void Outputs::write_frame(const Simulation& sim) {
  if (!dump_) return;
  fill_frame(sim, frame_);
  dump_->write(frame_);
  last_frame_step_ = sim.counters().step;
  // The membrane on S' at the latest frame (tools/plot_membrane.py draws it).
  if (membrane_) membrane_->write_cells(sim, (fs::path(dir_) / "membrane_cells.csv").string());
}

void Outputs::write_macro(const MacroRow& row) {
  if (!macro_) {
    const std::string path = (fs::path(dir_) / "macro.csv").string();
    macro_ = std::fopen(path.c_str(), "w");
    if (!macro_) throw InputError(path + ": cannot create");
    Triaxial::write_header(macro_);
  }
  Triaxial::write_row(macro_, row);
  std::fflush(macro_);
}

void Outputs::write_final(const Simulation& sim) {
  const std::uint64_t s = sim.counters().step;
  if (cfg_.timeseries_interval > 0 && s % cfg_.timeseries_interval != 0) write_timeseries_row(sim);
  if (dump_ && last_frame_step_ != s) write_frame(sim);
}

void Outputs::maybe_write(const Simulation& sim) {
  const std::uint64_t s = sim.counters().step;
  if (membrane_ && membrane_->history().size() > logged_) write_membrane_log();
  if (cfg_.timeseries_interval > 0 && s % cfg_.timeseries_interval == 0) write_timeseries_row(sim);
  if (cfg_.dump_interval > 0 && s % cfg_.dump_interval == 0) write_frame(sim);
}

void Outputs::write_membrane_log() {
  if (!membrane_) return;
  const auto& h = membrane_->history();
  if (!log_) {
    const std::string path = (fs::path(dir_) / "membrane.csv").string();
    log_ = std::fopen(path.c_str(), "w");
    if (!log_) throw InputError(path + ": cannot create");
    std::fprintf(log_,
                 "step,trigger,membrane_spheres,radius_m,coverage_error,"
                 "carried_stress_before_Pa,confining_pressure_Pa\n");
  }
  for (; logged_ < h.size(); ++logged_) {
    const auto& u = h[logged_];
    std::fprintf(log_, "%llu,%s,%zu,%.10e,%.3e,%.10e,%.10e\n", (unsigned long long)u.step,
                 u.trigger.c_str(), u.spheres, u.radius, u.coverage_error, u.carried_stress,
                 membrane_->params().pressure);
  }
  std::fflush(log_);
}

namespace {

long flushed_length(std::FILE* f) {
  if (!f) return 0;
  std::fflush(f);
  return std::ftell(f);
}

void sync_file(std::FILE* f) {
  if (f && std::fflush(f) == 0) ::fsync(::fileno(f));
}

// Cuts a file back to `length` bytes and opens it to append; 0: not written yet.
std::FILE* reopen_cut(const std::string& path, long length) {
  if (length == 0) return nullptr;
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec)
    throw InputError(path + ": missing; the checkpoint needs its first " + std::to_string(length) +
                     " bytes");
  if (size < std::uintmax_t(length))
    throw InputError(path + ": has " + std::to_string(size) + " bytes, the checkpoint needs " +
                     std::to_string(length) + "; it is not the file the checkpoint saw");
  fs::resize_file(path, std::uintmax_t(length), ec);
  if (ec) throw InputError(path + ": cannot cut back to the checkpoint: " + ec.message());
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (!f) throw InputError(path + ": cannot open to append");
  return f;
}

}  // namespace

void Outputs::sync() {
  sync_file(ts_);
  sync_file(log_);
  sync_file(macro_);
  // dump frames are fsynced as they are written
}

void Outputs::save_state(cereal::BinaryOutputArchive& ar) const {
  const std::uint64_t dump_bytes = dump_ ? dump_->bytes_written() : 0;
  const std::uint64_t dump_frames = dump_ ? dump_->frames_written() : 0;
  ar(flushed_length(ts_), flushed_length(log_), flushed_length(macro_), dump_bytes, dump_frames);
  ar(logged_, last_frame_step_);
}

void Outputs::load_state(cereal::BinaryInputArchive& ar) {
  close();
  long ts = 0, log = 0, macro = 0;
  std::uint64_t dump_bytes = 0, dump_frames = 0;
  ar(ts, log, macro, dump_bytes, dump_frames);
  ar(logged_, last_frame_step_);
  ts_ = reopen_cut(path("timeseries.csv"), ts);
  log_ = reopen_cut(path("membrane.csv"), log);
  macro_ = reopen_cut(path("macro.csv"), macro);
  if ((cfg_.timeseries_interval > 0) != (ts_ != nullptr))
    throw InputError(path("timeseries.csv") +
                     ": the scene and the checkpoint disagree on the time series");
  if ((cfg_.dump_interval > 0) != (dump_bytes > 0))
    throw InputError(path("dump.bin") + ": the scene and the checkpoint disagree on dumps");
  if (dump_bytes > 0) {
    dump_ = std::make_unique<dump::Writer>();
    try {
      dump_->open_append(path("dump.bin"), dump_bytes, dump_frames);
    } catch (const std::runtime_error& e) {
      throw InputError(e.what());
    }
  }
}

void Outputs::close() {
  if (ts_) std::fclose(ts_);
  ts_ = nullptr;
  if (log_) std::fclose(log_);
  log_ = nullptr;
  if (macro_) std::fclose(macro_);
  macro_ = nullptr;
  if (dump_) dump_->close();
}

}  // namespace dem::scene
