// `dem export-vtk DUMP OUT_DIR`: one ParaView PolyData file per frame for the particles
// and one for the contacts, plus .pvd collections that give ParaView the times. Binary
// ("appended raw") VTK XML: exact doubles, and several times smaller than ASCII.
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "commands_io.hpp"
#include "dem/dump.hpp"

namespace dem::cli {
namespace {

namespace fs = std::filesystem;
using dem::dump::Frame;

template <class T>
constexpr const char* vtk_type() {
  if constexpr (std::is_same_v<T, double>)
    return "Float64";
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return "UInt64";
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return "Int64";
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return "UInt32";
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return "Int32";
  else
    static_assert(sizeof(T) == 0, "no VTK type");
}

// One DataArray: its bytes go to the appended block, in the host's byte order (which the
// file header declares).
struct Array {
  std::string name;
  const char* type;
  int components;
  std::vector<char> bytes;
};

template <class T>
Array scalars(std::string name, const std::vector<T>& v) {
  Array a{std::move(name), vtk_type<T>(), 1, {}};
  a.bytes.resize(v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(a.bytes.data(), v.data(), a.bytes.size());
  return a;
}

Array vectors(std::string name, const std::vector<double>& x, const std::vector<double>& y,
              const std::vector<double>& z) {
  std::vector<double> v(3 * x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    v[3 * i] = x[i];
    v[3 * i + 1] = y[i];
    v[3 * i + 2] = z[i];
  }
  Array a = scalars(std::move(name), v);
  a.components = 3;
  return a;
}

// Cells of `size` consecutive points each (vertices: 1, lines: 2).
std::pair<Array, Array> cells(std::size_t n, std::int64_t size) {
  std::vector<std::int64_t> connectivity(n * static_cast<std::size_t>(size)), offsets(n);
  for (std::size_t i = 0; i < connectivity.size(); ++i)
    connectivity[i] = static_cast<std::int64_t>(i);
  for (std::size_t i = 0; i < n; ++i) offsets[i] = static_cast<std::int64_t>(i + 1) * size;
  return {scalars("connectivity", connectivity), scalars("offsets", offsets)};
}

struct PolyData {
  std::size_t points = 0, verts = 0, lines = 0;
  Array xyz;
  std::vector<Array> point_data, cell_data;
  std::pair<Array, Array> cells;  // of the verts, or of the lines
};

[[noreturn]] void io_error(const fs::path& p, const char* what) {
  throw std::runtime_error(p.string() + ": " + what + ": " + std::strerror(errno));
}

void write_vtp(const fs::path& path, const PolyData& d) {
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"" +
      std::string(std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian") +
      "\" header_type=\"UInt64\">\n  <PolyData>\n    <Piece NumberOfPoints=\"" +
      std::to_string(d.points) + "\" NumberOfVerts=\"" + std::to_string(d.verts) +
      "\" NumberOfLines=\"" + std::to_string(d.lines) +
      "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  std::vector<const Array*> blocks;
  std::uint64_t offset = 0;
  const auto section = [&](const char* tag, const std::vector<const Array*>& arrays) {
    xml += std::string("      <") + tag + ">\n";
    for (const Array* a : arrays) {
      xml += "        <DataArray type=\"" + std::string(a->type) + "\" Name=\"" + a->name +
             "\" NumberOfComponents=\"" + std::to_string(a->components) +
             "\" format=\"appended\" offset=\"" + std::to_string(offset) + "\"/>\n";
      offset += sizeof(std::uint64_t) + a->bytes.size();  // each block: u64 size, bytes
      blocks.push_back(a);
    }
    xml += std::string("      </") + tag + ">\n";
  };
  const auto ptrs = [](const std::vector<Array>& v) {
    std::vector<const Array*> out;
    for (const auto& a : v) out.push_back(&a);
    return out;
  };
  section("PointData", ptrs(d.point_data));
  section("CellData", ptrs(d.cell_data));
  section("Points", {&d.xyz});
  section(d.lines > 0 || d.verts == 0 ? "Lines" : "Verts", {&d.cells.first, &d.cells.second});
  xml += "    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) io_error(path, "cannot create");
  out.write(xml.data(), static_cast<std::streamsize>(xml.size()));
  for (const Array* a : blocks) {
    const std::uint64_t size = a->bytes.size();
    out.write(reinterpret_cast<const char*>(&size), sizeof size);
    out.write(a->bytes.data(), static_cast<std::streamsize>(a->bytes.size()));
  }
  out << "\n  </AppendedData>\n</VTKFile>\n";
  out.close();
  if (!out) io_error(path, "write failed");
}

PolyData particles(const Frame& f) {
  PolyData d;
  d.points = d.verts = f.particles();
  d.xyz = vectors("Points", f.x, f.y, f.z);
  d.point_data.push_back(scalars("id", f.id));
  d.point_data.push_back(scalars("radius", f.radius));
  d.point_data.push_back(vectors("velocity", f.vx, f.vy, f.vz));
  d.point_data.push_back(vectors("spin", f.wx, f.wy, f.wz));
  d.point_data.push_back(vectors("rotation", f.rotx, f.roty, f.rotz));
  d.point_data.push_back(scalars("material", f.material));
  d.cells = cells(d.verts, 1);  // a vertex per sphere, so that it shows as a Surface too
  return d;
}

// A line per contact from the first centre to the second; for an image contact the
// second end is the image's centre, the first centre minus the branch vector.
PolyData contacts(const Frame& f, std::uint64_t frame_index) {
  std::unordered_map<std::uint64_t, std::size_t> index;
  index.reserve(f.particles());
  for (std::size_t i = 0; i < f.particles(); ++i) index.emplace(f.id[i], i);
  const auto at = [&](std::uint64_t id) {
    const auto it = index.find(id);
    if (it == index.end())
      throw std::runtime_error("frame " + std::to_string(frame_index) + " (step " +
                               std::to_string(f.step) + "): a contact names particle id " +
                               std::to_string(id) + ", which the frame does not have");
    return it->second;
  };
  const std::size_t n = f.contacts();
  std::vector<double> x(2 * n), y(2 * n), z(2 * n), fn(n), ft(n);
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t i = at(f.c_id1[c]);
    x[2 * c] = f.x[i];
    y[2 * c] = f.y[i];
    z[2 * c] = f.z[i];
    if (f.c_image[c] == 0) {
      const std::size_t j = at(f.c_id2[c]);
      x[2 * c + 1] = f.x[j];
      y[2 * c + 1] = f.y[j];
      z[2 * c + 1] = f.z[j];
    } else {
      x[2 * c + 1] = f.x[i] - f.c_bx[c];
      y[2 * c + 1] = f.y[i] - f.c_by[c];
      z[2 * c + 1] = f.z[i] - f.c_bz[c];
    }
    fn[c] = std::hypot(f.c_fnx[c], f.c_fny[c], f.c_fnz[c]);
    ft[c] = std::hypot(f.c_ftx[c], f.c_fty[c], f.c_ftz[c]);
  }
  PolyData d;
  d.points = 2 * n;
  d.lines = n;
  d.xyz = vectors("Points", x, y, z);
  d.cell_data.push_back(scalars("fn", fn));
  d.cell_data.push_back(scalars("ft", ft));
  d.cell_data.push_back(scalars("overlap", f.c_overlap));
  d.cell_data.push_back(scalars("image", f.c_image));
  d.cell_data.push_back(scalars("id1", f.c_id1));
  d.cell_data.push_back(scalars("id2", f.c_id2));
  d.cells = cells(n, 2);
  return d;
}

struct Entry {
  double time;
  std::string file;
};

void write_pvd(const fs::path& path, const std::vector<Entry>& entries) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) io_error(path, "cannot create");
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <Collection>\n";
  char time[32];
  for (const auto& e : entries) {
    std::snprintf(time, sizeof time, "%.17g", e.time);
    out << "    <DataSet timestep=\"" << time << "\" part=\"0\" file=\"" << e.file << "\"/>\n";
  }
  out << "  </Collection>\n</VTKFile>\n";
  out.close();
  if (!out) io_error(path, "write failed");
}

// Our own earlier output, removed on --overwrite so that no stale frame lingers; any
// other file in the folder is left alone.
bool is_export_file(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name == "particles.pvd" || name == "contacts.pvd") return true;
  if (p.extension() != ".vtp") return false;
  return name.starts_with("particles_") || name.starts_with("contacts_");
}

void prepare_dir(const fs::path& dir, bool overwrite) {
  if (!fs::exists(dir)) {
    fs::create_directories(dir);
    return;
  }
  if (!fs::is_directory(dir))
    throw std::runtime_error(dir.string() + ": exists and is not a directory");
  if (fs::is_empty(dir)) return;
  if (!overwrite)
    throw std::runtime_error(dir.string() +
                             ": output folder exists and is not empty (use --overwrite to "
                             "write into it)");
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && is_export_file(e.path())) fs::remove(e.path());
}

}  // namespace

int cmd_export_vtk(const std::string& dump_path, const std::string& out_dir, bool overwrite) {
  const fs::path dir(out_dir);
  std::vector<Entry> particle_files, contact_files;
  std::uint64_t first_step = 0, last_step = 0;
  // Written also when a frame fails, so that the frames exported so far can be opened.
  const auto write_collections = [&] {
    write_pvd(dir / "particles.pvd", particle_files);
    write_pvd(dir / "contacts.pvd", contact_files);
  };
  bool collections_due = false;
  try {
    dem::dump::Reader reader;
    reader.open(dump_path);  // before touching out_dir: a bad dump leaves nothing behind
    prepare_dir(dir, overwrite);
    collections_due = true;
    Frame f;
    std::set<std::uint64_t> steps;
    bool torn = false;
    try {
      while (reader.next(f)) {
        // Two frames of one step (a final dump at a dump step) must not share a file.
        std::string tag = std::to_string(f.step);
        if (!steps.insert(f.step).second) {
          tag += '_';  // (not "_" + ...: GCC 12 warns falsely of -Wrestrict on that)
          tag += std::to_string(reader.frames_read() - 1);
        }
        const std::string pfile = "particles_" + tag + ".vtp";
        const std::string cfile = "contacts_" + tag + ".vtp";
        write_vtp(dir / pfile, particles(f));
        write_vtp(dir / cfile, contacts(f, reader.frames_read() - 1));
        particle_files.push_back({f.time, pfile});
        contact_files.push_back({f.time, cfile});
        if (particle_files.size() == 1) first_step = f.step;
        last_step = f.step;
      }
    } catch (const dem::dump::TornFrameError& e) {
      std::fprintf(stderr, "dem export-vtk: warning: %s; exported the whole frames before it\n",
                   e.what());
      torn = true;
    }
    collections_due = false;
    write_collections();
    std::printf(
        "dem export-vtk: %zu frames (steps %llu .. %llu) -> %s/{particles,contacts}.pvd%s\n",
        particle_files.size(), static_cast<unsigned long long>(first_step),
        static_cast<unsigned long long>(last_step), dir.string().c_str(),
        torn ? " (torn last frame skipped)" : "");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem export-vtk: %s\n", e.what());
    if (collections_due) {
      try {
        write_collections();
        std::fprintf(stderr, "dem export-vtk: the %zu frames before the error were exported\n",
                     particle_files.size());
      } catch (const std::exception& e2) {
        std::fprintf(stderr, "dem export-vtk: %s\n", e2.what());
      }
    }
    return 1;
  }
}

}  // namespace dem::cli
