#include "dem/scene/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/dump.hpp"
#include "dem/scene/outputs.hpp"
#include "dem/scene/toml_reader.hpp"
#include "dem/state_io.hpp"

namespace dem::scene {

namespace fs = std::filesystem;

template <class A>
void serialize(A& ar, CheckpointHeader& h) {
  ar(h.scene_name, h.scene_crc, h.step, h.time, h.particles);
}

namespace {

constexpr char kMagic[8] = {'D', 'E', 'M', 'C', 'K', 'P', 'T', '\0'};
constexpr std::size_t kFixed = sizeof kMagic + 4 + 4 + 8;

template <class T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class T>
T get(const std::string& s, std::size_t at) {
  T v;
  std::memcpy(&v, s.data() + at, sizeof v);
  return v;
}

void fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

std::uint32_t file_crc(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return 0;
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return dump::checksum(s.data(), s.size());
}

void write_checkpoint(const std::string& path, const Scene& scene, Outputs& out,
                      const StabilityGuard& guard) {
  out.sync();
  std::ostringstream payload;
  {
    cereal::BinaryOutputArchive ar(payload);
    CheckpointHeader h{scene.name, file_crc(scene.file), scene.sim.counters().step,
                       scene.sim.counters().time, scene.sim.particles().size()};
    ar(h);
    out.save_state(ar);
    const_cast<StabilityGuard&>(guard).state(ar);  // state() only reads when saving
    scene.sim.save_state(ar);
  }
  const std::string body = payload.str();
  std::string head(kMagic, sizeof kMagic);
  put(head, kCheckpointVersion);
  put(head, dump::checksum(body.data(), body.size()));
  put(head, std::uint64_t(body.size()));

  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(head.data(), std::streamsize(head.size()));
    f.write(body.data(), std::streamsize(body.size()));
    f.close();
    if (!f) throw InputError(tmp + ": cannot write checkpoint");
  }
  fsync_path(tmp, O_RDONLY);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot replace checkpoint: " + ec.message());
  fsync_path(fs::path(path).parent_path().empty() ? "." : fs::path(path).parent_path().string(),
             O_RDONLY | O_DIRECTORY);
}

Checkpoint::Checkpoint(const std::string& path) : path_(path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open checkpoint");
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (s.size() < kFixed || std::memcmp(s.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(path + ": not a dem checkpoint (bad magic or shorter than its header)");
  const auto version = get<std::uint32_t>(s, 8);
  if (version != kCheckpointVersion)
    throw InputError(path + ": checkpoint format version " + std::to_string(version) +
                     ", this dem reads version " + std::to_string(kCheckpointVersion));
  const auto crc = get<std::uint32_t>(s, 12);
  const auto length = get<std::uint64_t>(s, 16);
  if (s.size() - kFixed != length)
    throw InputError(path + ": checkpoint is torn: " + std::to_string(s.size() - kFixed) +
                     " payload bytes, its header says " + std::to_string(length));
  payload_ = s.substr(kFixed);
  if (dump::checksum(payload_.data(), payload_.size()) != crc)
    throw InputError(path + ": checkpoint is corrupt (CRC-32 mismatch)");
  std::istringstream is(payload_);
  try {
    cereal::BinaryInputArchive ar(is);
    ar(header_);
  } catch (const std::exception& e) {
    throw InputError(path + ": checkpoint header unreadable: " + e.what());
  }
}

void Checkpoint::apply(Scene& scene, Outputs& out, StabilityGuard& guard) const {
  if (header_.particles != scene.sim.particles().size())
    throw InputError(path_ + ": checkpoint of " + std::to_string(header_.particles) +
                     " particles, the scene has " + std::to_string(scene.sim.particles().size()));
  std::istringstream is(payload_);
  try {
    cereal::BinaryInputArchive ar(is);
    CheckpointHeader h;
    ar(h);
    out.load_state(ar);
    guard.state(ar);
    scene.sim.load_state(ar);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path_ + ": " + e.what());
  }
}

}  // namespace dem::scene
