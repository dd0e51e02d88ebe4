// The bake: counts, masses, stiffness mapping, the OBJ loader, selectors.
#include "helpers.h"

#include <gtest/gtest.h>

namespace drape::test {
namespace {

TEST(Grid, SpringCountsAndMass) {
  const int nu = 7, nv = 5;
  Settings s = load_scene("hanging", {{"cloth.grid", "[7, 5]"}, {"cloth.size", "[0.6, 0.4]"}});
  const Model m = build_model(s);
  EXPECT_EQ(m.particle_count, std::size_t(nu * nv));
  std::size_t kinds[3] = {0, 0, 0};
  for (SpringKind k : m.springs.kind) ++kinds[int(k)];
  EXPECT_EQ(kinds[0], std::size_t((nu - 1) * nv + nu * (nv - 1)));
  EXPECT_EQ(kinds[1], std::size_t(2 * (nu - 1) * (nv - 1)));
  EXPECT_EQ(kinds[2], std::size_t((nu - 2) * nv + nu * (nv - 2)));
  EXPECT_EQ(m.triangles.size(), std::size_t(6 * (nu - 1) * (nv - 1)));
  EXPECT_NEAR(m.total_mass, s.material.density * 0.6 * 0.4, 1e-15);
  // Corners carry a quarter cell, edges half, interior a whole one.
  const double cell = s.material.density * 0.1 * 0.1;
  EXPECT_NEAR(m.mass[0], cell / 4, 1e-15);
  EXPECT_NEAR(m.mass[1], cell / 2, 1e-15);
  EXPECT_NEAR(m.mass[nu + 1], cell, 1e-15);
}

TEST(Grid, StiffnessIsPerWidthSoItDoesNotDependOnSpacing) {
  for (const char* grid : {"[11, 11]", "[41, 41]"}) {
    const Settings s = load_scene("hanging", {{"cloth.grid", grid}});
    const Model m = build_model(s);
    const int nu = s.cloth.nu;
    // Horizontal spring in row 0 (border: half a strip) and in row 1 (a whole strip).
    EXPECT_NEAR(m.springs.stiffness[0], 0.5 * s.material.stretch_warp, 1e-9) << grid;
    EXPECT_NEAR(m.springs.stiffness[std::size_t(nu - 1)], s.material.stretch_warp, 1e-9) << grid;
    // Total stiffness of the rows across the sheet = stretch * height / width for any spacing.
    double total = 0.0;
    for (int j = 0; j < s.cloth.nv; ++j) total += m.springs.stiffness[std::size_t(j * (nu - 1))];
    EXPECT_NEAR(total / (nu - 1), s.material.stretch_warp * s.cloth.height / s.cloth.width, 1e-9)
        << grid;
  }
}

// Shear: a sheared grid stores the membrane's 1/2 G gamma^2 per unit area, square cells or not,
// with crossed diagonals and with the triangles' shared diagonal alone. Folding the sheet along
// a line of shared diagonals keeps every triangle's shape: shared diagonals store nothing, and
// crossed ones, one of which crosses the fold, resist it (a spurious bending stiffness).
TEST(Grid, ShearIsTheMembranesAndSharedDiagonalsFoldFreely) {
  constexpr double kShear = 50.0, kGamma = 1e-4;
  auto scene = [&](const std::string& grid, const char* diagonals) {
    return load_scene_text(
        fmt::format("[cloth]\ngrid = {}\nsize = [0.2, 0.2]\ncenter = [0, 0, 0]\n"
                    "diagonals = \"{}\"\n[material]\nstretch = 0\nshear = {}\nbend = 0\n",
                    grid, diagonals, kShear),
        "shear.toml", "shear", "");
  };
  for (const char* diagonals : {"crossed", "shared"})
    for (const char* grid : {"[11, 11]", "[11, 21]"}) {
      Simulation sim(scene(grid, diagonals));
      State& s = sim.mutable_state();
      for (std::size_t i = 0; i < s.x.size(); ++i) s.x[i] += kGamma * s.z[i];  // simple shear
      EXPECT_NEAR(sim.stats().elastic / (0.5 * kShear * kGamma * kGamma * 0.04), 1.0, 1e-3)
          << grid << " " << diagonals;
    }
  // Fold an 11 x 11 sheet by 90 degrees along its diagonal x = z, through the cells (i, i),
  // which are cut along it (i + j even).
  for (const char* diagonals : {"crossed", "shared"}) {
    Simulation sim(scene("[11, 11]", diagonals));
    State& s = sim.mutable_state();
    const Vec3 axis = Vec3(1.0, 0.0, 1.0).normalized();
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const Vec3 p(s.x[i], s.y[i], s.z[i]);
      if (p.x() <= p.z()) continue;
      const Vec3 q = p.dot(axis) * axis + (p - p.dot(axis) * axis).norm() * Vec3(0.0, 1.0, 0.0);
      s.x[i] = q.x(), s.y[i] = q.y(), s.z[i] = q.z();
    }
    if (std::string(diagonals) == "shared")
      EXPECT_LT(sim.stats().elastic, 1e-20);
    else
      EXPECT_GT(sim.stats().elastic, 1e-3);
  }
}

TEST(Mesh, ObjLoaderBuildsEdgesAndBendingAcrossInteriorEdges) {
  // Write a 4 x 3 grid as an OBJ, then load it back as a mesh cloth.
  const std::string dir = scratch_dir("mesh_loader");
  const Settings grid = load_scene("hanging", {{"cloth.grid", "[4, 3]"}});
  const Model g = build_model(grid);
  write_obj(dir + "/sheet.obj", g, State::from_model(g));
  const Settings s = load_scene_text("[cloth]\nmesh = \"sheet.obj\"\ncenter = [0, 0, 0]\n",
                                     "mesh.toml", "mesh", dir);
  const Model m = build_model(s);
  EXPECT_EQ(m.particle_count, 12u);
  EXPECT_EQ(m.triangles.size(), g.triangles.size());
  std::size_t structural = 0, bending = 0;
  for (SpringKind k : m.springs.kind) (k == SpringKind::kStructural ? structural : bending)++;
  // Edges: 3*3 horizontal + 4*2 vertical + 3*2 diagonals = 23; interior edges = 23 - 10 border.
  EXPECT_EQ(structural, 23u);
  EXPECT_EQ(bending, 0u);  // dihedral bending (the default): one hinge per interior edge
  EXPECT_EQ(m.hinges.size(), 13u);
  const Model springs = build_model(load_scene_text(
      "[cloth]\nmesh = \"sheet.obj\"\ncenter = [0, 0, 0]\n[material]\nbending = \"springs\"\n",
      "mesh.toml", "mesh", dir));
  EXPECT_EQ(springs.springs.size(), 23u + 13u);
  EXPECT_TRUE(springs.hinges.a.empty());
  EXPECT_NEAR(m.total_mass, g.total_mass, 1e-12);
  // The loader keeps the file's coordinates (the grid was centred at cloth.center).
  EXPECT_NEAR(m.rest_y[0], g.rest_y[0], 1e-6);
}

TEST(Mesh, DegenerateAndUnusedVerticesAreErrors) {
  const std::string dir = scratch_dir("mesh_errors");
  {
    std::FILE* f = std::fopen((dir + "/bad.obj").c_str(), "w");
    std::fputs("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 5 5 5\nf 1 2 3\n", f);
    std::fclose(f);
  }
  const Settings s = load_scene_text("[cloth]\nmesh = \"bad.obj\"\n", "m.toml", "m", dir);
  try {
    (void)build_model(s);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("zero area"), std::string::npos) << e.what();
  }
}

TEST(Selectors, CornersRowsColumnsAndIndices) {
  const Model m = build_model(load_scene("hanging", {{"cloth.grid", "[5, 4]"}}));
  auto one = [&](const char* s) { return select_particles(m, s, "test"); };
  EXPECT_EQ(one("corner:top-left"), std::vector<std::int32_t>{0});
  EXPECT_EQ(one("corner:top-right"), std::vector<std::int32_t>{4});
  EXPECT_EQ(one("corner:bottom-left"), std::vector<std::int32_t>{15});
  EXPECT_EQ(one("corner:bottom-right"), std::vector<std::int32_t>{19});
  EXPECT_EQ(one("row:-1"), (std::vector<std::int32_t>{15, 16, 17, 18, 19}));
  EXPECT_EQ(one("col:1"), (std::vector<std::int32_t>{1, 6, 11, 16}));
  EXPECT_EQ(one("edge:right"), (std::vector<std::int32_t>{4, 9, 14, 19}));
  EXPECT_EQ(one("index:17"), std::vector<std::int32_t>{17});
  EXPECT_EQ(one("all").size(), 20u);
  EXPECT_THROW((void)one("index:20"), Error);
  EXPECT_THROW((void)one("row:x"), Error);
}

}  // namespace
}  // namespace drape::test

namespace drape::test {
namespace {

// Shaped grids: a disk has its nominal area and a smooth border; a polygon keeps the cells whose
// centre is inside it; grid selectors still name grid positions.
TEST(Grid, DiskAndPolygonShapesKeepTheirCells) {
  const Model disk = build_model(load_scene_text(
      "[cloth]\ngrid = [41, 41]\nsize = [0.3, 0.3]\nshape = \"disk\"\n", "d.toml", "d", ""));
  EXPECT_NEAR(disk.total_mass, 0.2 * M_PI * 0.15 * 0.15, 0.01 * 0.2 * M_PI * 0.15 * 0.15);
  double largest = 0.0;
  for (std::size_t i = 0; i < disk.particle_count; ++i)
    largest = std::max(largest, std::hypot(disk.rest_x[i], disk.rest_z[i]));
  EXPECT_NEAR(largest, 0.15, 1e-12);
  // A triangle outline (its slanted side off the cell centres): the cells whose centre is inside.
  const Settings tri = load_scene_text(
      "[cloth]\ngrid = [21, 21]\nsize = [1.0, 1.0]\ncenter = [0, 0, 0]\n"
      "outline = [[-0.5, -0.5], [0.52, -0.5], [-0.5, 0.52]]\n[[pin]]\nselect = "
      "\"corner:top-left\"\n",
      "t.toml", "t", "");
  Kinematics k;
  const Model t = build_model(tri, &k);
  EXPECT_EQ(t.triangles.size() / 6, 210u);  // 20 * 21 / 2 cells on or below the diagonal
  ASSERT_EQ(k.pinned.size(), 1u);
  EXPECT_NEAR(t.rest_x[std::size_t(k.pinned[0])], -0.5, 1e-12);
  EXPECT_NEAR(t.rest_z[std::size_t(k.pinned[0])], -0.5, 1e-12);
  // The top-right corner is off the triangle: a clear error, not an empty pin.
  try {
    (void)build_model(
        load_scene_text("[cloth]\ngrid = [21, 21]\nouterline = 1\n", "t.toml", "t", ""));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outline"), std::string::npos) << e.what();
  }
  // A diamond whose sides run along the cell diagonals, through corners with i + j and j - i
  // even, is cut along them: 72 cells of area, straight sides, 7 particles on each.
  const Model diamond = build_model(
      load_scene_text("[cloth]\ngrid = [21, 21]\nsize = [1.0, 1.0]\ncenter = [0, 0, 0]\n"
                      "outline = [[0.3, 0.0], [0.0, 0.3], [-0.3, 0.0], [0.0, -0.3]]\n",
                      "diamond.toml", "diamond", ""));
  EXPECT_EQ(diamond.triangles.size() / 3, 144u);
  EXPECT_NEAR(diamond.total_mass, 0.2 * 0.18, 1e-12);
  int on_side = 0;
  for (std::size_t i = 0; i < diamond.particle_count; ++i) {
    const double l1 = std::abs(diamond.rest_x[i]) + std::abs(diamond.rest_z[i]);
    EXPECT_LT(l1, 0.3 + 1e-9);
    on_side += l1 > 0.3 - 1e-9;
  }
  EXPECT_EQ(on_side, 24);
  try {
    Settings off = tri;
    off.pins = {{{"corner:bottom-right"}}};
    (void)build_model(off);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("selects no particle"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace drape::test
