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
void write_particle_file(const std::string& path, const std::vector<ParticleRecord>& p);

}  // namespace dem::scene
