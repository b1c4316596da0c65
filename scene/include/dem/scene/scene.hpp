// A scene: the simulation assembled from a TOML scene file (docs/scene-format.md), with
// only the parts the file names, and the outputs it asks for.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "dem/simulation.hpp"
#include "dem/stability.hpp"

namespace dem::membrane {
class Membrane;
}

namespace dem::scene {

class Triaxial;

struct OutputConfig {
  std::uint64_t timeseries_interval = 0;  // steps between time-series rows; 0: none
  std::uint64_t dump_interval = 0;        // steps between dump frames; 0: none
  double progress_seconds = 5.0;          // seconds between progress lines off a terminal
  // checkpoint.bin (docs/reliability.md): at the start, every checkpoint_interval steps
  // (0: none), every checkpoint_seconds of wall time (0: none), on SIGINT/SIGTERM and at
  // the end. Writing one changes nothing in the run.
  std::uint64_t checkpoint_interval = 0;
  double checkpoint_seconds = 300.0;
};

struct Scene {
  std::string file;  // the scene file
  std::string name;
  std::string description;
  Simulation sim;
  std::uint64_t steps = 0;
  OutputConfig output;
  double dt_rayleigh_fraction = 0.0;             // > 0 when the step was given as a fraction
  std::shared_ptr<membrane::Membrane> membrane;  // the scene's membrane, if it has one
  StabilityLimits stability;
  std::shared_ptr<Triaxial> triaxial;  // the triaxial test's stages, if the scene has one
};

/// Loads and assembles a scene; throws InputError naming file, key and line.
std::unique_ptr<Scene> load_scene(const std::string& path);

}  // namespace dem::scene
