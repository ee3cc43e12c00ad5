// The surface of particle liquids: the colour field matches a brute-force sum;
// a lattice ball meshes to a closed, outward, edge-manifold surface whose volume
// and area match the sphere its iso-level implies; drops stay apart; a thin
// sheet stays closed; shifting the particles off the grid changes nothing that
// matters; the narrow band stays narrow; the optional passes do what they say.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mesh/colour_field.hpp"
#include "mesh/lattice_shapes.hpp"
#include "mesh/mesh_components.hpp"
#include "mesh/mesh_measures.hpp"
#include "mesh/surface_mesher.hpp"

using namespace arfluid::mesh;
using Eigen::Vector3f;

namespace {

constexpr float kS = 0.01f;  // particle spacing: 1 cm

SurfaceParams params() {
  SurfaceParams p;
  p.particle_spacing = kS;
  return p;
}

// c_s(x) of eq. 7 by brute force over all particles.
double colour_at(const std::vector<Vector3f>& particles, const Vector3f& x, float h) {
  double c = 0;
  for (const Vector3f& p : particles) c += kS * kS * kS * colour_kernel((p - x).squaredNorm(), h);
  return c;
}

// The radius of the sphere the iso-level implies: along rays from the ball's
// centre, where the brute-force colour field crosses T (bisection), averaged
// over many directions (the lattice makes it vary by a fraction of a percent).
double iso_radius(const std::vector<Vector3f>& ball, const Vector3f& centre, float ball_radius, float h, float iso) {
  std::mt19937 rng(11);
  std::normal_distribution<float> g;
  double sum = 0;
  const int rays = 64;
  for (int r = 0; r < rays; ++r) {
    const Vector3f d = Vector3f(g(rng), g(rng), g(rng)).normalized();
    double lo = ball_radius - h, hi = ball_radius + h;
    EXPECT_GT(colour_at(ball, centre + lo * d, h), iso);
    EXPECT_LT(colour_at(ball, centre + hi * d, h), iso);
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (colour_at(ball, centre + static_cast<float>(mid) * d, h) > iso ? lo : hi) = mid;
    }
    sum += 0.5 * (lo + hi);
  }
  return sum / rays;
}

size_t components(const Mesh& m) {
  MeshComponents c;
  return c.label(m);
}

void expect_closed(const Mesh& m, const char* what) {
  const EdgeReport r = check_edges(m);
  EXPECT_TRUE(r.closed_manifold()) << what << ": edges " << r.edges << ", boundary " << r.boundary_edges
                                   << ", non-manifold " << r.non_manifold_edges << ", misoriented "
                                   << r.misoriented_edges;
  EXPECT_GT(enclosed_volume(m), 0.0) << what;
  for (const Vector3f& n : m.normals) ASSERT_NEAR(n.norm(), 1.0f, 1e-3f) << what;
}

std::vector<Vector3f> shifted(std::vector<Vector3f> p, const Vector3f& by) {
  for (Vector3f& x : p) x += by;
  return p;
}

}  // namespace

TEST(ColourField, MatchesBruteForceOnEveryStoredNodeAndVanishesElsewhere) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.04f, 0.04f);
  std::vector<Vector3f> particles(400);
  for (Vector3f& p : particles) p = Vector3f(u(rng), u(rng), 0.5f * u(rng)) + Vector3f(0.3f, -0.2f, 0.1f);
  const float h = 2 * kS, cell = 0.5f * kS;
  ColourFieldBuilder builder;
  BrickField field;
  builder.build(particles, {h, kS * kS * kS, cell}, field);
  ASSERT_GT(field.active_count(), 0);
  for (int s = 0; s < field.active_count(); s += 3) {
    const Eigen::Vector3i node0 = field.brick_of_slot(s) * BrickField::kBrick;
    for (int l = 0; l < BrickField::kBrickNodes; l += 7) {
      const Eigen::Vector3i n = node0 + Eigen::Vector3i(l % 8, (l / 8) % 8, l / 64);
      const Vector3f x = field.origin() + cell * n.cast<float>();
      ASSERT_NEAR(field.values(s)[l], colour_at(particles, x, h), 1e-4) << "node " << n.transpose();
    }
  }
  const Eigen::Vector3i dims = field.node_dims();
  std::uniform_int_distribution<int> ni(0, dims.x() - 1), nj(0, dims.y() - 1), nk(0, dims.z() - 1);
  for (int t = 0; t < 3000; ++t) {
    const Eigen::Vector3i n(ni(rng), nj(rng), nk(rng));
    if (field.slot_of(n / BrickField::kBrick) >= 0) continue;
    ASSERT_EQ(colour_at(particles, field.origin() + cell * n.cast<float>(), h), 0.0) << "unstored node " << n.transpose();
  }
}

TEST(SurfaceMesher, BallIsClosedOutwardAndMatchesItsIsoSphere) {
  const Vector3f centre(0.12f, -0.05f, 0.3f);
  const float ball_radius = 8 * kS;
  const std::vector<Vector3f> ball = lattice_ball(centre, ball_radius, kS);
  SurfaceMesher mesher(params());
  Mesh m;
  mesher.build(ball, 42, 1'000'000, m);
  EXPECT_EQ(m.frame_id, 42);
  EXPECT_EQ(m.t_ns, 1'000'000);
  expect_closed(m, "ball");
  EXPECT_EQ(components(m), 1u);
  for (size_t v = 0; v < m.positions.size(); ++v) {
    const Vector3f radial = (m.positions[v] - centre).normalized();
    ASSERT_GT(m.normals[v].dot(radial), 0.9f) << "vertex " << v << " normal points inward or sideways";
  }
  const SurfaceParams p = mesher.params();
  const double r_iso = iso_radius(ball, centre, ball_radius, p.kernel_radius, p.iso_threshold);
  // The continuum estimate: each particle stands for s^3, so the liquid is the
  // ball of volume N s^3; T = 0.5 sits on that boundary for a flat face, a
  // little inside it on a curved one.
  const double r_continuum = std::cbrt(3.0 * ball.size() / (4.0 * M_PI)) * kS;
  EXPECT_NEAR(r_iso, r_continuum, 0.05 * r_continuum);
  const double volume = 4.0 / 3.0 * M_PI * r_iso * r_iso * r_iso;
  const double area = 4.0 * M_PI * r_iso * r_iso;
  EXPECT_NEAR(enclosed_volume(m), volume, 0.05 * volume);
  EXPECT_NEAR(surface_area(m), area, 0.05 * area);
  RecordProperty("iso_radius_over_spacing", std::to_string(r_iso / kS));
  RecordProperty("continuum_radius_over_spacing", std::to_string(r_continuum / kS));
  std::printf("ball of %zu particles: iso radius %.4f s, continuum radius %.4f s, mesh volume / iso sphere %.4f, "
              "area / iso sphere %.4f\n",
              ball.size(), r_iso / kS, r_continuum / kS, enclosed_volume(m) / volume, surface_area(m) / area);
}

TEST(SurfaceMesher, TwoDropsGiveTwoClosedComponents) {
  const float r = 4 * kS;
  std::vector<Vector3f> drops = lattice_ball(Vector3f::Zero(), r, kS);
  const std::vector<Vector3f> second = lattice_ball(Vector3f(2 * r + 7 * kS, 0, 0), r, kS);
  drops.insert(drops.end(), second.begin(), second.end());
  SurfaceMesher mesher(params());
  Mesh m;
  mesher.build(drops, m);
  expect_closed(m, "two drops");
  EXPECT_EQ(components(m), 2u);
}

TEST(SurfaceMesher, ThinSheetStaysClosed) {
  // Two particle layers, flat and then turned 30 degrees about a skew axis.
  const std::vector<Vector3f> sheet =
      lattice_fill(Vector3f::Zero(), Vector3f(24 * kS, 24 * kS, kS), kS, [](const Vector3f&) { return true; });
  ASSERT_EQ(sheet.size(), 25u * 25u * 2u);
  const Eigen::Matrix3f turn = Eigen::AngleAxisf(0.5236f, Vector3f(1, 2, 0.5f).normalized()).toRotationMatrix();
  std::vector<Vector3f> turned;
  for (const Vector3f& p : sheet) turned.push_back(turn * p);
  SurfaceMesher mesher(params());
  Mesh m;
  const std::vector<Vector3f>* shapes[] = {&sheet, &turned};
  for (const std::vector<Vector3f>* s : shapes) {
    mesher.build(*s, m);
    expect_closed(m, s == &sheet ? "flat sheet" : "turned sheet");
    EXPECT_EQ(components(m), 1u);
    // Both faces are there: area about twice the sheet's.
    const double face = 25.0 * 25.0 * kS * kS;
    EXPECT_GT(surface_area(m), 1.9 * face);
  }
}

TEST(SurfaceMesher, OffGridTranslationChangesAreaAndVolumeByUnderOnePercent) {
  const std::vector<Vector3f> ball = lattice_ball(Vector3f::Zero(), 6 * kS, kS);
  SurfaceMesher mesher(params());
  Mesh a, b;
  mesher.build(ball, a);
  const float cell = mesher.params().cell_size;
  for (const Vector3f& by : {Vector3f(0.37f * cell, 0.71f * cell, 0.13f * cell), Vector3f(1.5031f, -2.2577f, 0.7143f)}) {
    mesher.build(shifted(ball, by), b);
    EXPECT_NEAR(surface_area(b), surface_area(a), 0.01 * surface_area(a)) << "shift " << by.transpose();
    EXPECT_NEAR(enclosed_volume(b), enclosed_volume(a), 0.01 * enclosed_volume(a)) << "shift " << by.transpose();
    EXPECT_TRUE(check_edges(b).closed_manifold());
  }
}

TEST(SurfaceMesher, EmptyAndNonFiniteInputGiveAnEmptyMesh) {
  SurfaceMesher mesher(params());
  Mesh m;
  mesher.build(lattice_ball(Vector3f::Zero(), 3 * kS, kS), m);
  ASSERT_FALSE(m.indices.empty());
  mesher.build({}, m);
  EXPECT_TRUE(m.positions.empty());
  EXPECT_TRUE(m.normals.empty());
  EXPECT_EQ(m.triangle_count(), 0u);
  EXPECT_TRUE(m.bounds.isEmpty());
  const std::vector<Vector3f> nan(5, Vector3f::Constant(std::nanf("")));
  mesher.build(nan, m);
  EXPECT_EQ(m.triangle_count(), 0u);
  // A NaN among good particles is skipped, not spread.
  std::vector<Vector3f> ball = lattice_ball(Vector3f::Zero(), 4 * kS, kS);
  Mesh clean;
  mesher.build(ball, clean);
  ball.push_back(Vector3f(0, std::numeric_limits<float>::infinity(), 0));
  mesher.build(ball, m);
  EXPECT_EQ(m.positions, clean.positions);
  EXPECT_EQ(m.indices, clean.indices);
}

TEST(SurfaceMesher, RefusesALatticeTooWideToMesh) {
  // One stray particle 40 m away in every direction: 8000^3 cells of 5 mm.
  std::vector<Vector3f> p = lattice_ball(Vector3f::Zero(), 3 * kS, kS);
  p.push_back(Vector3f(40, 40, 40));
  SurfaceMesher mesher(params());
  Mesh m;
  EXPECT_THROW(mesher.build(p, m), std::length_error);
  // The mesher stays usable.
  p.pop_back();
  mesher.build(p, m);
  EXPECT_TRUE(check_edges(m).closed_manifold());
}

TEST(SurfaceMesher, ReusedMesherGivesTheSameMeshAsAFreshOne) {
  SurfaceMesher reused(params());
  Mesh m;
  reused.build(lattice_ball(Vector3f::Zero(), 7 * kS, kS), m);
  const std::vector<Vector3f> small = lattice_ball(Vector3f(0.5f, 0.5f, 0.5f), 3 * kS, kS);
  reused.build(small, m);
  SurfaceMesher fresh(params());
  Mesh f;
  fresh.build(small, f);
  EXPECT_EQ(m.positions, f.positions);
  EXPECT_EQ(m.normals, f.normals);
  EXPECT_EQ(m.indices, f.indices);
}

TEST(SurfaceMesher, NarrowBandIgnoresTheEmptyBox) {
  // A diagonal sheet spans a large box but fills little of it.
  const float side = 40 * kS;
  const Vector3f n = Vector3f(1, 1, 1).normalized();
  const std::vector<Vector3f> sheet = lattice_fill(Vector3f::Zero(), Vector3f::Constant(side), kS, [&](const Vector3f& p) {
    return std::abs(n.dot(p - Vector3f::Constant(side / 2))) <= 1.01f * kS;
  });
  SurfaceMesher mesher(params());
  Mesh m;
  mesher.build(sheet, m);
  expect_closed(m, "diagonal sheet");
  const auto& st = mesher.last_stats();
  const double stored = static_cast<double>(st.field_bricks) * BrickField::kBrickNodes;
  EXPECT_LT(stored, 0.5 * static_cast<double>(st.box_nodes));
  EXPECT_LT(static_cast<double>(st.surface_bricks) * BrickField::kBrickNodes, 0.5 * static_cast<double>(st.box_nodes));
}

TEST(SurfaceMesher, SpeckRemovalDropsOnlySmallComponents) {
  std::vector<Vector3f> p = lattice_ball(Vector3f::Zero(), 6 * kS, kS);
  const std::vector<Vector3f> speck =
      lattice_fill(Vector3f::Constant(0.2f), Vector3f::Constant(0.2f + 2 * kS), kS, [](const Vector3f&) { return true; });
  p.insert(p.end(), speck.begin(), speck.end());
  SurfaceParams sp = params();
  SurfaceMesher plain(sp);
  Mesh m;
  plain.build(p, m);
  MeshComponents labels;
  ASSERT_EQ(labels.label(m), 2u);
  size_t triangles[2] = {0, 0};
  for (size_t t = 0; t < m.indices.size(); t += 3) ++triangles[labels.vertex_component()[m.indices[t]]];
  const size_t speck_triangles = std::min(triangles[0], triangles[1]);
  const size_t ball_triangles = std::max(triangles[0], triangles[1]);
  ASSERT_LT(speck_triangles, ball_triangles);
  sp.min_component_triangles = speck_triangles + 1;
  SurfaceMesher filtered(sp);
  Mesh f;
  filtered.build(p, f);
  EXPECT_EQ(components(f), 1u);
  expect_closed(f, "ball without speck");
  EXPECT_EQ(f.triangle_count(), ball_triangles);
  EXPECT_LT(f.bounds.max().x(), 0.1f) << "the ball, not the speck, was kept";
  sp.min_component_triangles = speck_triangles;
  SurfaceMesher lenient(sp);
  lenient.build(p, f);
  EXPECT_EQ(components(f), 2u) << "a component of exactly the threshold stays";
}

TEST(SurfaceMesher, TaubinSmoothingKeepsVolumeAndEvensTheRadius) {
  const Vector3f centre = Vector3f::Zero();
  const std::vector<Vector3f> ball = lattice_ball(centre, 7 * kS, kS);
  SurfaceParams sp = params();
  SurfaceMesher raw(sp);
  sp.taubin_steps = 10;
  SurfaceMesher smooth(sp);
  Mesh a, b;
  raw.build(ball, a);
  smooth.build(ball, b);
  expect_closed(b, "smoothed ball");
  EXPECT_NEAR(enclosed_volume(b), enclosed_volume(a), 0.01 * enclosed_volume(a));
  auto radius_spread = [&](const Mesh& m) {
    double sum = 0, sum2 = 0;
    for (const Vector3f& p : m.positions) {
      const double r = (p - centre).norm();
      sum += r;
      sum2 += r * r;
    }
    const double mean = sum / m.positions.size();
    return std::sqrt(sum2 / m.positions.size() - mean * mean) / mean;
  };
  EXPECT_LT(radius_spread(b), radius_spread(a));
  for (size_t v = 0; v < b.positions.size(); ++v) ASSERT_GT(b.normals[v].dot((b.positions[v] - centre).normalized()), 0.9f);
}

TEST(SurfaceParams, DefaultsFollowTheSpacingAndBadValuesAreRefused) {
  const SurfaceParams p = params().resolved();
  EXPECT_FLOAT_EQ(p.cell_size, 0.5f * kS);
  EXPECT_FLOAT_EQ(p.kernel_radius, 2.0f * kS);
  EXPECT_FLOAT_EQ(p.iso_threshold, 0.5f);
  EXPECT_THROW(SurfaceMesher(SurfaceParams{}), std::invalid_argument);
  SurfaceParams bad = params();
  bad.iso_threshold = -1;
  EXPECT_THROW(SurfaceMesher{bad}, std::invalid_argument);
  bad = params();
  bad.taubin_steps = 2;
  bad.taubin_mu = 0.1f;
  EXPECT_THROW(SurfaceMesher{bad}, std::invalid_argument);
}
