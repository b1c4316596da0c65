// Binary dump frames: what one frame holds, and the writer and the streaming reader.
// The format is documented in docs/dump-format.md. This library knows nothing of the
// simulation: the engine fills a Frame, the analysis tool reads one.
#pragma once
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace dem::dump {

inline constexpr std::uint32_t kFormatVersion = 1;

/// One frame: particles, sphere–sphere contacts and walls, all struct-of-arrays.
struct Frame {
  std::uint64_t step = 0;
  double time = 0.0;
  // Wedge angle of the periodic images in radians (0: none), so that readers can
  // rotate branch vectors and unfold positions.
  double wedge_angle = 0.0;

  // Particles: stable id, position, radius, velocity, spin, accumulated rotation, material.
  std::vector<std::uint64_t> id;
  std::vector<std::uint32_t> material;
  std::vector<double> x, y, z, radius, vx, vy, vz, wx, wy, wz, rotx, roty, rotz;

  // Touching sphere–sphere contacts: ids of the two spheres, the image of the second
  // (0: none; k: seen through the rotation by k * wedge_angle about z), overlap,
  // normal and tangential force on the first sphere, branch vector from the second
  // (image) centre to the first, contact point.
  std::vector<std::uint64_t> c_id1, c_id2;
  std::vector<std::int32_t> c_image;
  std::vector<double> c_overlap;
  std::vector<double> c_fnx, c_fny, c_fnz, c_ftx, c_fty, c_ftz;
  std::vector<double> c_bx, c_by, c_bz, c_px, c_py, c_pz;

  // Walls: name, a point of the plane, unit normal, force and torque received.
  std::vector<std::string> wall_name;
  std::vector<double> wall_px, wall_py, wall_pz, wall_nx, wall_ny, wall_nz;
  std::vector<double> wall_fx, wall_fy, wall_fz, wall_tx, wall_ty, wall_tz;

  std::size_t particles() const { return id.size(); }
  std::size_t contacts() const { return c_id1.size(); }
  std::size_t walls() const { return wall_name.size(); }
  void clear();
};

/// Which count an array's length is: Frame::particles(), contacts() or walls().
enum class Extent : std::uint8_t { particles, contacts, walls };

/// Calls fn(name, extent, array) for every array of f, in file order. This is the one
/// list of the payload's arrays: the writer, the reader and layout() all walk it. Adding
/// a field means adding it here, bumping kFormatVersion and adding it to FIELDS in
/// tools/python/demdump.py (tests/python checks that against layout()).
template <class FrameT, class F>
requires std::same_as<std::remove_const_t<FrameT>, Frame>
void for_each_array(FrameT& f, F&& fn) {
  using enum Extent;
  fn("id", particles, f.id);
  fn("material", particles, f.material);
  fn("x", particles, f.x);
  fn("y", particles, f.y);
  fn("z", particles, f.z);
  fn("radius", particles, f.radius);
  fn("vx", particles, f.vx);
  fn("vy", particles, f.vy);
  fn("vz", particles, f.vz);
  fn("wx", particles, f.wx);
  fn("wy", particles, f.wy);
  fn("wz", particles, f.wz);
  fn("rotx", particles, f.rotx);
  fn("roty", particles, f.roty);
  fn("rotz", particles, f.rotz);
  fn("c_id1", contacts, f.c_id1);
  fn("c_id2", contacts, f.c_id2);
  fn("c_image", contacts, f.c_image);
  fn("c_overlap", contacts, f.c_overlap);
  fn("c_fnx", contacts, f.c_fnx);
  fn("c_fny", contacts, f.c_fny);
  fn("c_fnz", contacts, f.c_fnz);
  fn("c_ftx", contacts, f.c_ftx);
  fn("c_fty", contacts, f.c_fty);
  fn("c_ftz", contacts, f.c_ftz);
  fn("c_bx", contacts, f.c_bx);
  fn("c_by", contacts, f.c_by);
  fn("c_bz", contacts, f.c_bz);
  fn("c_px", contacts, f.c_px);
  fn("c_py", contacts, f.c_py);
  fn("c_pz", contacts, f.c_pz);
  fn("wall_name", walls, f.wall_name);
  fn("wall_px", walls, f.wall_px);
  fn("wall_py", walls, f.wall_py);
  fn("wall_pz", walls, f.wall_pz);
  fn("wall_nx", walls, f.wall_nx);
  fn("wall_ny", walls, f.wall_ny);
  fn("wall_nz", walls, f.wall_nz);
  fn("wall_fx", walls, f.wall_fx);
  fn("wall_fy", walls, f.wall_fy);
  fn("wall_fz", walls, f.wall_fz);
  fn("wall_tx", walls, f.wall_tx);
  fn("wall_ty", walls, f.wall_ty);
  fn("wall_tz", walls, f.wall_tz);
}

/// One payload array as stored: its name, its count and its element type on disk
/// ("u64", "u32", "i32", "f64", or "str" for u32 length + bytes).
struct FieldInfo {
  std::string name;
  Extent extent;
  std::string type;
};
/// The payload arrays in file order (from for_each_array).
std::vector<FieldInfo> layout();
const char* to_string(Extent e);

/// zlib's CRC-32, the frame checksum (exposed so tests and tools need not link zlib).
std::uint32_t checksum(const void* data, std::size_t size);

/// Thrown by Reader::next for a frame cut short by the end of the file: what a crash
/// while writing leaves behind. Everything before it is whole. Other corruption throws
/// a plain std::runtime_error.
class TornFrameError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Appends frames to a dump file. Each frame is written whole with its length and a
/// CRC-32 and flushed, so a crash leaves at most a torn last frame, which the reader
/// detects and reports instead of accepting.
class Writer {
 public:
  Writer() = default;
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  /// Creates (truncates) the file and writes the file header. Throws on failure.
  void open(const std::string& path);
  /// Throws std::invalid_argument if f's arrays disagree in length (nothing written),
  /// std::runtime_error naming the file if the write fails.
  void write(const Frame& f);
  /// Continues a dump from a checkpoint: checks the file header, cuts the file to `bytes`
  /// (its length when the checkpoint was written, `frames` frames) and appends from there.
  /// Throws std::runtime_error naming the file if it is not a dump or is shorter than that.
  void open_append(const std::string& path, std::uint64_t bytes, std::uint64_t frames);
  void close();
  bool is_open() const { return file_ != nullptr; }
  std::uint64_t frames_written() const { return frames_; }
  /// Length of the file so far: the header and every frame written.
  std::uint64_t bytes_written() const { return bytes_; }
  /// fsync after every frame (default on) so a frame survives a power cut, not only a
  /// crash of the process; turn off for scratch output written often.
  void set_fsync(bool on) { fsync_ = on; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::uint64_t frames_ = 0, bytes_ = 0;
  bool fsync_ = true;
  std::vector<unsigned char> buf_;  // the frame being built, kept to reuse its capacity
};

/// Streams frames from a dump: memory for one frame at a time.
class Reader {
 public:
  Reader() = default;
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  /// Opens and checks the file header; throws std::runtime_error naming the file and
  /// the problem (missing, empty, wrong magic, wrong version, other endianness).
  void open(const std::string& path);
  /// Reads the next frame into f. Returns false at the clean end of the file. A torn or
  /// corrupt frame (short, bad length, bad checksum, counts that do not match its size)
  /// throws std::runtime_error naming the file, the frame number and the byte offset.
  /// A torn frame throws TornFrameError and leaves the reader at the frame's start, so
  /// next() may be called again once a writer still running has finished the frame;
  /// after any other error the reader stays failed.
  bool next(Frame& f);
  void close();
  std::uint64_t frames_read() const { return frames_; }
  const std::string& path() const { return path_; }
  /// Byte offset of the next frame.
  std::uint64_t offset() const { return offset_; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::uint64_t frames_ = 0;
  std::uint64_t offset_ = 0;
  std::exception_ptr failed_;  // the corruption that stopped the reader, rethrown
  std::vector<unsigned char> buf_;
};

/// What `dem info` shows: a whole pass over the file, one frame in memory at a time.
struct Summary {
  std::string path;
  std::uint64_t file_bytes = 0;
  std::uint64_t frames = 0;  // whole frames
  std::size_t first_particles = 0, last_particles = 0;
  std::size_t first_contacts = 0, last_contacts = 0;
  std::uint64_t first_step = 0, last_step = 0;
  double first_time = 0.0, last_time = 0.0;
  double wedge_angle = 0.0;             // of the last frame
  std::vector<std::string> wall_names;  // of the last frame
  bool torn_tail = false;               // the file ends with a torn frame (the rest is whole)
  std::string torn_message;
};
/// Summarises a dump. A torn last frame is reported in the Summary; a bad header or a
/// corrupt frame throws std::runtime_error as Reader does.
Summary summarize(const std::string& path);

}  // namespace dem::dump
