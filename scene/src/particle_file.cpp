#include "dem/scene/particle_file.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/scene/toml_reader.hpp"

namespace dem::scene {

std::vector<ParticleRecord> read_particle_file(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": particle file not found");
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open particle file");
  std::vector<ParticleRecord> out;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream ss(line);
    std::vector<double> v;
    std::string tok;
    while (ss >> tok) {
      char* end = nullptr;
      const double d = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0')
        throw InputError(path + ":" + std::to_string(lineno) + ": '" + tok + "' is not a number");
      if (!std::isfinite(d))
        throw InputError(path + ":" + std::to_string(lineno) + ": value '" + tok +
                         "' is not finite");
      v.push_back(d);
    }
    if (v.empty()) continue;
    if (v.size() != 4 && v.size() != 7 && v.size() != 10)
      throw InputError(path + ":" + std::to_string(lineno) +
                       ": expected 4 (x y z r), 7 (+ vx vy vz) or 10 (+ wx wy wz) numbers, got " +
                       std::to_string(v.size()));
    if (!(v[3] > 0.0))
      throw InputError(path + ":" + std::to_string(lineno) + ": radius must be positive, got " +
                       std::to_string(v[3]));
    ParticleRecord r{Vec3(v[0], v[1], v[2]), v[3]};
    if (v.size() >= 7) r.velocity = Vec3(v[4], v[5], v[6]);
    if (v.size() == 10) r.spin = Vec3(v[7], v[8], v[9]);
    out.push_back(r);
  }
  if (out.empty()) throw InputError(path + ": particle file holds no particles");
  return out;
}

void write_particle_file(const std::string& path, const std::vector<ParticleRecord>& p,
                         const std::vector<std::string>& header) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw InputError(path + ": cannot write particle file");
  for (const auto& h : header) std::fprintf(f, "# %s\n", h.c_str());
  std::fprintf(f, "# x y z r [m]\n");
  for (const auto& r : p)
    std::fprintf(f, "%.17g %.17g %.17g %.17g\n", r.position.x(), r.position.y(), r.position.z(),
                 r.radius);
  if (std::fclose(f) != 0) throw InputError(path + ": error writing particle file");
  std::filesystem::rename(tmp, path);
}

}  // namespace dem::scene
