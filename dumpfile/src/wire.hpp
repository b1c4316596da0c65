// Private to the dump library: the constants of the byte layout and the little-endian
// encoding of arrays. See docs/dump-format.md.
#pragma once
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "dem/dump.hpp"

namespace dem::dump::wire {

inline constexpr unsigned char kFileMagic[8] = {'D', 'E', 'M', 'D', 'U', 'M', 'P', '\0'};
inline constexpr unsigned char kFrameMagic[4] = {'F', 'R', 'A', 'M'};
inline constexpr unsigned char kEndMagic[4] = {'E', 'M', 'A', 'R'};
inline constexpr std::uint32_t kEndianTag = 0x01020304;
// Header size written by this version: magic, version, tag, size, 12 reserved bytes.
inline constexpr std::uint32_t kHeaderSize = 32;
// The part of the header every version keeps: what a reader needs to decide.
inline constexpr std::size_t kHeaderKnown = 20;
// Accept larger headers from future writers, but not absurd ones from garbage.
inline constexpr std::uint32_t kHeaderMax = 1u << 20;
inline constexpr std::size_t kFrameHead = 12;  // "FRAM", u64 payload length
inline constexpr std::size_t kFrameTail = 8;   // u32 CRC-32, "EMAR"
// step, time, wedge_angle, three counts.
inline constexpr std::size_t kPayloadFixed = 6 * 8;

static_assert(std::numeric_limits<double>::is_iec559, "the format stores IEEE 754 doubles");

template <class T>
inline constexpr bool is_scalar_v = std::is_arithmetic_v<T>;

template <class T>
constexpr const char* type_name() {
  if constexpr (std::is_same_v<T, std::string>)
    return "str";
  else if constexpr (std::is_same_v<T, double>)
    return "f64";
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return "u64";
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return "u32";
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return "i32";
  else
    static_assert(sizeof(T) == 0, "type not in the dump format");
}

// Bytes one element takes at least: a string is its u32 length and then its bytes.
template <class T>
inline constexpr std::size_t min_size_v = std::is_same_v<T, std::string> ? 4 : sizeof(T);

template <class T>
void put(std::vector<unsigned char>& out, const T* v, std::size_t n) {
  static_assert(is_scalar_v<T>);
  const std::size_t at = out.size();
  out.resize(at + n * sizeof(T));
  if (n == 0) return;
  std::memcpy(out.data() + at, v, n * sizeof(T));
  if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) {
    for (std::size_t i = 0; i < n; ++i) {
      unsigned char* b = out.data() + at + i * sizeof(T);
      for (std::size_t j = 0; j < sizeof(T) / 2; ++j) std::swap(b[j], b[sizeof(T) - 1 - j]);
    }
  }
}

template <class T>
void put(std::vector<unsigned char>& out, T v) {
  put(out, &v, 1);
}

template <class T>
void get(const unsigned char* in, T* v, std::size_t n) {
  static_assert(is_scalar_v<T>);
  if (n == 0) return;
  std::memcpy(v, in, n * sizeof(T));
  if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) {
    for (std::size_t i = 0; i < n; ++i) {
      auto* b = reinterpret_cast<unsigned char*>(v + i);
      for (std::size_t j = 0; j < sizeof(T) / 2; ++j) std::swap(b[j], b[sizeof(T) - 1 - j]);
    }
  }
}

template <class T>
T get(const unsigned char* in) {
  T v;
  get(in, &v, 1);
  return v;
}

}  // namespace dem::dump::wire
