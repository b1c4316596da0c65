// Writes a small dump with known values for the Python reader's test
// (tests/python/test_demdump.py), which recomputes them with the same rule:
//   frame k (0, 1): step 1000 (k + 1), time 0.125 (k + 1), wedge angle 0.25,
//   3 + k particles, 2k contacts, 2 walls named "top", "bottom";
//   element i of the j-th array of layout() (j counted from 0):
//     f64: 1000 k + j + i / 8      u64, u32: 1000 k + 10 j + i      i32: i % 3 - 1
// With --layout it prints the payload arrays instead, one "name extent type" a line,
// so that the Python field table can be checked against for_each_array.
#include <cstdio>
#include <exception>
#include <string>
#include <type_traits>

#include "dem/dump.hpp"

namespace {

dem::dump::Frame known_frame(int k) {
  using namespace dem::dump;
  Frame f;
  f.step = 1000 * static_cast<std::uint64_t>(k + 1);
  f.time = 0.125 * (k + 1);
  f.wedge_angle = 0.25;
  const std::size_t np = 3 + k, nc = 2 * k, nw = 2;
  int j = 0;
  for_each_array(f, [&](const char*, Extent e, auto& a) {
    using T = typename std::remove_cvref_t<decltype(a)>::value_type;
    a.resize(e == Extent::particles ? np : e == Extent::contacts ? nc : nw);
    for (std::size_t i = 0; i < a.size(); ++i) {
      if constexpr (std::is_same_v<T, std::string>)
        a[i] = i == 0 ? "top" : "bottom";
      else if constexpr (std::is_floating_point_v<T>)
        a[i] = 1000.0 * k + j + static_cast<double>(i) / 8;
      else if constexpr (std::is_signed_v<T>)
        a[i] = static_cast<T>(static_cast<int>(i % 3) - 1);
      else
        a[i] = static_cast<T>(1000 * k + 10 * j + i);
    }
    ++j;
  });
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: dump_fixture OUT.bin | --layout\n");
    return 2;
  }
  const std::string arg = argv[1];
  try {
    if (arg == "--layout") {
      for (const auto& f : dem::dump::layout())
        std::printf("%s %s %s\n", f.name.c_str(), dem::dump::to_string(f.extent), f.type.c_str());
      return 0;
    }
    dem::dump::Writer w;
    w.open(arg);
    for (int k = 0; k < 2; ++k) w.write(known_frame(k));
    w.close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dump_fixture: %s\n", e.what());
    return 1;
  }
  return 0;
}
