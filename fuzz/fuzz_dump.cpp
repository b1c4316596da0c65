// libFuzzer target: the dump reader, frame by frame, and the one-pass summary (dem info).
// A torn or corrupt frame must be an exception with a message, never a crash.
#include <cstdint>
#include <exception>

#include "dem/dump.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = dem::fuzz::write_input("dump.bin", data, size);
  try {
    dem::dump::Reader r;
    r.open(path);
    dem::dump::Frame f;
    while (r.next(f)) {
    }
  } catch (const std::exception&) {
  }
  try {
    (void)dem::dump::summarize(path);
  } catch (const std::exception&) {
  }
  return 0;
}
