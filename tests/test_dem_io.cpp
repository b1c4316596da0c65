// `dem info` and `dem export-vtk` (tools/dem): output files, their binary contents
// decoded back, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "commands_io.hpp"
#include "dem/dump.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using dem::dump::Frame;

namespace {

class DemIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = dem::test::scratch_path_of_test("dem_io");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};
using dumpfileCommands = DemIoTest;  // so that `ctest -R dumpfile` runs these too

// Three particles in a row; contacts 0-1 (direct) and 2-0 through image 1.
Frame small_frame(std::uint64_t step, double time) {
  Frame f;
  f.step = step;
  f.time = time;
  f.wedge_angle = 0.5;
  f.id = {10, 11, 12};
  f.material = {0, 1, 0};
  f.x = {0.0, 1.0, 2.0};
  f.y = {0.0, 0.5, 1.0};
  f.z = {0.0, 0.0, 3.0};
  f.radius = {0.5, 0.6, 0.7};
  for (auto* v : {&f.vx, &f.vy, &f.vz, &f.wx, &f.wy, &f.wz, &f.rotx, &f.roty, &f.rotz})
    *v = {1.0, 2.0, 3.0};
  f.c_id1 = {10, 12};
  f.c_id2 = {11, 10};
  f.c_image = {0, 1};
  f.c_overlap = {0.01, 0.02};
  f.c_fnx = {3.0, 0.0};
  f.c_fny = {4.0, 0.0};
  f.c_fnz = {0.0, 2.0};
  f.c_ftx = {0.0, 1.0};
  f.c_fty = {0.0, 0.0};
  f.c_ftz = {0.0, 0.0};
  f.c_bx = {-1.0, 0.25};
  f.c_by = {-0.5, 0.5};
  f.c_bz = {0.0, 0.75};
  for (auto* v : {&f.c_px, &f.c_py, &f.c_pz}) *v = {0.0, 0.0};
  f.wall_name = {"top", "bottom"};
  for (auto* v : {&f.wall_px, &f.wall_py, &f.wall_pz, &f.wall_nx, &f.wall_ny, &f.wall_nz,
                  &f.wall_fx, &f.wall_fy, &f.wall_fz, &f.wall_tx, &f.wall_ty, &f.wall_tz})
    *v = {0.0, 0.0};
  return f;
}

void write_dump(const std::string& p, const std::vector<Frame>& frames) {
  dem::dump::Writer w;
  w.set_fsync(false);
  w.open(p);
  for (const auto& f : frames) w.write(f);
  w.close();
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Decodes the appended-raw DataArray `name` of a .vtp file written by export-vtk.
template <class T>
std::vector<T> vtp_array(const std::string& file, const std::string& name) {
  const auto attr = file.find("Name=\"" + name + "\"");
  if (attr == std::string::npos) {
    ADD_FAILURE() << "no array " << name;
    return {};
  }
  const auto off = file.find("offset=\"", attr) + 8;
  const std::size_t offset = std::stoull(file.substr(off));
  const std::size_t base = file.find("<AppendedData encoding=\"raw\">");
  const std::size_t data = file.find('_', base) + 1 + offset;
  std::uint64_t bytes = 0;
  std::memcpy(&bytes, file.data() + data, 8);
  std::vector<T> v(bytes / sizeof(T));
  std::memcpy(v.data(), file.data() + data + 8, bytes);
  return v;
}

}  // namespace

TEST_F(dumpfileCommands, InfoSummarisesAndWarnsOfATornTail) {
  write_dump(path("d.bin"), {small_frame(0, 0.0), small_frame(500, 0.25)});
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(dem::cli::cmd_info(path("d.bin")), 0);
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("frames:      2"), std::string::npos) << out;
  EXPECT_NE(out.find("steps:       0 .. 500"), std::string::npos) << out;
  EXPECT_NE(out.find("time:        0 .. 0.25"), std::string::npos) << out;
  EXPECT_NE(out.find("particles:   3"), std::string::npos) << out;
  EXPECT_NE(out.find("walls:       2 (top, bottom)"), std::string::npos) << out;

  fs::resize_file(path("d.bin"), fs::file_size(path("d.bin")) - 10);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(dem::cli::cmd_info(path("d.bin")), 0);
  const std::string out2 = ::testing::internal::GetCapturedStdout();
  const std::string err2 = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(out2.find("frames:      1"), std::string::npos) << out2;
  EXPECT_NE(err2.find("warning: " + path("d.bin") + ": frame 1 at byte"), std::string::npos)
      << err2;
  EXPECT_NE(err2.find("is torn"), std::string::npos) << err2;
}

TEST_F(dumpfileCommands, InfoFailsOnABadFile) {
  std::ofstream(path("x.bin")) << "hello";
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(dem::cli::cmd_info(path("x.bin")), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "dem info: " + path("x.bin") + ": not a dump file (bad magic)\n");
}

TEST_F(dumpfileCommands, ExportWritesEveryFrameAndTheCollections) {
  write_dump(path("d.bin"), {small_frame(0, 0.0), small_frame(500, 0.25)});
  const fs::path out = path("vtk");
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(dem::cli::cmd_export_vtk(path("d.bin"), out.string(), false), 0);
  ::testing::internal::GetCapturedStdout();
  for (const char* f : {"particles_0.vtp", "particles_500.vtp", "contacts_0.vtp",
                        "contacts_500.vtp", "particles.pvd", "contacts.pvd"})
    EXPECT_TRUE(fs::exists(out / f)) << f;

  const std::string pvd = slurp(out / "particles.pvd");
  EXPECT_NE(pvd.find("<DataSet timestep=\"0\" part=\"0\" file=\"particles_0.vtp\"/>"),
            std::string::npos)
      << pvd;
  EXPECT_NE(pvd.find("<DataSet timestep=\"0.25\" part=\"0\" file=\"particles_500.vtp\"/>"),
            std::string::npos)
      << pvd;

  const std::string p = slurp(out / "particles_500.vtp");
  EXPECT_NE(p.find("NumberOfPoints=\"3\" NumberOfVerts=\"3\""), std::string::npos);
  EXPECT_EQ(vtp_array<double>(p, "Points"), (std::vector<double>{0, 0, 0, 1, 0.5, 0, 2, 1, 3}));
  EXPECT_EQ(vtp_array<std::uint64_t>(p, "id"), (std::vector<std::uint64_t>{10, 11, 12}));
  EXPECT_EQ(vtp_array<double>(p, "radius"), (std::vector<double>{0.5, 0.6, 0.7}));
  EXPECT_EQ(vtp_array<double>(p, "velocity"), (std::vector<double>{1, 1, 1, 2, 2, 2, 3, 3, 3}));
  EXPECT_EQ(vtp_array<std::uint32_t>(p, "material"), (std::vector<std::uint32_t>{0, 1, 0}));
  EXPECT_EQ(vtp_array<std::int64_t>(p, "offsets"), (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_TRUE(p.ends_with("\n  </AppendedData>\n</VTKFile>\n"));

  const std::string c = slurp(out / "contacts_0.vtp");
  EXPECT_NE(c.find("NumberOfPoints=\"4\" NumberOfVerts=\"0\" NumberOfLines=\"2\""),
            std::string::npos);
  // Contact 0: centre of 10 to centre of 11. Contact 1 (image): centre of 12 to that
  // centre minus the branch vector.
  EXPECT_EQ(vtp_array<double>(c, "Points"),
            (std::vector<double>{0, 0, 0, 1, 0.5, 0, 2, 1, 3, 1.75, 0.5, 2.25}));
  EXPECT_EQ(vtp_array<std::int64_t>(c, "connectivity"), (std::vector<std::int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(vtp_array<std::int64_t>(c, "offsets"), (std::vector<std::int64_t>{2, 4}));
  EXPECT_EQ(vtp_array<double>(c, "fn"), (std::vector<double>{5.0, 2.0}));
  EXPECT_EQ(vtp_array<double>(c, "ft"), (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(vtp_array<double>(c, "overlap"), (std::vector<double>{0.01, 0.02}));
  EXPECT_EQ(vtp_array<std::int32_t>(c, "image"), (std::vector<std::int32_t>{0, 1}));
}

TEST_F(dumpfileCommands, ExportRefusesANonEmptyFolderUnlessOverwrite) {
  write_dump(path("d.bin"), {small_frame(0, 0.0), small_frame(500, 0.25)});
  const fs::path out = path("vtk");
  fs::create_directories(out);
  std::ofstream(out / "notes.txt") << "mine";
  std::ofstream(out / "particles_999.vtp") << "stale";
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(dem::cli::cmd_export_vtk(path("d.bin"), out.string(), false), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(out.string() + ": output folder exists and is not empty"), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(out / "particles_0.vtp"));

  ::testing::internal::CaptureStdout();
  EXPECT_EQ(dem::cli::cmd_export_vtk(path("d.bin"), out.string(), true), 0);
  ::testing::internal::GetCapturedStdout();
  EXPECT_TRUE(fs::exists(out / "particles_0.vtp"));
  EXPECT_FALSE(fs::exists(out / "particles_999.vtp"));  // an earlier export's frame
  EXPECT_TRUE(fs::exists(out / "notes.txt"));           // not ours: kept
}

TEST_F(dumpfileCommands, ExportOfABadDumpCreatesNothing) {
  std::ofstream(path("x.bin")) << "";
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(dem::cli::cmd_export_vtk(path("x.bin"), path("vtk"), false), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "dem export-vtk: " + path("x.bin") + ": empty file\n");
  EXPECT_FALSE(fs::exists(path("vtk")));
}

TEST_F(dumpfileCommands, ExportKeepsFramesOfTheSameStepApartAndSkipsATornTail) {
  write_dump(path("d.bin"), {small_frame(7, 0.0), small_frame(7, 0.5), small_frame(9, 1.0)});
  fs::resize_file(path("d.bin"), fs::file_size(path("d.bin")) - 1);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(dem::cli::cmd_export_vtk(path("d.bin"), path("vtk"), false), 0);
  ::testing::internal::GetCapturedStdout();
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("is torn"), std::string::npos);
  EXPECT_TRUE(fs::exists(path("vtk/particles_7.vtp")));
  EXPECT_TRUE(fs::exists(path("vtk/particles_7_1.vtp")));
  EXPECT_FALSE(fs::exists(path("vtk/particles_9.vtp")));
  const std::string pvd = slurp(path("vtk/contacts.pvd"));
  EXPECT_NE(pvd.find("file=\"contacts_7_1.vtp\""), std::string::npos) << pvd;
}

TEST_F(dumpfileCommands, ExportOfAContactWithAnUnknownParticleFails) {
  Frame f = small_frame(0, 0.0);
  f.c_id2[0] = 99;
  write_dump(path("d.bin"), {f});
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(dem::cli::cmd_export_vtk(path("d.bin"), path("vtk"), false), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("particle id 99"), std::string::npos) << err;
}
