// libFuzzer target: the scene parser and assembly (dem run's first step). Any input must
// end in a scene or in InputError / std::exception with a message; never a crash, a
// sanitizer report or a hang.
#include <cstdint>
#include <exception>

#include "dem/scene/scene.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dem::fuzz::write_input("scene.toml", data, size);
  try {
    auto scene = dem::scene::load_scene(path);
    if (scene->sim.particles().size() <= 10000) scene->sim.initialise();
  } catch (const std::exception&) {
    // a rejected input: the message is what the user sees
  }
  return 0;
}
