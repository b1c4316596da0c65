// Streaming reader. Every frame is checked before any of it is trusted: frame magic,
// length against the file size, end magic, CRC-32, then counts against the length.
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <exception>
#include <limits>
#include <stdexcept>

#include "dem/dump.hpp"
#include "wire.hpp"

namespace dem::dump {
namespace {

std::string hex32(std::uint32_t v) {
  char s[16];
  std::snprintf(s, sizeof s, "0x%08x", static_cast<unsigned>(v));
  return s;
}

// fread until n bytes or the end of the file; a read error throws.
std::size_t read_up_to(std::FILE* file, void* dst, std::size_t n, const std::string& path) {
  const std::size_t got = std::fread(dst, 1, n, file);
  if (got < n && std::ferror(file))
    throw std::runtime_error(path + ": read error: " + std::strerror(errno));
  return got;
}

template <class T>
void get_array(const unsigned char* p, std::size_t& pos, std::vector<T>& a, std::size_t n) {
  a.resize(n);
  wire::get(p + pos, a.data(), n);
  pos += n * sizeof(T);
}

// need: bytes the counts require so far, with every string counted at its 4-byte prefix;
// each name's bytes are added as they are met. Returns false if they no longer fit.
bool get_array(const unsigned char* p, std::size_t& pos, std::vector<std::string>& a, std::size_t n,
               std::size_t& need, std::size_t len) {
  a.resize(n);
  for (auto& s : a) {
    const auto size = wire::get<std::uint32_t>(p + pos);
    pos += 4;
    if (size > len - need) return false;
    need += size;
    s.assign(reinterpret_cast<const char*>(p + pos), size);
    pos += size;
  }
  return true;
}

}  // namespace

Reader::~Reader() {
  close();
}

void Reader::close() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

void Reader::open(const std::string& path) {
  close();
  path_ = path;
  frames_ = 0;
  offset_ = 0;
  failed_ = nullptr;
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));

  unsigned char h[wire::kHeaderKnown];
  const std::size_t n = read_up_to(file_, h, sizeof h, path);
  const auto fail = [&](const std::string& what) {
    close();
    throw std::runtime_error(path + ": " + what);
  };
  if (n == 0) fail("empty file");
  if (std::memcmp(h, wire::kFileMagic, std::min(n, sizeof wire::kFileMagic)) != 0)
    fail("not a dump file (bad magic)");
  if (n < sizeof h)
    fail("truncated file header (" + std::to_string(n) + " of " + std::to_string(sizeof h) +
         " bytes)");
  // The tag first: the other fields mean nothing in the wrong byte order.
  const auto tag = wire::get<std::uint32_t>(h + 12);
  if (tag == 0x04030201)
    fail("dump written in big-endian byte order, this reader reads little-endian");
  if (tag != wire::kEndianTag) fail("bad endianness tag " + hex32(tag));
  const auto version = wire::get<std::uint32_t>(h + 8);
  if (version != kFormatVersion)
    fail("dump format version " + std::to_string(version) + ", this reader reads version " +
         std::to_string(kFormatVersion));
  const auto header_size = wire::get<std::uint32_t>(h + 16);
  if (header_size < wire::kHeaderKnown || header_size > wire::kHeaderMax)
    fail("bad header size " + std::to_string(header_size));
  // Fields a later writer appended to the header (and the reserved bytes) are skipped.
  buf_.resize(header_size - wire::kHeaderKnown);
  if (read_up_to(file_, buf_.data(), buf_.size(), path) != buf_.size())
    fail("truncated file header (shorter than its declared " + std::to_string(header_size) +
         " bytes)");
  offset_ = header_size;
}

bool Reader::next(Frame& f) {
  if (!file_) throw std::logic_error("dem::dump::Reader::next: no file open");
  if (failed_) std::rethrow_exception(failed_);
  const std::string where =
      path_ + ": frame " + std::to_string(frames_) + " at byte " + std::to_string(offset_);
  const auto corrupt = [&](const std::string& what) {
    const std::runtime_error e(where + ": " + what);
    failed_ = std::make_exception_ptr(e);
    throw e;
  };
  // Leave the reader at the frame's start so that a later next() retries it.
  const auto torn = [&](std::uint64_t got, const std::string& of) {
    const std::string msg =
        where + " is torn (file ends " + std::to_string(got) + " bytes into " + of + ")";
    const TornFrameError e(msg);
    std::clearerr(file_);
    if (::fseeko(file_, static_cast<off_t>(offset_), SEEK_SET) != 0)
      failed_ = std::make_exception_ptr(e);  // a pipe: cannot go back
    throw e;
  };

  unsigned char head[wire::kFrameHead];
  const std::size_t got_head = read_up_to(file_, head, sizeof head, path_);
  if (got_head == 0) {
    std::clearerr(file_);  // so that a later call sees frames appended meanwhile
    return false;          // clean end: the file ends on a frame boundary
  }
  if (std::memcmp(head, wire::kFrameMagic, std::min(got_head, sizeof wire::kFrameMagic)) != 0)
    corrupt("bad frame magic (not a frame boundary: the file is corrupt)");
  if (got_head < sizeof head) torn(got_head, "the 12-byte frame header");

  const auto len = wire::get<std::uint64_t>(head + 4);
  constexpr auto max_len =
      std::numeric_limits<std::size_t>::max() - wire::kFrameHead - wire::kFrameTail;
  if (len < wire::kPayloadFixed || len > max_len)
    corrupt("bad payload length " + std::to_string(len));
  const std::uint64_t frame_size = wire::kFrameHead + len + wire::kFrameTail;
  const std::string of = "a " + std::to_string(frame_size) + "-byte frame";

  // Against the file size first, so a length that runs past the end is not allocated.
  struct stat st {};
  if (::fstat(::fileno(file_), &st) == 0 && S_ISREG(st.st_mode)) {
    const auto size = static_cast<std::uint64_t>(st.st_size);
    if (size < offset_ + frame_size) torn(size > offset_ ? size - offset_ : 0, of);
  }
  // Grow the buffer as data arrives: for pipes, where the size is not known in advance.
  const std::size_t rest = static_cast<std::size_t>(len) + wire::kFrameTail;
  std::size_t got = 0;
  while (got < rest) {
    const std::size_t chunk = std::min<std::size_t>(rest - got, std::size_t{64} << 20);
    buf_.resize(got + chunk);
    const std::size_t r = read_up_to(file_, buf_.data() + got, chunk, path_);
    got += r;
    if (r < chunk) torn(wire::kFrameHead + got, of);
  }

  const unsigned char* p = buf_.data();
  const auto n = static_cast<std::size_t>(len);
  // The CRC does not cover the length field; the end magic is what catches a wrong one.
  if (std::memcmp(p + n + 4, wire::kEndMagic, sizeof wire::kEndMagic) != 0)
    corrupt("bad end magic (wrong payload length " + std::to_string(len) + "?)");
  const auto stored = wire::get<std::uint32_t>(p + n);
  const auto computed = checksum(p, n);
  if (stored != computed)
    corrupt("checksum mismatch (stored " + hex32(stored) + ", computed " + hex32(computed) + ")");

  const std::uint64_t counts[3] = {wire::get<std::uint64_t>(p + 24),
                                   wire::get<std::uint64_t>(p + 32),
                                   wire::get<std::uint64_t>(p + 40)};
  const auto mismatch = [&](const std::string& need) {
    corrupt("counts do not match the payload length (" + std::to_string(counts[0]) +
            " particles, " + std::to_string(counts[1]) + " contacts, " + std::to_string(counts[2]) +
            " walls need " + need + " bytes, the payload has " + std::to_string(len) + ")");
  };
  // Every element takes at least 4 bytes, so larger counts cannot fit; this bound also
  // keeps the sums below from overflowing.
  for (const auto c : counts)
    if (c > len / 4) mismatch("more than " + std::to_string(len));
  std::size_t need = wire::kPayloadFixed;
  for_each_array(f, [&](const char*, Extent e, auto& a) {
    using T = typename std::remove_cvref_t<decltype(a)>::value_type;
    need += static_cast<std::size_t>(counts[static_cast<int>(e)]) * wire::min_size_v<T>;
  });
  if (need > n) mismatch("at least " + std::to_string(need));

  // The counts fit: decode. Strings may still overrun, which get_array reports.
  f.step = wire::get<std::uint64_t>(p);
  f.time = wire::get<double>(p + 8);
  f.wedge_angle = wire::get<double>(p + 16);
  std::size_t pos = wire::kPayloadFixed;
  bool fits = true;
  for_each_array(f, [&](const char*, Extent e, auto& a) {
    const auto c = static_cast<std::size_t>(counts[static_cast<int>(e)]);
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(a)>, std::vector<std::string>>)
      fits = fits && get_array(p, pos, a, c, need, n);
    else if (fits)
      get_array(p, pos, a, c);
  });
  if (!fits) mismatch("more than " + std::to_string(len));
  if (pos != n) mismatch(std::to_string(pos));

  offset_ += frame_size;
  ++frames_;
  return true;
}

}  // namespace dem::dump
