// Scene files: the shipped scenes load; every malformed scene gives its own message, naming
// the file, the key and the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "dem/scene/scene.hpp"
#include "dem/scene/toml_reader.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using dem::scene::InputError;
using dem::scene::load_scene;

TEST(Scene, PeerSceneLoads) {
  auto sc = load_scene(std::string(DEM_SOURCE_DIR) + "/scenes/bench/peer-4k.toml");
  EXPECT_EQ(sc->sim.particles().size(), 4000u);
  EXPECT_EQ(sc->sim.walls.size(), 6u);
  EXPECT_EQ(sc->steps, 30000u);
  EXPECT_DOUBLE_EQ(sc->sim.params.dt, 5e-7);
  EXPECT_DOUBLE_EQ(sc->sim.walls[5].velocity.z(), -0.01);
  // No dumps: nothing reads the accumulated rotation, so it is not integrated.
  EXPECT_FALSE(sc->sim.params.accumulate_rotation);
}

TEST(Scene, RotationIsAccumulatedWhenTheSceneWritesDumps) {
  auto sc = load_scene(std::string(DEM_SOURCE_DIR) + "/scenes/triaxial/mono-periodic.toml");
  EXPECT_GT(sc->output.dump_interval, 0u);
  EXPECT_TRUE(sc->sim.params.accumulate_rotation);
}

TEST(Scene, EveryBadSceneHasItsOwnMessage) {
  const fs::path dir = fs::path(DEM_SOURCE_DIR) / "tests/data/bad_scenes";
  std::set<std::string> messages;
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".toml") continue;
    std::string expect;
    {
      std::ifstream in(e.path());
      std::string first;
      std::getline(in, first);
      const std::string tag = "# expect: ";
      if (first.rfind(tag, 0) == 0) expect = first.substr(tag.size());
    }
    if (e.path().filename() == "empty_file.toml")
      expect = "empty_file.toml:1: key 'material': at least one [[material]] is required";
    ASSERT_FALSE(expect.empty()) << e.path() << " has no '# expect:' line";
    // Load through a relative path, as a user would type it.
    const std::string rel = "bad_scenes/" + e.path().filename().string();
    const fs::path cwd = fs::current_path();
    fs::current_path(dir.parent_path());
    std::string msg;
    try {
      load_scene(rel);
    } catch (const InputError& err) {
      msg = err.what();
    }
    fs::current_path(cwd);
    EXPECT_NE(msg.find(expect), std::string::npos)
        << e.path().filename() << "\n  expected: " << expect << "\n  got: " << msg;
    messages.insert(msg);
    ++n;
  }
  EXPECT_GE(n, 15);
  EXPECT_EQ(messages.size(), std::size_t(n)) << "two bad scenes share a message";
}

TEST(Scene, InlineParticleListLoads) {
  const fs::path f = dem::test::scratch_path("dem_test_inline_list") += ".toml";
  {
    std::ofstream out(f);
    out << "[simulation]\nsteps = 10\ndt = 1e-7\n\n[[material]]\nname = \"glass\"\n"
           "youngs_modulus = 4.8e10\npoisson_ratio = 0.2\ndensity = 2800.0\n\n[particles]\n"
           "material = \"glass\"\nlist = [[0.0, 0.0, 0.0, 0.001],\n"
           "        [0.01, 0, 0, 0.002, 1.5, 0, 0]]  # the second with a velocity\n";
  }
  auto sc = load_scene(f.string());
  const auto& p = sc->sim.particles();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p.radius[1], 0.002);
  EXPECT_DOUBLE_EQ(p.x[1], 0.01);
  EXPECT_DOUBLE_EQ(p.vx[1], 1.5);
  fs::remove(f);
}
