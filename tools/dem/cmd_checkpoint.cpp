// `dem info CHECKPOINT`: a checkpoint's header, after verifying the file whole.
#include <cstdio>
#include <cstring>
#include <string>

#include "commands_io.hpp"
#include "dem/scene/checkpoint.hpp"

namespace dem::cli {

bool is_checkpoint(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  char m[8] = {};
  const bool yes = std::fread(m, 1, sizeof m, f) == sizeof m && std::memcmp(m, "DEMCKPT", 8) == 0;
  std::fclose(f);
  return yes;
}

int cmd_checkpoint_info(const std::string& path) {
  const scene::Checkpoint c(path);  // throws InputError naming what is wrong
  const scene::CheckpointHeader& h = c.header();
  std::printf("%s: dem checkpoint, format version %u, verified (CRC-32)\n", path.c_str(),
              static_cast<unsigned>(scene::kCheckpointVersion));
  std::printf("  scene:       %s (scene file CRC-32 %08x)\n", h.scene_name.c_str(), h.scene_crc);
  std::printf("  step:        %llu\n", static_cast<unsigned long long>(h.step));
  std::printf("  time:        %.9g s\n", h.time);
  std::printf("  particles:   %llu\n", static_cast<unsigned long long>(h.particles));
  return 0;
}

}  // namespace dem::cli
