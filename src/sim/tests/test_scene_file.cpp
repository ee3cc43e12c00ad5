// The scene-file loader: every key read, defaults kept, and each kind of bad
// input rejected with the file and the key in one message.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include "runtime/errors.hpp"
#include "sim/scene_file.hpp"
#include "sim/simulation.hpp"

using namespace arfluid::sim;

namespace {

std::string write_scene(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "arfluid_scene_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << "%YAML:1.0\n---\n" << text;
  return path;
}

const char* kGood = R"(particle_spacing: 0.01
rate: 240
gravity: [0, 0, -9.0]
container: { min: [0, 0, 0], max: [0.5, 0.2, 0.4], contact_angle: 40 }
blocks:
  - { min: [0, 0, 0], max: [0.1, 0.2, 0.2] }
drops:
  - { centre: [0.3, 0.1, 0.3], radius: 0.02 }
  - { centre: [0.3, 0.1, 0.3], radii: [0.01, 0.02, 0.03] }
solids:
  - type: sphere
    radius: 0.03
    contact_angle: 120
    attach: tool
    position: [0.0, 0.0, 0.05]
    rotation: [1, 0, 0, 0]
  - type: capsule
    radius: 0.02
    half_length: 0.05
    position: [0.3, 0.1, 0.1]
    path:
      - { t: 0.0, position: [0.3, 0.1, 0.1] }
      - { t: 1.0, position: [0.4, 0.1, 0.1], rotation: [0.7071068, 0.7071068, 0, 0] }
  - { type: box, half_extents: [0.05, 0.05, 0.02], position: [0.3, 0.1, 0.02] }
fluid:
  stiffness: 1500
  viscosity_linear: 0.5
  springs: 1
  relaxation_cfl: 0.3
  max_substeps: 12
  surface_tension: 0.05
  mass_density: 1200
  capillary_cfl: 0.2
)";

// Replaces `from` in kGood by `to` (once) and expects the load to fail with all `needles` in the message.
void expect_rejected(const std::string& from, const std::string& to, std::initializer_list<std::string> needles) {
  std::string text = kGood;
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const std::string path = write_scene("bad.yaml", text);
  try {
    load_scene(path);
    FAIL() << "accepted: " << to;
  } catch (const arfluid::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    for (const auto& n : needles) EXPECT_NE(what.find(n), std::string::npos) << "'" << n << "' not in: " << what;
  }
}

}  // namespace

TEST(SceneFile, ReadsEveryKey) {
  const SceneDesc s = load_scene(write_scene("good.yaml", kGood));
  EXPECT_FLOAT_EQ(s.particle_spacing, 0.01f);
  EXPECT_DOUBLE_EQ(s.rate, 240);
  EXPECT_FLOAT_EQ(s.gravity.z(), -9.0f);
  EXPECT_FLOAT_EQ(s.container.max.y(), 0.2f);
  ASSERT_EQ(s.blocks.size(), 1u);
  EXPECT_FLOAT_EQ(s.blocks[0].max.z(), 0.2f);
  ASSERT_EQ(s.solids.size(), 3u);
  EXPECT_EQ(s.solids[0].type, SolidType::sphere);
  EXPECT_EQ(s.solids[0].attach, Attach::tool);
  EXPECT_FLOAT_EQ(s.solids[0].position.z(), 0.05f);
  EXPECT_EQ(s.solids[1].type, SolidType::capsule);
  EXPECT_FLOAT_EQ(s.solids[1].half_length, 0.05f);
  ASSERT_EQ(s.solids[1].path.size(), 2u);
  EXPECT_FLOAT_EQ(s.solids[1].path[1].position.x(), 0.4f);
  EXPECT_NEAR(s.solids[1].path[1].rotation.x(), 0.7071068f, 1e-6f);
  EXPECT_EQ(s.solids[2].type, SolidType::box);
  EXPECT_EQ(s.solids[2].attach, Attach::world);
  EXPECT_FLOAT_EQ(s.solids[2].half_extents.x(), 0.05f);
  EXPECT_EQ(s.fluid.stiffness, 1500.0f);
  EXPECT_EQ(s.fluid.viscosity_linear, 0.5f);
  EXPECT_EQ(s.fluid.springs, true);
  EXPECT_EQ(s.fluid.max_substeps, 12);
  EXPECT_EQ(s.fluid.relaxation_cfl, 0.3f);
  EXPECT_FALSE(s.fluid.near_stiffness.has_value());
  EXPECT_EQ(s.container_contact_angle, 40.0f);
  ASSERT_EQ(s.drops.size(), 2u);
  EXPECT_FLOAT_EQ(s.drops[0].radii.y(), 0.02f);
  EXPECT_FLOAT_EQ(s.drops[1].radii.z(), 0.03f);
  EXPECT_FLOAT_EQ(s.drops[1].centre.x(), 0.3f);
  EXPECT_EQ(s.solids[0].contact_angle, 120.0f);
  EXPECT_FALSE(s.solids[1].contact_angle.has_value());
  EXPECT_EQ(s.fluid.surface_tension, 0.05f);
  EXPECT_EQ(s.fluid.mass_density, 1200.0f);
  EXPECT_EQ(s.fluid.capillary_cfl, 0.2f);
}

TEST(SceneFile, DefaultsGravityAndRate) {
  const SceneDesc s = load_scene(write_scene("min.yaml", R"(particle_spacing: 0.02
container: { min: [0, 0, 0], max: [1, 1, 1] }
blocks: [ { min: [0, 0, 0], max: [0.2, 0.2, 0.2] } ]
)"));
  EXPECT_EQ(s.gravity, Eigen::Vector3f(0, 0, -9.81f));
  EXPECT_DOUBLE_EQ(s.rate, 120);
  EXPECT_TRUE(s.solids.empty());
}

TEST(SceneFile, RejectsBadInputNamingTheKey) {
  expect_rejected("particle_spacing: 0.01", "particle_spacing: -0.01", {"particle_spacing", "outside the sane range 0.0001 to 1 m"});
  expect_rejected("rate: 240", "rate: 240\nrate: 120", {"rate", "given twice"});
  expect_rejected("  stiffness: 1500", "  stiffness: 1.0e30", {"fluid.stiffness", "outside the sane range", "times the default"});
  expect_rejected("  relaxation_cfl: 0.3", "  relaxation_cfl: 5", {"fluid.relaxation_cfl", "outside the sane range"});
  expect_rejected("contact_angle: 120", "contact_angle: 200", {"solids[0].contact_angle", "outside the sane range"});
  expect_rejected("contact_angle: 40", "contact_angle: -1", {"container.contact_angle", "outside the sane range"});
  expect_rejected("  surface_tension: 0.05", "  surface_tension: 50", {"fluid.surface_tension", "outside the sane range"});
  expect_rejected("radius: 0.02 }", "radius: 0.02, radii: [1, 1, 1] }", {"drops[0]", "one of them"});
  expect_rejected("particle_spacing: 0.01", "particle_spacing: 0.0001", {"blocks", "particles", "GB"});
  expect_rejected("type: sphere", "type: torus", {"solids[0].type", "torus"});
  expect_rejected("rate: 240", "rate: 240\nviscosity: 3", {"viscosity", "unknown key"});
  expect_rejected("  stiffness: 1500", "  stiffnes: 1500", {"fluid.stiffnes", "unknown key"});
  expect_rejected("max: [0.1, 0.2, 0.2]", "max: [0.1, 0.2, 0.9]", {"blocks[0]", "not inside the container"});
  expect_rejected("blocks:\n  - { min: [0, 0, 0], max: [0.1, 0.2, 0.2] }\ndrops:\n  - { centre: [0.3, 0.1, 0.3], radius: 0.02 }\n  - { centre: [0.3, 0.1, 0.3], radii: [0.01, 0.02, 0.03] }", "blocks: []", {"blocks", "no fluid"});
  expect_rejected("blocks:\n  - { min: [0, 0, 0], max: [0.1, 0.2, 0.2] }\ndrops:\n  - { centre: [0.3, 0.1, 0.3], radius: 0.02 }\n  - { centre: [0.3, 0.1, 0.3], radii: [0.01, 0.02, 0.03] }", "", {"blocks", "no fluid"});
  expect_rejected("radius: 0.03", "radius: [1, 2]", {"solids[0].radius", "number"});
  expect_rejected("    half_length: 0.05\n", "", {"solids[1].half_length", "missing"});
  expect_rejected("position: [0.0, 0.0, 0.05]", "position: [0.0, 0.05]", {"solids[0].position", "3 numbers"});
  expect_rejected("rotation: [1, 0, 0, 0]", "rotation: [2, 0, 0, 0]", {"solids[0].rotation", "unit"});
  expect_rejected("{ t: 1.0,", "{ t: 0.0,", {"solids[1].path[1].t", "increase"});
  expect_rejected("attach: tool", "attach: hand", {"solids[0].attach", "hand"});
  expect_rejected("springs: 1", "springs: maybe", {"fluid.springs"});
  expect_rejected("container: { min: [0, 0, 0], max: [0.5, 0.2, 0.4], contact_angle: 40 }", "container: { min: [0, 0, 0], max: [0.5, 0.2, 0] }",
                  {"container", "exceed"});
}

TEST(SceneFile, RejectsMissingAndMalformedFiles) {
  EXPECT_THROW(load_scene("/nonexistent/scene.yaml"), arfluid::InputError);
  const std::string bad = write_scene("malformed.yaml", "particle_spacing: [0.01\ncontainer: {\n");
  try {
    load_scene(bad);
    FAIL();
  } catch (const arfluid::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos);
  }
}

// Every scene shipped in calib/scenes loads, fills, and steps.
TEST(SceneFile, ShippedScenesLoadAndStep) {
  const char* root = std::getenv("ARFLUID_SOURCE_DIR");
  ASSERT_NE(root, nullptr) << "ARFLUID_SOURCE_DIR is not set";
  const std::filesystem::path dir = std::filesystem::path(root) / "calib" / "scenes";
  const std::map<std::string, std::pair<size_t, size_t>> expected = {
      {"tank_ball.yaml", {700, 900}},    {"tank_ball_10k.yaml", {9000, 10500}}, {"tank_ball_20k.yaml", {18000, 22000}},
      {"drop_on_box.yaml", {400, 1000}},
      {"dam_break.yaml", {1900, 2100}}, {"cream_pour.yaml", {500, 1000}}, {"dam_break_1m.yaml", {6859, 6859}}};
  size_t found = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string name = entry.path().filename().string();
    SCOPED_TRACE(name);
    ASSERT_TRUE(expected.count(name)) << "a scene without an expected size";
    const SceneDesc scene = load_scene(entry.path().string());
    Simulation sim(scene, entry.path().string());
    EXPECT_GE(sim.particle_count(), expected.at(name).first);
    EXPECT_LE(sim.particle_count(), expected.at(name).second);
#ifndef ARFLUID_ASAN
    for (int k = 0; k < 2; ++k) {
      sim.drive_solids_by_path();
      ASSERT_TRUE(sim.step());
      EXPECT_EQ(sim.last_step().penetrations, 0u);
    }
#endif
    ++found;
  }
  EXPECT_EQ(found, expected.size());
}
