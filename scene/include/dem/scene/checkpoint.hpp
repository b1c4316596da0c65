// Checkpoints: the whole state of a run in one file, so that `dem run SCENE --restart FILE`
// continues it bit for bit (docs/reliability.md).
//
// File: "DEMCKPT\0", u32 format version, u32 CRC-32 of the payload, u64 payload length,
// then the payload (cereal binary, state_io.hpp): a header (scene name, CRC-32 of the scene
// file, step, time, particle count), the outputs' file lengths, the stability guard, and
// the simulation with its parts. It is written to a temporary file, fsynced and renamed
// over the last one, so a crash at any moment leaves the previous checkpoint whole.
#pragma once
#include <cstdint>
#include <string>

#include "dem/scene/scene.hpp"
#include "dem/stability.hpp"

namespace dem::scene {

class Outputs;

inline constexpr std::uint32_t kCheckpointVersion = 7;

struct CheckpointHeader {
  std::string scene_name;
  std::uint32_t scene_crc = 0;  // CRC-32 of the scene file's bytes
  std::uint64_t step = 0;
  double time = 0.0;
  std::uint64_t particles = 0;
};

/// CRC-32 of a file's bytes (0 if it cannot be read).
std::uint32_t file_crc(const std::string& path);

/// Writes the checkpoint of the run as it stands (outputs synced first).
void write_checkpoint(const std::string& path, const Scene& scene, Outputs& out,
                      const StabilityGuard& guard);

/// A checkpoint read whole and verified (magic, version, length, CRC): throws InputError
/// naming the file and what is wrong, before anything of the run is touched.
class Checkpoint {
 public:
  explicit Checkpoint(const std::string& path);
  const CheckpointHeader& header() const { return header_; }
  const std::string& path() const { return path_; }
  /// Loads the state over an initialised scene of the same structure and reopens the
  /// outputs where they stood; throws InputError if the scene does not match.
  void apply(Scene& scene, Outputs& out, StabilityGuard& guard) const;

 private:
  std::string path_;
  std::string payload_;
  CheckpointHeader header_;
};

}  // namespace dem::scene
