// The `dem` command: run a scene, inspect and export dumps.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "analysis_commands.hpp"
#include "cmd_analyze.hpp"
#include "cmd_generate.hpp"
#include "commands_io.hpp"
#include "dem/scene/runner.hpp"
#include "dem/scene/scene.hpp"
#include "dem/scene/toml_reader.hpp"

namespace {

int cmd_run(const std::string& scene_file, dem::scene::RunOptions opt) {
  auto scene = dem::scene::load_scene(scene_file);
  dem::scene::install_stop_handlers();
  const dem::scene::RunResult r = dem::scene::run_scene(*scene, opt);
  return r.stop_signal ? 128 + r.stop_signal : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dem: discrete element triaxial test environment (spheres, Hertz-Mindlin)"};
  app.set_version_flag("--version", std::string("dem ") + DEM_VERSION);
  app.require_subcommand(1);

  std::string scene_file, out_dir, dump_path;
  int threads = 0;
  bool overwrite = false, quiet = false;

  auto* run = app.add_subcommand("run", "Run a scene file");
  run->add_option("SCENE", scene_file, "Scene file (TOML, docs/scene-format.md)")->required();
  run->add_option("--out", out_dir, "Output folder (refused if it exists and is not empty)");
  run->add_option("--threads", threads, "OpenMP threads (default: all cores)")
      ->check(CLI::PositiveNumber);
  run->add_flag("--overwrite", overwrite, "Allow an existing non-empty output folder");
  run->add_flag("--quiet", quiet, "No progress or timing breakdown");
  dem::scene::RunOptions run_opt;
  run->add_option("--restart", run_opt.restart,
                  "Continue from a checkpoint (RUN_DIR/checkpoint.bin); --out names the folder: "
                  "the checkpoint's own to continue in place, or a new one")
      ->check(CLI::ExistingFile);
  run->add_option("--checkpoint-every", run_opt.checkpoint_interval,
                  "Write checkpoint.bin every N steps (default: the scene's [output] "
                  "checkpoint_interval; always at the start, on SIGINT/SIGTERM and at the end)")
      ->check(CLI::PositiveNumber);

  auto* info =
      app.add_subcommand("info", "Summarise a dump (frames, counts, time range) or a checkpoint");
  info->add_option("FILE", dump_path, "Dump or checkpoint file")->required();

  auto* vtk = app.add_subcommand("export-vtk", "Write ParaView .vtp files of a dump");
  vtk->add_option("DUMP", dump_path, "Dump file")->required();
  vtk->add_option("--out", out_dir, "Output folder")->required();
  vtk->add_flag("--overwrite", overwrite, "Allow an existing non-empty output folder");

  std::string spec_file, out_file;
  auto* gen = app.add_subcommand("generate", "Generate a specimen at a target void ratio");
  gen->add_option("SPEC", spec_file, "Generation spec (TOML, docs/specimen-generation.md)")
      ->required();
  gen->add_option("--out", out_file, "Particle file to write (x y z r)")->required();
  gen->add_option("--threads", threads, "OpenMP threads (default: all cores)")
      ->check(CLI::PositiveNumber);
  gen->add_flag("--overwrite", overwrite, "Replace an existing file");

  auto* analyze = app.add_subcommand("analyze", "Analyse the outputs of a run");
  analyze->require_subcommand(1);
  std::vector<std::string> runs;
  std::string paper = "mono";
  auto* macro = analyze->add_subcommand("macro", "Stress-strain plot (Fig. 4) from macro.csv");
  macro->add_option("RUN_DIR", runs, "Output folder(s) of triaxial runs")->required();
  macro->add_option("--out", out_file, "PNG to write (default RUN_DIR/stress_strain.png)");
  macro->add_option("--paper", paper, "Paper values to mark: mono, poly or none")
      ->check(CLI::IsMember({"mono", "poly", "none"}));

  dem::cli::Action action;
  dem::cli::add_micro_commands(*analyze, action);
  dem::cli::add_strain_command(*analyze, action);

  CLI11_PARSE(app, argc, argv);
  try {
    if (*run) {
      run_opt.out_dir = out_dir;
      run_opt.threads = threads;
      run_opt.overwrite = overwrite;
      run_opt.quiet = quiet;
      return cmd_run(scene_file, run_opt);
    }
    if (action) return action();
    if (*macro) return dem::cli::cmd_analyze_macro(runs, out_file, paper);
    if (*gen) return dem::cli::cmd_generate(spec_file, out_file, threads, overwrite);
    if (*info)
      return dem::cli::is_checkpoint(dump_path) ? dem::cli::cmd_checkpoint_info(dump_path)
                                                : dem::cli::cmd_info(dump_path);
    if (*vtk) return dem::cli::cmd_export_vtk(dump_path, out_dir, overwrite);
  } catch (const dem::StabilityError& e) {
    std::fprintf(stderr, "dem: stopped: %s\n", e.what());
    return 3;
  } catch (const dem::scene::InputError& e) {
    std::fprintf(stderr, "dem: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
