// Particle files: plain text, one sphere a line, "x y z r" with optionally "vx vy vz" and
// then "wx wy wz" (SI units); '#' starts a comment. Errors name the file and the line.
#pragma once
#include <string>
#include <vector>

#include "dem/vec3.hpp"

namespace dem::scene {

struct ParticleRecord {
  Vec3 position;
  double radius;
  Vec3 velocity = Vec3::Zero();
  Vec3 spin = Vec3::Zero();
};

std::vector<ParticleRecord> read_particle_file(const std::string& path);
/// Writes "x y z r" lines (17 digits) after the header lines (each written behind "# "),
/// to a temporary file renamed into place, so a reader never sees half a file.
void write_particle_file(const std::string& path, const std::vector<ParticleRecord>& p,
                         const std::vector<std::string>& header = {});

}  // namespace dem::scene
