// Writer: each frame is built whole in memory and handed to the OS in one write, so a
// crash can only leave a prefix of the last frame, which the reader reports as torn.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "dem/dump.hpp"
#include "wire.hpp"

namespace dem::dump {
namespace {

std::size_t count(const Frame& f, Extent e) {
  switch (e) {
    case Extent::particles:
      return f.particles();
    case Extent::contacts:
      return f.contacts();
    case Extent::walls:
      return f.walls();
  }
  return 0;
}

template <class T>
std::size_t encoded_size(const std::vector<T>& a) {
  return a.size() * sizeof(T);
}

std::size_t encoded_size(const std::vector<std::string>& a) {
  std::size_t n = 0;
  for (const auto& s : a) n += 4 + s.size();
  return n;
}

template <class T>
void put_array(std::vector<unsigned char>& out, const std::vector<T>& a) {
  wire::put(out, a.data(), a.size());
}

void put_array(std::vector<unsigned char>& out, const std::vector<std::string>& a) {
  for (const auto& s : a) {
    wire::put(out, static_cast<std::uint32_t>(s.size()));
    out.insert(out.end(), s.begin(), s.end());
  }
}

std::string errno_text() {
  return std::strerror(errno);
}

}  // namespace

Writer::~Writer() {
  if (file_) std::fclose(file_);  // errors cannot be reported from here; call close()
}

void Writer::open(const std::string& path) {
  close();
  path_ = path;
  frames_ = 0;
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error(path + ": cannot create dump file: " + errno_text());
  std::vector<unsigned char> h(wire::kFileMagic, wire::kFileMagic + sizeof wire::kFileMagic);
  wire::put(h, kFormatVersion);
  wire::put(h, wire::kEndianTag);
  wire::put(h, wire::kHeaderSize);
  h.resize(wire::kHeaderSize, 0);  // reserved, zero
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size() || std::fflush(file_) != 0) {
    const std::string why = errno_text();
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error(path + ": cannot write dump header: " + why);
  }
  bytes_ = h.size();
}

void Writer::open_append(const std::string& path, std::uint64_t bytes, std::uint64_t frames) {
  close();
  path_ = path;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error(path + ": cannot open dump to continue it: " + errno_text());
  unsigned char magic[sizeof wire::kFileMagic] = {};
  const bool ok = std::fread(magic, 1, sizeof magic, f) == sizeof magic &&
                  std::memcmp(magic, wire::kFileMagic, sizeof magic) == 0;
  std::fseek(f, 0, SEEK_END);
  const long size = std::ftell(f);
  std::fclose(f);
  if (!ok) throw std::runtime_error(path + ": not a dem dump file (bad magic); cannot continue it");
  if (size < 0 || std::uint64_t(size) < bytes || bytes < wire::kHeaderSize)
    throw std::runtime_error(path + ": has " + std::to_string(size) +
                             " bytes, the checkpoint needs " + std::to_string(bytes) +
                             "; the dump is not the one the checkpoint saw");
  if (::truncate(path.c_str(), off_t(bytes)) != 0)
    throw std::runtime_error(path + ": cannot cut to " + std::to_string(bytes) +
                             " bytes: " + errno_text());
  file_ = std::fopen(path.c_str(), "ab");
  if (!file_) throw std::runtime_error(path + ": cannot open to append: " + errno_text());
  frames_ = frames;
  bytes_ = bytes;
}

void Writer::write(const Frame& f) {
  if (!file_) throw std::logic_error("dem::dump::Writer::write: no file open");
  // Check before writing anything: a frame whose arrays disagree could not be read back.
  std::size_t payload = wire::kPayloadFixed;
  for_each_array(f, [&](const char* name, Extent e, const auto& a) {
    if (a.size() != count(f, e)) {
      throw std::invalid_argument(path_ + ": frame at step " + std::to_string(f.step) + ": array " +
                                  name + " has " + std::to_string(a.size()) +
                                  " entries but there are " + std::to_string(count(f, e)) + " " +
                                  to_string(e));
    }
    payload += encoded_size(a);
  });
  for (const auto& s : f.wall_name) {
    if (s.size() > std::numeric_limits<std::uint32_t>::max())
      throw std::invalid_argument(path_ + ": wall name longer than 4 GiB");
  }

  buf_.clear();
  buf_.reserve(wire::kFrameHead + payload + wire::kFrameTail);
  buf_.insert(buf_.end(), wire::kFrameMagic, wire::kFrameMagic + sizeof wire::kFrameMagic);
  wire::put(buf_, static_cast<std::uint64_t>(payload));
  wire::put(buf_, f.step);
  wire::put(buf_, f.time);
  wire::put(buf_, f.wedge_angle);
  wire::put(buf_, static_cast<std::uint64_t>(f.particles()));
  wire::put(buf_, static_cast<std::uint64_t>(f.contacts()));
  wire::put(buf_, static_cast<std::uint64_t>(f.walls()));
  for_each_array(f, [&](const char*, Extent, const auto& a) { put_array(buf_, a); });
  wire::put(buf_, checksum(buf_.data() + wire::kFrameHead, payload));
  buf_.insert(buf_.end(), wire::kEndMagic, wire::kEndMagic + sizeof wire::kEndMagic);

  const std::string where = path_ + ": frame " + std::to_string(frames_);
  if (std::fwrite(buf_.data(), 1, buf_.size(), file_) != buf_.size() || std::fflush(file_) != 0)
    throw std::runtime_error(where + ": write failed: " + errno_text());
  // EINVAL: the file is a pipe or a device that cannot be synced; nothing to wait for.
  if (fsync_ && ::fsync(::fileno(file_)) != 0 && errno != EINVAL)
    throw std::runtime_error(where + ": fsync failed: " + errno_text());
  ++frames_;
  bytes_ += buf_.size();
}

void Writer::close() {
  if (!file_) return;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) throw std::runtime_error(path_ + ": closing dump file failed: " + errno_text());
}

}  // namespace dem::dump
