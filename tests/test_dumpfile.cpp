// Dump library: bit-exact round trips, torn tails at every offset, and one distinct,
// file-naming message per kind of corruption.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/dump.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace dem::dump;

static_assert(std::endian::native == std::endian::little, "the tests patch files in place");

namespace {

class DumpFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = dem::test::scratch_path_of_test("dem_dump");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};
// ctest names discovered tests after the fixture: "dumpfile.*" is what `ctest -R dumpfile`
// selects.
using dumpfile = DumpFileTest;

std::size_t extent_of(Extent e, std::size_t np, std::size_t nc, std::size_t nw) {
  return e == Extent::particles ? np : e == Extent::contacts ? nc : nw;
}

// Random bits in every field, NaNs and denormals included: the round trip must be exact.
Frame random_frame(std::mt19937_64& rng, std::size_t np, std::size_t nc, std::size_t nw) {
  Frame f;
  f.step = rng();
  f.time = std::bit_cast<double>(rng());
  f.wedge_angle = std::bit_cast<double>(rng());
  for_each_array(f, [&](const char*, Extent e, auto& a) {
    using T = typename std::remove_cvref_t<decltype(a)>::value_type;
    a.resize(extent_of(e, np, nc, nw));
    for (auto& v : a) {
      if constexpr (std::is_same_v<T, std::string>) {
        v.resize(rng() % 24);  // empty names too
        for (auto& c : v) c = static_cast<char>(rng());
      } else {
        using U = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
        v = std::bit_cast<T>(static_cast<U>(rng()));
      }
    }
  });
  return f;
}

// Every array as raw bytes, by name: comparing these is comparing bit for bit.
std::vector<std::pair<std::string, std::string>> bytes_of(const Frame& f) {
  std::vector<std::pair<std::string, std::string>> out;
  const auto raw = [](const auto& v) {
    return std::string(reinterpret_cast<const char*>(&v), sizeof v);
  };
  out.emplace_back("step", raw(f.step));
  out.emplace_back("time", raw(f.time));
  out.emplace_back("wedge_angle", raw(f.wedge_angle));
  for_each_array(f, [&](const char* name, Extent, const auto& a) {
    std::string b;
    for (const auto& v : a) {
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(v)>, std::string>)
        b += std::to_string(v.size()) + ":" + v;
      else
        b += raw(v);
    }
    out.emplace_back(name, b);
  });
  return out;
}

void expect_same(const Frame& a, const Frame& b, const std::string& what) {
  const auto x = bytes_of(a), y = bytes_of(b);
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    EXPECT_TRUE(x[i] == y[i]) << what << ": array " << x[i].first << " differs";
}

std::vector<Frame> three_frames(std::uint64_t seed = 42) {
  std::mt19937_64 rng(seed);
  return {random_frame(rng, 23, 57, 6), random_frame(rng, 0, 0, 1), random_frame(rng, 101, 333, 3)};
}

void write_dump(const std::string& path, const std::vector<Frame>& frames) {
  Writer w;
  w.set_fsync(false);  // scratch files
  w.open(path);
  for (const auto& f : frames) w.write(f);
  EXPECT_EQ(w.frames_written(), frames.size());
  w.close();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// Byte offsets of the frames of a dump (and of its end, last).
std::vector<std::uint64_t> frame_offsets(const std::string& path) {
  Reader r;
  r.open(path);
  std::vector<std::uint64_t> out{r.offset()};
  Frame f;
  while (r.next(f)) out.push_back(r.offset());
  return out;
}

template <class T>
T load(const std::string& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

template <class T>
void store(std::string& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}

// Reads every frame, expecting a std::runtime_error; returns its message.
std::string read_error(const std::string& path, std::uint64_t* whole = nullptr) {
  Reader r;
  try {
    r.open(path);
    Frame f;
    while (r.next(f)) {
    }
  } catch (const std::runtime_error& e) {
    if (whole) *whole = r.frames_read();
    return e.what();
  }
  ADD_FAILURE() << path << " read without error";
  return {};
}

// Assertions that print the whole message when they fail (gmock is not linked).
::testing::AssertionResult HasSubstr(const std::string& s, const std::string& part) {
  if (s.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << s << "\" does not contain \"" << part << "\"";
}

::testing::AssertionResult StartsWith(const std::string& s, const std::string& prefix) {
  if (s.starts_with(prefix)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "\"" << s << "\" does not start with \"" << prefix << "\"";
}

}  // namespace

TEST_F(dumpfile, RoundTripOfThreeRandomFramesIsBitExact) {
  const auto frames = three_frames();
  write_dump(path("d.bin"), frames);
  Reader r;
  r.open(path("d.bin"));
  Frame f;  // reused: a smaller frame after a larger one must shrink every array
  for (std::size_t k = 0; k < frames.size(); ++k) {
    ASSERT_TRUE(r.next(f)) << "frame " << k;
    expect_same(frames[k], f, "frame " + std::to_string(k));
  }
  EXPECT_FALSE(r.next(f));
  EXPECT_FALSE(r.next(f));  // the end stays the end
  EXPECT_EQ(r.frames_read(), 3u);
  EXPECT_EQ(r.offset(), fs::file_size(path("d.bin")));
}

TEST_F(dumpfile, ByteLayoutIsTheDocumentedOne) {
  Frame f;
  f.step = 7;
  f.time = 0.5;
  f.id = {11, 12};
  for_each_array(f, [&](const char*, Extent e, auto& a) {
    if (e == Extent::particles) a.resize(2);
    if (e == Extent::contacts) a.resize(1);
    if (e == Extent::walls) a.resize(1);
  });
  f.wall_name = {"top"};
  write_dump(path("d.bin"), {f});
  const std::string b = slurp(path("d.bin"));
  ASSERT_EQ(b.substr(0, 8), std::string("DEMDUMP\0", 8));
  EXPECT_EQ(load<std::uint32_t>(b, 8), kFormatVersion);
  EXPECT_EQ(load<std::uint32_t>(b, 12), 0x01020304u);
  EXPECT_EQ(load<std::uint32_t>(b, 16), 32u);
  EXPECT_EQ(b.substr(20, 12), std::string(12, '\0'));
  EXPECT_EQ(b.substr(32, 4), "FRAM");
  const std::size_t len =
      48 + 2 * (8 + 4 + 13 * 8) + 1 * (8 + 8 + 4 + 13 * 8) + 1 * (4 + 3 + 12 * 8);
  EXPECT_EQ(load<std::uint64_t>(b, 36), len);
  EXPECT_EQ(load<std::uint64_t>(b, 44), 7u);    // step
  EXPECT_EQ(load<double>(b, 52), 0.5);          // time
  EXPECT_EQ(load<std::uint64_t>(b, 68), 2u);    // particles
  EXPECT_EQ(load<std::uint64_t>(b, 76), 1u);    // contacts
  EXPECT_EQ(load<std::uint64_t>(b, 84), 1u);    // walls
  EXPECT_EQ(load<std::uint64_t>(b, 92), 11u);   // id[0]
  EXPECT_EQ(load<std::uint64_t>(b, 100), 12u);  // id[1]
  EXPECT_EQ(load<std::uint32_t>(b, 44 + len), checksum(b.data() + 44, len));
  EXPECT_EQ(b.substr(48 + len), "EMAR");
  EXPECT_EQ(b.size(), 32 + 12 + len + 8);
}

TEST_F(dumpfile, LayoutListsEveryArrayOnceInFileOrder) {
  const auto l = layout();
  ASSERT_EQ(l.size(), 44u);
  EXPECT_EQ(l.front().name, "id");
  EXPECT_EQ(l.front().type, "u64");
  EXPECT_EQ(l[1].type, "u32");
  std::set<std::string> names;
  for (const auto& x : l) names.insert(x.name);
  EXPECT_EQ(names.size(), l.size());
  for (const auto& x : l) {
    if (x.name == "c_image") {
      EXPECT_EQ(x.type, "i32");
    }
    if (x.name == "wall_name") {
      EXPECT_EQ(x.type, "str");
    }
    EXPECT_EQ(x.extent, x.name.starts_with("c_")      ? Extent::contacts
                        : x.name.starts_with("wall_") ? Extent::walls
                                                      : Extent::particles)
        << x.name;
  }
}

TEST_F(dumpfile, ClearEmptiesEverything) {
  std::mt19937_64 rng(1);
  Frame f = random_frame(rng, 3, 4, 2);
  f.clear();
  expect_same(f, Frame{}, "cleared frame");
}

TEST_F(dumpfile, TornLastFrameAtEveryOffsetKeepsTheEarlierFrames) {
  const auto frames = three_frames();
  write_dump(path("d.bin"), frames);
  const std::string whole = slurp(path("d.bin"));
  const auto offsets = frame_offsets(path("d.bin"));
  ASSERT_EQ(offsets.size(), 4u);
  const std::size_t start = offsets[2], size = offsets[3] - offsets[2];

  // Inside the 12-byte frame header, in the trailer, and spread over the payload.
  std::set<std::size_t> cuts;
  for (std::size_t i = 1; i <= 13; ++i) cuts.insert(i);
  for (std::size_t i = 1; i <= 9; ++i) cuts.insert(size - i);
  for (std::size_t i = 1; cuts.size() < 50; ++i) cuts.insert(i * (size - 1) / 29);
  for (const std::size_t cut : cuts) {
    ASSERT_GT(cut, 0u);
    ASSERT_LT(cut, size);
    SCOPED_TRACE("cut " + std::to_string(cut) + " bytes into the last frame");
    const std::string p = path("torn.bin");
    spit(p, whole.substr(0, start + cut));
    Reader r;
    r.open(p);
    Frame f;
    for (std::size_t k = 0; k < 2; ++k) {
      ASSERT_TRUE(r.next(f));
      expect_same(frames[k], f, "frame " + std::to_string(k));
    }
    try {
      r.next(f);
      FAIL() << "torn frame accepted";
    } catch (const TornFrameError& e) {
      const std::string m = e.what();
      EXPECT_TRUE(StartsWith(m, p + ": frame 2 at byte " + std::to_string(start) + " is torn"));
      EXPECT_TRUE(HasSubstr(m, "file ends " + std::to_string(cut) + " bytes into"));
    }
    const Summary s = summarize(p);
    EXPECT_EQ(s.frames, 2u);
    EXPECT_TRUE(s.torn_tail);
    EXPECT_TRUE(HasSubstr(s.torn_message, "torn"));
  }
}

TEST_F(dumpfile, TornFrameCanBeReadOnceTheWriterFinishesIt) {
  const auto frames = three_frames();
  write_dump(path("d.bin"), frames);
  const std::string whole = slurp(path("d.bin"));
  const auto offsets = frame_offsets(path("d.bin"));
  const std::string p = path("growing.bin");
  spit(p, whole.substr(0, offsets[1] + 100));
  Reader r;
  r.open(p);
  Frame f;
  ASSERT_TRUE(r.next(f));
  EXPECT_THROW(r.next(f), TornFrameError);
  EXPECT_EQ(r.offset(), offsets[1]);
  std::ofstream(p, std::ios::binary | std::ios::app) << whole.substr(offsets[1] + 100);
  ASSERT_TRUE(r.next(f));
  expect_same(frames[1], f, "frame 1 after it was finished");
  ASSERT_TRUE(r.next(f));
  EXPECT_FALSE(r.next(f));
}

TEST_F(dumpfile, FileEndingOnAFrameBoundaryIsNotTorn) {
  const auto frames = three_frames();
  write_dump(path("d.bin"), frames);
  const auto offsets = frame_offsets(path("d.bin"));
  fs::resize_file(path("d.bin"), offsets[2]);
  const Summary s = summarize(path("d.bin"));
  EXPECT_EQ(s.frames, 2u);
  EXPECT_FALSE(s.torn_tail);
}

TEST_F(dumpfile, MissingFileIsNamed) {
  const std::string m = read_error(path("nope.bin"));
  EXPECT_TRUE(StartsWith(m, path("nope.bin") + ": cannot open"));
  EXPECT_TRUE(HasSubstr(m, "No such file or directory"));
}

TEST_F(dumpfile, EmptyFile) {
  spit(path("x.bin"), "");
  EXPECT_EQ(read_error(path("x.bin")), path("x.bin") + ": empty file");
}

TEST_F(dumpfile, WrongMagic) {
  spit(path("x.bin"), "# a text file, not a dump\n");
  EXPECT_EQ(read_error(path("x.bin")), path("x.bin") + ": not a dump file (bad magic)");
  spit(path("x.bin"), "DEM");  // too short, but what there is differs... or not
  EXPECT_TRUE(HasSubstr(read_error(path("x.bin")), "truncated file header (3 of 20 bytes)"));
}

TEST_F(dumpfile, WrongVersion) {
  write_dump(path("x.bin"), three_frames());
  std::string b = slurp(path("x.bin"));
  store<std::uint32_t>(b, 8, 7);
  spit(path("x.bin"), b);
  EXPECT_EQ(read_error(path("x.bin")),
            path("x.bin") + ": dump format version 7, this reader reads version 1");
}

TEST_F(dumpfile, OtherByteOrder) {
  write_dump(path("x.bin"), three_frames());
  std::string b = slurp(path("x.bin"));
  store<std::uint32_t>(b, 12, 0x04030201);
  spit(path("x.bin"), b);
  EXPECT_TRUE(HasSubstr(read_error(path("x.bin")), "big-endian"));
}

TEST_F(dumpfile, FlippedPayloadByteIsAChecksumMismatch) {
  const auto frames = three_frames();
  write_dump(path("x.bin"), frames);
  const auto offsets = frame_offsets(path("x.bin"));
  std::string b = slurp(path("x.bin"));
  b[offsets[1] + 12 + 30] ^= 0x10;  // in frame 1's counts
  spit(path("x.bin"), b);
  std::uint64_t whole = 0;
  const std::string m = read_error(path("x.bin"), &whole);
  EXPECT_TRUE(StartsWith(m, path("x.bin") + ": frame 1 at byte " + std::to_string(offsets[1]) +
                                ": checksum mismatch"));
  EXPECT_EQ(whole, 1u);
  EXPECT_THROW(summarize(path("x.bin")), std::runtime_error);  // corruption is no torn tail
}

TEST_F(dumpfile, CountsThatDoNotMatchTheLengthAreCaughtDespiteAValidChecksum) {
  const auto frames = three_frames();
  write_dump(path("d.bin"), frames);
  const auto offsets = frame_offsets(path("d.bin"));
  const std::string good = slurp(path("d.bin"));
  // Counts sit at payload bytes 24 (particles), 32 (contacts), 40 (walls).
  const auto patched = [&](std::size_t field, std::uint64_t value) {
    std::string b = good;
    const std::size_t at = offsets[0] + 12, len = load<std::uint64_t>(b, offsets[0] + 4);
    store<std::uint64_t>(b, at + field, value);
    store<std::uint32_t>(b, at + len, checksum(b.data() + at, len));
    spit(path("x.bin"), b);
    return read_error(path("x.bin"));
  };
  const std::string prefix = path("x.bin") + ": frame 0 at byte 32: counts do not match";
  EXPECT_TRUE(StartsWith(patched(24, 24), prefix));  // one particle too many
  EXPECT_TRUE(StartsWith(patched(24, 22), prefix));  // bytes left over
  EXPECT_TRUE(StartsWith(patched(32, 58), prefix));
  EXPECT_TRUE(StartsWith(patched(40, 1ull << 62), prefix));  // would overflow a size
  EXPECT_TRUE(StartsWith(patched(40, 5), prefix));           // one wall too few

  // A wall name whose length runs past the payload: its u32 length follows the 23
  // particles (116 bytes each) and 57 contacts (124 bytes each).
  std::string b = good;
  const std::size_t at = offsets[0] + 12, len = load<std::uint64_t>(b, offsets[0] + 4);
  store<std::uint32_t>(b, at + 48 + 23 * 116 + 57 * 124, 1000000);
  store<std::uint32_t>(b, at + len, checksum(b.data() + at, len));
  spit(path("x.bin"), b);
  EXPECT_TRUE(StartsWith(read_error(path("x.bin")), prefix));
}

TEST_F(dumpfile, WrongLengthFieldIsCaughtByTheEndMagic) {
  write_dump(path("x.bin"), three_frames());
  std::string b = slurp(path("x.bin"));
  store<std::uint64_t>(b, 32 + 4, load<std::uint64_t>(b, 32 + 4) - 8);
  spit(path("x.bin"), b);
  EXPECT_TRUE(
      StartsWith(read_error(path("x.bin")), path("x.bin") + ": frame 0 at byte 32: bad end magic"));
}

TEST_F(dumpfile, GarbageBetweenFramesIsNotAFrame) {
  write_dump(path("x.bin"), three_frames());
  const auto offsets = frame_offsets(path("x.bin"));
  std::string b = slurp(path("x.bin"));
  b[offsets[2]] = 'X';
  spit(path("x.bin"), b);
  std::uint64_t whole = 0;
  EXPECT_TRUE(HasSubstr(read_error(path("x.bin"), &whole),
                        "frame 2 at byte " + std::to_string(offsets[2]) + ": bad frame magic"));
  EXPECT_EQ(whole, 2u);
}

TEST_F(dumpfile, WriterRejectsArraysOfDifferentLengthsAndWritesNothing) {
  std::mt19937_64 rng(3);
  Frame f = random_frame(rng, 4, 2, 1);
  f.vy.pop_back();
  Writer w;
  w.open(path("x.bin"));
  try {
    w.write(f);
    FAIL() << "inconsistent frame written";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "array vy has 3 entries but there are 4 particles"));
  }
  EXPECT_EQ(w.frames_written(), 0u);
  w.close();
  EXPECT_EQ(fs::file_size(path("x.bin")), 32u);
  EXPECT_EQ(summarize(path("x.bin")).frames, 0u);
}

TEST_F(dumpfile, WriterOpenErrorNamesThePathAndTheReason) {
  Writer w;
  const std::string p = path("no/such/dir/d.bin");
  try {
    w.open(p);
    FAIL() << "opened " << p;
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(StartsWith(e.what(), p + ": "));
    EXPECT_TRUE(HasSubstr(e.what(), "No such file or directory"));
  }
  EXPECT_FALSE(w.is_open());
}

TEST_F(dumpfile, SummaryOfAWholeFile) {
  auto frames = three_frames();
  for (std::size_t k = 0; k < frames.size(); ++k) {
    frames[k].step = 100 * k;
    frames[k].time = 0.25 * static_cast<double>(k);
    frames[k].wedge_angle = 0.5;
  }
  frames[2].wall_name = {"top", "bottom", "membrane"};
  write_dump(path("d.bin"), frames);
  const Summary s = summarize(path("d.bin"));
  EXPECT_EQ(s.path, path("d.bin"));
  EXPECT_EQ(s.file_bytes, fs::file_size(path("d.bin")));
  EXPECT_EQ(s.frames, 3u);
  EXPECT_EQ(s.first_particles, 23u);
  EXPECT_EQ(s.last_particles, 101u);
  EXPECT_EQ(s.first_contacts, 57u);
  EXPECT_EQ(s.last_contacts, 333u);
  EXPECT_EQ(s.first_step, 0u);
  EXPECT_EQ(s.last_step, 200u);
  EXPECT_EQ(s.first_time, 0.0);
  EXPECT_EQ(s.last_time, 0.5);
  EXPECT_EQ(s.wedge_angle, 0.5);
  EXPECT_EQ(s.wall_names, frames[2].wall_name);
  EXPECT_FALSE(s.torn_tail);
  EXPECT_TRUE(s.torn_message.empty());
}

TEST_F(dumpfile, SummaryOfABadHeaderThrows) {
  spit(path("x.bin"), "");
  EXPECT_THROW(summarize(path("x.bin")), std::runtime_error);
}
