// The parts of the dump library shared by writer and reader: the field table, the
// checksum, and summarize() for `dem info`.
#include <zlib.h>

#include <algorithm>
#include <filesystem>
#include <limits>

#include "dem/dump.hpp"
#include "wire.hpp"

namespace dem::dump {

void Frame::clear() {
  step = 0;
  time = 0.0;
  wedge_angle = 0.0;
  for_each_array(*this, [](const char*, Extent, auto& a) { a.clear(); });
}

std::vector<FieldInfo> layout() {
  std::vector<FieldInfo> out;
  const Frame f;
  for_each_array(f, [&](const char* name, Extent e, const auto& a) {
    using T = typename std::remove_cvref_t<decltype(a)>::value_type;
    out.push_back({name, e, wire::type_name<T>()});
  });
  return out;
}

const char* to_string(Extent e) {
  switch (e) {
    case Extent::particles:
      return "particles";
    case Extent::contacts:
      return "contacts";
    case Extent::walls:
      return "walls";
  }
  return "?";
}

std::uint32_t checksum(const void* data, std::size_t size) {
  // zlib takes uInt lengths: feed large buffers in pieces.
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto* p = static_cast<const Bytef*>(data);
  while (size > 0) {
    const auto n = static_cast<uInt>(std::min<std::size_t>(size, std::numeric_limits<uInt>::max()));
    crc = crc32(crc, p, n);
    p += n;
    size -= n;
  }
  return static_cast<std::uint32_t>(crc);
}

Summary summarize(const std::string& path) {
  Summary s;
  s.path = path;
  Reader r;
  r.open(path);
  Frame f;
  try {
    while (r.next(f)) {
      if (s.frames == 0) {
        s.first_particles = f.particles();
        s.first_contacts = f.contacts();
        s.first_step = f.step;
        s.first_time = f.time;
      }
      ++s.frames;
      s.last_particles = f.particles();
      s.last_contacts = f.contacts();
      s.last_step = f.step;
      s.last_time = f.time;
      s.wedge_angle = f.wedge_angle;
      s.wall_names = f.wall_name;
    }
  } catch (const TornFrameError& e) {
    s.torn_tail = true;
    s.torn_message = e.what();
  }
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  s.file_bytes = ec ? r.offset() : bytes;
  return s;
}

}  // namespace dem::dump
