// libFuzzer target: the particle-file reader ("x y z r [vx vy vz [wx wy wz]]" lines).
#include <cstdint>
#include <exception>

#include "dem/scene/particle_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dem::fuzz::write_input("particles.xyzr", data, size);
  try {
    (void)dem::scene::read_particle_file(path);
  } catch (const std::exception&) {
  }
  return 0;
}
