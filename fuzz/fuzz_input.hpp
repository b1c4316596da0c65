// Shared by the fuzz targets: the readers take paths, so each input is written to a file
// in a private folder (one per process) that also holds a small particle file "p.xyzr"
// for scene inputs to name.
#pragma once
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace dem::fuzz {

inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir =
      [] {
        auto d =
            std::filesystem::temp_directory_path() / ("dem-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        std::ofstream(d / "p.xyzr")
            << "0.01 0.01 0.01 0.005\n0.0205 0.01 0.01 0.005\n0.01 0.02 0.02 0.004\n";
        return d;
      }();
  return dir;
}

/// Writes the input to work_dir()/name and returns the path.
inline std::string write_input(const char* name, const std::uint8_t* data, std::size_t size) {
  const std::string path = (work_dir() / name).string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

}  // namespace dem::fuzz
