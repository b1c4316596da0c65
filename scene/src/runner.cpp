#include "dem/scene/runner.hpp"

#include <omp.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "dem/scene/checkpoint.hpp"
#include "dem/scene/outputs.hpp"
#include "dem/scene/toml_reader.hpp"
#include "dem/scene/triaxial.hpp"

namespace dem::scene {

namespace fs = std::filesystem;

namespace {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long t = long(s + 0.5);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

class Progress {
 public:
  Progress(std::FILE* out, std::uint64_t first, std::uint64_t total, double interval, bool quiet)
      : out_(out), total_(total), interval_(interval), quiet_(quiet), first_(first) {
    stage_steps_ = first;
    tty_ = out && isatty(fileno(out));
    if (tty_) interval_ = 0.5;
    start_ = last_ = stage_start_ = clock::now();
  }
  void update(std::uint64_t done, std::size_t n) {
    if (quiet_ || !out_) return;
    const auto now = clock::now();
    if (std::chrono::duration<double>(now - last_).count() < interval_ && done < total_) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double frac = total_ ? double(done) / double(total_) : 1.0;
    const double run = double(done - first_);  // steps of this run (after a restart)
    const double eta = done > first_ ? el * (double(total_ - done) / run) : NAN;
    const double rate = el > 0 ? run * double(n) / el : 0.0;
    std::fprintf(out_, "%sstep %llu/%llu (%5.1f%%)  elapsed %s  ETA %s  %.3g particle-steps/s%s",
                 tty_ ? "\r" : "", (unsigned long long)done, (unsigned long long)total_,
                 100.0 * frac, format_duration(el).c_str(), format_duration(eta).c_str(), rate,
                 tty_ ? "   " : "\n");
    std::fflush(out_);
  }
  /// A staged run: `fraction` of the current stage (or of its part `eta_of`, which starts
  /// with it) done, whose elapsed time gives the ETA, with a label for the stage.
  void update_stage(std::uint64_t done, std::size_t n, double fraction, const std::string& label,
                    bool new_stage, const char* eta_of) {
    if (quiet_ || !out_) return;
    const auto now = clock::now();
    if (new_stage) stage_start_ = now, stage_steps_ = done;
    if (std::chrono::duration<double>(now - last_).count() < interval_) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double st = std::chrono::duration<double>(now - stage_start_).count();
    const double eta = fraction > 0 ? st * (1.0 - fraction) / fraction : NAN;
    const double rate = st > 0 ? double(done - stage_steps_) * double(n) / st : 0.0;
    std::fprintf(out_, "%sstep %llu  %s  elapsed %s  %s ETA %s  %.3g particle-steps/s%s",
                 tty_ ? "\r" : "", (unsigned long long)done, label.c_str(),
                 format_duration(el).c_str(), eta_of, format_duration(eta).c_str(), rate,
                 tty_ ? "   " : "\n");
    std::fflush(out_);
  }
  /// Ends the current progress line (before a log line, and at the end).
  void finish() {
    if (tty_ && !quiet_) std::fprintf(out_, "\n");
  }

 private:
  using clock = std::chrono::steady_clock;
  std::FILE* out_;
  std::uint64_t total_;
  double interval_;
  bool quiet_, tty_ = false;
  clock::time_point start_, last_, stage_start_;
  std::uint64_t first_ = 0, stage_steps_ = 0;
};

volatile sig_atomic_t g_stop = 0;

extern "C" void on_stop_signal(int sig) {
  if (g_stop) {  // the second one: leave now
    signal(sig, SIG_DFL);
    raise(sig);
  }
  g_stop = sig;
}

std::size_t peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return std::size_t(u.ru_maxrss) * 1024;  // Linux reports kilobytes
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o;
}

}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void prepare_restart_dir(const std::string& checkpoint, const std::string& dir, bool overwrite) {
  const fs::path src = fs::absolute(checkpoint).parent_path();
  std::error_code ec;
  if (fs::exists(dir, ec) && fs::equivalent(src, dir, ec)) return;  // continue in place
  prepare_output_dir(dir, overwrite);
  for (const std::string& name : Outputs::file_names()) {
    if (name == "summary.json" || name == "checkpoint.bin" || name == "stress_strain.png") continue;
    const fs::path from = src / name;
    if (!fs::exists(from, ec)) continue;
    fs::copy_file(from, fs::path(dir) / name, fs::copy_options::overwrite_existing, ec);
    if (ec) throw InputError(from.string() + ": cannot copy to " + dir + ": " + ec.message());
  }
}

void write_summary(const std::string& path, const Scene& scene, const RunResult& r, int threads) {
  const Simulation& sim = scene.sim;
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw InputError(path + ": cannot write");
  std::fprintf(f, "{\n  \"scene\": \"%s\",\n", json_escape(scene.name).c_str());
  std::fprintf(f, "  \"steps\": %llu,\n", (unsigned long long)sim.counters().step);
  if (r.stop_signal)
    std::fprintf(f, "  \"interrupted\": \"%s\",\n", r.stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
  std::fprintf(f, "  \"time_s\": %.10e,\n", sim.counters().time);
  std::fprintf(f, "  \"dt_s\": %.10e,\n", sim.params.dt);
  std::fprintf(f, "  \"particles\": %zu,\n", sim.particles().size());
  std::fprintf(f, "  \"ghost_particles\": %zu,\n", sim.particles().n_ghost);
  std::fprintf(f, "  \"pairs\": %zu,\n", sim.pairs().size());
  std::fprintf(f, "  \"threads\": %d,\n", threads);
  std::fprintf(f, "  \"wall_seconds\": %.6f,\n", r.wall_seconds);
  std::fprintf(f, "  \"particle_steps_per_second\": %.6e,\n", r.particle_steps_per_second);
  std::fprintf(f, "  \"neighbour_rebuilds\": %llu,\n", (unsigned long long)sim.counters().rebuilds);
  std::fprintf(f, "  \"fused_steps\": %llu,\n", (unsigned long long)sim.fused_steps());
  std::fprintf(f, "  \"bounded_skin_steps\": %llu,\n", (unsigned long long)sim.bounded_steps());
  std::fprintf(f, "  \"rotation_accumulated\": %s,\n",
               sim.params.accumulate_rotation ? "true" : "false");
  std::fprintf(f, "  \"thread_split\": [");
  const std::vector<double> split = sim.thread_split();
  for (std::size_t t = 0; t < split.size(); ++t) std::fprintf(f, "%s%.4f", t ? ", " : "", split[t]);
  std::fprintf(f, "],\n");
  std::fprintf(f, "  \"contacts_per_particle\": %.6f,\n", r.contacts_per_particle);
  std::fprintf(f, "  \"mean_stress_pa\": %.6e,\n", r.mean_stress_pa);
  const std::size_t mem = sim.memory_bytes(), n = std::max<std::size_t>(1, sim.particles().size());
  std::fprintf(f, "  \"memory_bytes\": %zu,\n", mem);
  std::fprintf(f, "  \"memory_bytes_per_particle\": %.1f,\n", double(mem) / double(n));
  std::fprintf(f, "  \"peak_rss_bytes\": %zu,\n", peak_rss_bytes());
  if (scene.triaxial) scene.triaxial->write_summary(f);
  const KernelFeatures k = sim.features();
  std::fprintf(f,
               "  \"kernel\": {\"friction\": %s, \"rotation\": %s, \"damping\": %s, "
               "\"uniform_spheres\": %s, \"one_material\": %s, \"prefetch_far\": %s},\n",
               k.friction ? "true" : "false", k.rotation ? "true" : "false",
               k.damping ? "true" : "false", sim.uniform_spheres().on ? "true" : "false",
               sim.sphere_material() >= 0 ? "true" : "false",
               sim.prefetches_far() ? "true" : "false");
  std::fprintf(f, "  \"walls\": {");
  for (std::size_t w = 0; w < sim.walls.size(); ++w) {
    const auto& wl = sim.walls[w];
    std::fprintf(
        f,
        "%s\n    \"%s\": {\"force_N\": [%.10e, %.10e, %.10e], \"point_m\": [%.10e, %.10e, %.10e]}",
        w ? "," : "", json_escape(wl.name).c_str(), wl.force.x(), wl.force.y(), wl.force.z(),
        wl.point.x(), wl.point.y(), wl.point.z());
  }
  std::fprintf(f, "%s},\n  \"timing\": {", sim.walls.empty() ? "" : "\n  ");
  for (int ph = 0; ph < int(Phase::Count); ++ph)
    std::fprintf(f, "%s\n    \"%s\": %.6f", ph ? "," : "",
                 std::string(phase_name(Phase(ph))).c_str(), sim.timers().get(Phase(ph)));
  std::fprintf(f, "\n  }\n}\n");
  if (std::fclose(f) != 0) throw InputError(tmp + ": error writing");
  fs::rename(tmp, path);
}

RunResult run_scene(Scene& scene, const RunOptions& opt) {
  Simulation& sim = scene.sim;
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  const int threads = omp_get_max_threads();
  std::FILE* log = opt.quiet ? nullptr : opt.log;

  // A checkpoint is read and verified whole before the output folder is touched.
  std::unique_ptr<Checkpoint> ckpt;
  if (!opt.restart.empty()) {
    if (opt.out_dir.empty()) throw InputError("--restart needs --out (the folder to continue in)");
    ckpt = std::make_unique<Checkpoint>(opt.restart);
    if (ckpt->header().scene_name != scene.name)
      throw InputError(opt.restart + ": checkpoint of scene '" + ckpt->header().scene_name +
                       "', not of '" + scene.name + "'");
  }
  std::unique_ptr<Outputs> out;
  if (!opt.out_dir.empty()) {
    if (ckpt)
      prepare_restart_dir(opt.restart, opt.out_dir, opt.overwrite);
    else
      prepare_output_dir(opt.out_dir, opt.overwrite);
    out = std::make_unique<Outputs>(scene, opt.out_dir, bool(ckpt));
  }
  sim.initialise();
  StabilityGuard guard(sim, scene.stability);
  if (ckpt) {
    ckpt->apply(scene, *out, guard);
    if (log) {
      std::fprintf(log, "continuing from %s at step %llu (t = %.6g s)\n", opt.restart.c_str(),
                   (unsigned long long)sim.counters().step, sim.counters().time);
      if (ckpt->header().scene_crc != file_crc(scene.file))
        std::fprintf(log,
                     "warning: %s has changed since the checkpoint was written; the run "
                     "continues with its new settings\n",
                     scene.file.c_str());
    }
  }
  if (log) {
    const double tr = sim.rayleigh_time_step();
    double vmax = 0.0;
    for (std::size_t q = 0; q < sim.particles().size(); ++q)
      vmax = std::max(
          vmax, std::hypot(sim.particles().vx[q], sim.particles().vy[q], sim.particles().vz[q]));
    for (const auto& w : sim.walls) vmax = std::max(vmax, w.velocity.norm());
    const double vref = vmax > 0 ? vmax : 1.0;
    const std::string steps = scene.triaxial && scene.steps == 0
                                  ? std::string("steps until the triaxial stages end")
                                  : std::to_string(scene.steps) + " steps";
    std::fprintf(log, "scene %s: %zu particles, %zu walls, %s, %d threads\n", scene.name.c_str(),
                 sim.particles().size(), sim.walls.size(), steps.c_str(), threads);
    std::fprintf(log,
                 "time step %.4g s = %.3f x Rayleigh step %.4g s; Hertz contact duration "
                 "%.4g s at %.3g m/s%s (%.0f steps)\n",
                 sim.params.dt, sim.params.dt / tr, tr, sim.hertz_contact_duration(vref), vref,
                 vmax > 0 ? "" : " (no speed in the scene; 1 m/s assumed)",
                 sim.hertz_contact_duration(vref) / sim.params.dt);
    const KernelFeatures k = sim.features();
    std::fprintf(log,
                 "contact kernel: Hertz-Mindlin, friction %s, rotation %s, damping %s; "
                 "gravity %s; skin %.4g m\n",
                 k.friction ? "on" : "off", k.rotation ? "on" : "off", k.damping ? "on" : "off",
                 sim.params.gravity.norm() > 0 ? "on" : "off", sim.params.skin);
    if (sim.params.local_damping > 0 || sim.params.global_damping > 0)
      std::fprintf(log, "numerical damping: local %.3g, global %.3g 1/s\n",
                   sim.params.local_damping, sim.params.global_damping);
  }
  const std::string ckpt_path = out ? (fs::path(opt.out_dir) / "checkpoint.bin").string() : "";
  const std::uint64_t ckpt_every =
      opt.checkpoint_interval ? opt.checkpoint_interval : scene.output.checkpoint_interval;
  const double ckpt_seconds = scene.output.checkpoint_seconds;
  auto last_ckpt = std::chrono::steady_clock::now();
  auto checkpoint = [&] {
    ScopedPhase sp(sim.timers(), Phase::Output);
    write_checkpoint(ckpt_path, scene, *out, guard);
    last_ckpt = std::chrono::steady_clock::now();
  };
  if (out && !ckpt) out->maybe_write(sim);
  std::uint64_t steps_done = sim.counters().step;  // > 0 when continuing from a checkpoint
  Progress progress(log, steps_done, scene.steps, scene.output.progress_seconds, opt.quiet);
  auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t first_step = steps_done;
  const std::uint64_t check = scene.stability.check_interval;
  try {
    if (check > 0) guard.check(sim);  // a bad start (deep overlaps, NaN) stops at once
    if (out && !ckpt) checkpoint();   // so that a run killed from here on can continue
    // The loop time (as the peers report it) starts here, after the start checkpoint.
    sim.timers().reset();
    t0 = std::chrono::steady_clock::now();
    Triaxial* tx = scene.triaxial.get();
    auto more = [&](std::uint64_t s) {
      if (tx) return !tx->done() && (scene.steps == 0 || s < scene.steps);
      return s < scene.steps;
    };
    Triaxial::Stage stage = tx ? tx->stage() : Triaxial::Stage::Done;
    // Without a triaxial test (which looks at every step), the steps up to the next output,
    // check or checkpoint go to Simulation::run as one call, which fuses each step's closing
    // half kick into the next step's opening one (the same results). A call is at most
    // kRunChunk steps, so that a signal or a timed checkpoint waits no longer than that.
    constexpr std::uint64_t kRunChunk = 64;
    auto steps_to_event = [&](std::uint64_t s) {
      std::uint64_t n = std::min<std::uint64_t>(kRunChunk, scene.steps - s);
      auto upto = [&](std::uint64_t every) {
        if (every > 0) n = std::min(n, every - s % every);
      };
      upto(check);
      if (out) {
        upto(scene.output.timeseries_interval);
        upto(scene.output.dump_interval);
        upto(ckpt_every);
      }
      return n;
    };
    for (; more(steps_done) && !g_stop; ++steps_done) {
      if (tx) {
        sim.step();
      } else {
        const std::uint64_t n = steps_to_event(steps_done);
        sim.run(n);
        steps_done += n - 1;  // the loop's increment adds the last
      }
      if (out) {
        ScopedPhase sp(sim.timers(), Phase::Output);
        out->maybe_write(sim);
      }
      if (check > 0 && (steps_done + 1) % check == 0) {
        ScopedPhase sp(sim.timers(), Phase::Output);
        guard.check(sim);
      }
      if (tx) {
        ScopedPhase sp(sim.timers(), Phase::Output);
        if (tx->row_due(sim)) {
          const MacroRow row = tx->row(sim);
          tx->record(row);
          if (out) out->write_macro(row);
        }
        if (tx->take_dump_request() && out) out->write_frame(sim);
        const std::string msg = tx->take_log();
        if (!msg.empty() && log) {
          progress.finish();
          std::fputs(msg.c_str(), log);
        }
        const bool new_stage = tx->stage() != stage;
        stage = tx->stage();
        progress.update_stage(steps_done + 1, sim.particles().size(), tx->progress(sim),
                              tx->status(), new_stage, tx->ramping(sim) ? "ramp" : "stage");
      } else {
        progress.update(steps_done + 1, sim.particles().size());
      }
      if (out &&
          ((ckpt_every > 0 && (steps_done + 1) % ckpt_every == 0) ||
           (ckpt_seconds > 0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - last_ckpt).count() >=
                ckpt_seconds)))
        checkpoint();
    }
  } catch (const StabilityError&) {
    // Keep what was written: close the outputs whole, then report.
    progress.finish();
    if (out) out->close();
    throw;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  RunResult r;
  r.stop_signal = g_stop;
  if (g_stop && log)
    std::fprintf(log, "stopped by %s after step %llu: outputs closed, summary written\n",
                 g_stop == SIGINT ? "SIGINT" : "SIGTERM", (unsigned long long)sim.counters().step);
  r.wall_seconds = wall;
  r.particle_steps_per_second =
      wall > 0 ? double(steps_done - first_step) * double(sim.particles().size()) / wall : 0.0;
  r.contacts_per_particle = contacts_per_particle(sim);
  r.mean_stress_pa = mean_stress(scene);
  if (log) {
    std::fprintf(log,
                 "done: %llu steps in %.3f s, %.4g particle-steps/s, %llu neighbour rebuilds\n",
                 (unsigned long long)(steps_done - first_step), wall, r.particle_steps_per_second,
                 (unsigned long long)sim.counters().rebuilds);
    std::fprintf(log, "timing breakdown:\n");
    double accounted = 0;
    for (int ph = 0; ph < int(Phase::Count); ++ph) {
      const double t = sim.timers().get(Phase(ph));
      accounted += t;
      if (t > 0)
        std::fprintf(log, "  %-18s %9.3f s  %5.1f%%\n", std::string(phase_name(Phase(ph))).c_str(),
                     t, wall > 0 ? 100.0 * t / wall : 0.0);
    }
    std::fprintf(log, "  %-18s %9.3f s  %5.1f%%\n", "other", wall - accounted,
                 wall > 0 ? 100.0 * (wall - accounted) / wall : 0.0);
    std::fprintf(log, "contacts per particle %.4f, mean stress %.5g Pa\n", r.contacts_per_particle,
                 r.mean_stress_pa);
    std::fprintf(
        log,
        "memory: %.0f bytes per particle in the engine's arrays (particles, ghosts, "
        "contacts, neighbour list); peak resident %.1f MB\n",
        double(sim.memory_bytes()) / double(std::max<std::size_t>(1, sim.particles().size())),
        double(peak_rss_bytes()) / 1e6);
    const std::vector<double> split = sim.thread_split();
    if (split.size() > 1) {
      std::fprintf(log, "spheres per thread at the end:");
      for (const double f : split) std::fprintf(log, " %.1f%%", 100.0 * f);
      std::fprintf(log, "\n");
    }
  }
  if (out) {
    // Before the final frame, which a continuation would not have written; after the loop,
    // so not in the timing breakdown (which, like wall_seconds, covers the step loop).
    write_checkpoint(ckpt_path, scene, *out, guard);
    out->write_final(sim);
    out->close();
    write_summary((fs::path(opt.out_dir) / "summary.json").string(), scene, r, threads);
  }
  return r;
}

}  // namespace dem::scene
