// Files in and out: binary PLY round-trips through read_ply; ascii and
// big-endian PLY from other tools read; every malformed file is refused with
// its path and fault; particle CSVs read by column name with line-numbered
// errors; the spacing estimate recovers a lattice's spacing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mesh/lattice_shapes.hpp"
#include "mesh/mesh_measures.hpp"
#include "mesh/particles_csv.hpp"
#include "mesh/ply.hpp"
#include "mesh/spacing_estimate.hpp"
#include "mesh/surface_mesher.hpp"
#include "runtime/errors.hpp"

using namespace arfluid::mesh;
using Eigen::Vector3f;
namespace fs = std::filesystem;

namespace {

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("arfluid_mesh_io_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }
  fs::path dir_;
};

// Expects read() to throw InputError whose message names the file and contains `fault`.
template <class F>
void expect_input_error(F read, const std::string& file, const std::string& fault) {
  try {
    read();
    ADD_FAILURE() << "no error for " << file << " (expected '" << fault << "')";
  } catch (const arfluid::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find(fault), std::string::npos) << what;
  }
}

Mesh ball_mesh() {
  SurfaceParams p;
  p.particle_spacing = 0.01f;
  SurfaceMesher mesher(p);
  Mesh m;
  mesher.build(lattice_ball(Vector3f(0.1f, 0.2f, 0.3f), 0.04f, 0.01f), 17, 123456789, m);
  return m;
}

}  // namespace

using PlyTest = TempDir;
using CsvTest = TempDir;

TEST_F(PlyTest, BinaryRoundTripsExactly) {
  const Mesh m = ball_mesh();
  ASSERT_GT(m.triangle_count(), 100u);
  write_ply(path("ball.ply"), m);
  EXPECT_FALSE(fs::exists(path("ball.ply.tmp")));
  const Mesh r = read_ply(path("ball.ply"));
  EXPECT_EQ(r.positions, m.positions);
  EXPECT_EQ(r.normals, m.normals);
  EXPECT_EQ(r.indices, m.indices);
  EXPECT_EQ(r.frame_id, 17);
  EXPECT_EQ(r.t_ns, 123456789);
  EXPECT_TRUE(r.bounds.isApprox(m.bounds));
  // The header is what MeshLab and Blender expect.
  std::ifstream f(path("ball.ply"), std::ios::binary);
  std::string header((std::istreambuf_iterator<char>(f)), {});
  header = header.substr(0, header.find("end_header"));
  EXPECT_NE(header.find("format binary_little_endian 1.0\n"), std::string::npos);
  EXPECT_NE(header.find("element vertex " + std::to_string(m.positions.size()) + "\n"
                        "property float x\nproperty float y\nproperty float z\n"
                        "property float nx\nproperty float ny\nproperty float nz\n"),
            std::string::npos);
  EXPECT_NE(header.find("element face " + std::to_string(m.triangle_count()) +
                        "\nproperty list uchar uint vertex_indices\n"),
            std::string::npos);
  EXPECT_EQ(fs::file_size(path("ball.ply")), header.size() + 11 + m.positions.size() * 24 + m.triangle_count() * 13);
}

TEST_F(PlyTest, EmptyMeshRoundTrips) {
  Mesh empty;
  write_ply(path("empty.ply"), empty);
  const Mesh r = read_ply(path("empty.ply"));
  EXPECT_TRUE(r.positions.empty());
  EXPECT_TRUE(r.indices.empty());
  EXPECT_TRUE(r.bounds.isEmpty());
}

TEST_F(PlyTest, ReadsAsciiQuadsWithExtraPropertiesAndNoNormals) {
  // A unit cube as other tools write it: quads, colours, CRLF line ends.
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 8\r\n"
      "property float x\r\nproperty float y\r\nproperty float z\r\nproperty uchar red\r\n"
      "element face 6\r\nproperty list uchar int vertex_index\r\nend_header\r\n"
      "0 0 0 255\r\n1 0 0 255\r\n1 1 0 255\r\n0 1 0 255\r\n0 0 1 255\r\n1 0 1 255\r\n1 1 1 255\r\n0 1 1 255\r\n"
      "4 0 3 2 1\r\n4 4 5 6 7\r\n4 0 1 5 4\r\n4 2 3 7 6\r\n4 1 2 6 5\r\n4 0 4 7 3\r\n";
  const Mesh m = read_ply(write("cube.ply", text));
  ASSERT_EQ(m.positions.size(), 8u);
  EXPECT_EQ(m.triangle_count(), 12u);
  EXPECT_TRUE(check_edges(m).closed_manifold());
  EXPECT_NEAR(enclosed_volume(m), 1.0, 1e-6);
  EXPECT_NEAR(surface_area(m), 6.0, 1e-6);
  // Recomputed normals point out of the cube.
  for (size_t v = 0; v < 8; ++v) EXPECT_GT(m.normals[v].dot(m.positions[v] - Vector3f::Constant(0.5f)), 0.0f);
}

TEST_F(PlyTest, ReadsBigEndianDoublesAndSkipsOtherElements) {
  std::string data = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                     "property double z\nelement material 1\nproperty list ushort float shine\n"
                     "element face 1\nproperty list uchar uint vertex_indices\nend_header\n";
  auto be = [&](const void* p, size_t n) {
    const char* c = static_cast<const char*>(p);
    for (size_t i = 0; i < n; ++i) data.push_back(c[n - 1 - i]);
  };
  const double xyz[9] = {0, 0, 0, 2, 0, 0, 0, 3, 0};
  for (double v : xyz) be(&v, 8);
  const uint16_t two = 2;
  const float shine[2] = {0.5f, 0.25f};
  be(&two, 2);
  be(&shine[0], 4);
  be(&shine[1], 4);
  data.push_back(3);
  for (uint32_t i : {0u, 1u, 2u}) be(&i, 4);
  const Mesh m = read_ply(write("be.ply", data));
  ASSERT_EQ(m.positions.size(), 3u);
  EXPECT_EQ(m.positions[1], Vector3f(2, 0, 0));
  EXPECT_EQ(m.positions[2], Vector3f(0, 3, 0));
  ASSERT_EQ(m.indices, (MeshArray<uint32_t>{0, 1, 2}));
  EXPECT_NEAR(m.normals[0].z(), 1.0f, 1e-6f);
}

TEST_F(PlyTest, MalformedFilesAreRefusedWithPathAndFault) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string faces = "element face 1\nproperty list uchar uint vertex_indices\nend_header\n";
  struct Case {
    const char* name;
    std::string text;
    const char* fault;
  } cases[] = {
      {"not.ply", "solid cube\n", "not a PLY file"},
      {"no_end.ply", head, "no 'end_header'"},
      {"format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n", "unknown format"},
      {"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "unknown property type"},
      {"no_xyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n", "lacks x, y or z"},
      {"short.ply", head + faces + "0 0 0\n1 0 0\n", "vertex 2: the file ends inside it"},
      {"word.ply", head + faces + "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", "vertex 1: 'zero' is not a number"},
      {"index.ply", head + faces + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "face 0: refers to vertex 7"},
      {"nan.ply", head + faces + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "vertex 1: has a non-finite coordinate"},
      {"huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                   "property float y\nproperty float z\nend_header\n\x01\x02",
       "more than the file holds"},
  };
  for (const Case& c : cases) {
    const std::string p = write(c.name, c.text);
    expect_input_error([&] { read_ply(p); }, p, c.fault);
  }
  expect_input_error([&] { read_ply(path("missing.ply")); }, path("missing.ply"), "no such PLY file");
}

TEST_F(PlyTest, FailedWriteNamesTheFileAndLeavesNothing) {
  const std::string p = path("no/such/dir/out.ply");
  expect_input_error([&] { write_ply(p, ball_mesh()); }, p, "cannot write the mesh: its folder");
  EXPECT_FALSE(fs::exists(path("no")));
  // Overwriting replaces the old file whole.
  write_ply(path("m.ply"), ball_mesh());
  Mesh small;
  small.positions = {Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(0, 1, 0)};
  small.normals.assign(3, Vector3f::UnitZ());
  small.indices = {0, 1, 2};
  write_ply(path("m.ply"), small);
  EXPECT_EQ(read_ply(path("m.ply")).indices, small.indices);
}

TEST_F(CsvTest, ReadsTheSimDumpFormatByColumnName) {
  const auto p = read_particles_csv(
      write("a.csv", "id,x,y,z,vx,vy,vz\n0,0.1,0.2,0.3,0,0,0\n1,-1e-3,2.5E+0,4,1,1,1\n\n2, 7 ,8,9,0,0,0\r\n"));
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], Vector3f(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(p[1], Vector3f(-1e-3f, 2.5f, 4.0f));
  EXPECT_EQ(p[2], Vector3f(7, 8, 9));
  const auto q = read_particles_csv(write("b.csv", "z,y,x\n3,2,1\n"));
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0], Vector3f(1, 2, 3));
}

TEST_F(CsvTest, BadFilesNameTheFileAndLine) {
  struct Case {
    const char* name;
    const char* text;
    const char* fault;
  } cases[] = {
      {"empty.csv", "", "the particles CSV is empty"},
      {"newline.csv", "\n", "line 1: no header line"},
      {"cols.csv", "id,x,vx\n0,1,2\n", "line 1: the header lacks column y, z"},
      {"rows.csv", "id,x,y,z,vx,vy,vz\n\n", "no particle rows"},
      {"nan.csv", "id,x,y,z,vx,vy,vz\n0,1,2,3,0,0,0\n1,1,nan,3,0,0,0\n", "line 3: column y is nan"},
      {"inf.csv", "id,x,y,z,vx,vy,vz\n0,inf,2,3,0,0,0\n", "line 2: column x is inf"},
      {"big.csv", "id,x,y,z,vx,vy,vz\n0,1e300,2,3,0,0,0\n", "line 2: column x is 1e300"},
      {"short.csv", "id,x,y,z,vx,vy,vz\n0,1,2,3,0,0,0\n1,1,2\n", "line 3: 3 fields, but the header has 7"},
      {"long.csv", "id,x,y,z\n0,1,2,3\n1,1,2,3,4\n", "line 3: 5 fields, but the header has 4"},
      {"dup.csv", "id,x,y,z,x\n0,1,2,3,4\n", "line 1: column 'x' appears twice in the header"},
      {"noname.csv", "id,x,,y,z\n0,1,2,3,4\n", "line 1: header field 3 has no name"},
      {"word.csv", "id,x,y,z\n0,1,two,3\n", "line 2: column y: 'two' is not a number"},
      {"blank.csv", "id,x,y,z\n0,1,,3\n", "line 2: column y: '' is not a number"},
      {"id_neg.csv", "id,x,y,z\n-1,1,2,3\n", "line 2: column id: '-1' is not a whole number from 0 to 4294967295"},
      {"id_frac.csv", "id,x,y,z\n0,1,2,3\n1.5,1,2,3\n", "line 3: column id: '1.5' is not a whole number"},
      {"id_big.csv", "id,x,y,z\n4294967296,1,2,3\n", "line 2: column id: '4294967296' is not a whole number"},
      {"v_nan.csv", "id,x,y,z,vx,vy,vz\n0,1,2,3,0,0,nan\n", "line 2: column vz: 'nan' is not a finite number"},
      {"v_big.csv", "x,y,z,vx\n1,2,3,1e39\n", "line 2: column vx: '1e39' is not a finite number"},
  };
  for (const Case& c : cases) {
    const std::string p = write(c.name, c.text);
    expect_input_error([&] { read_particles_csv(p); }, p, c.fault);
  }
  expect_input_error([&] { read_particles_csv(path("missing.csv")); }, path("missing.csv"), "no such particles CSV");
}

TEST(SpacingEstimate, RecoversTheLatticeSpacing) {
  const auto all = [](const Vector3f&) { return true; };
  const auto block = lattice_fill(Vector3f::Zero(), Vector3f(0.2f, 0.1f, 0.05f), 0.0125f, all);
  EXPECT_NEAR(estimate_particle_spacing(block), 0.0125f, 1e-5f);
  const auto sheet = lattice_fill(Vector3f::Zero(), Vector3f(0.3f, 0.3f, 0.0f), 0.01f, all);
  EXPECT_NEAR(estimate_particle_spacing(sheet), 0.01f, 1e-5f);
  const auto line = lattice_fill(Vector3f(1, 1, 1), Vector3f(2, 1, 1), 0.1f, all);
  EXPECT_NEAR(estimate_particle_spacing(line), 0.1f, 1e-5f);
  EXPECT_THROW(estimate_particle_spacing(std::vector<Vector3f>{Vector3f::Zero()}), std::invalid_argument);
  EXPECT_THROW(estimate_particle_spacing(std::vector<Vector3f>(4, Vector3f::Ones())), std::invalid_argument);
}
