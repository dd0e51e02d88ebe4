// Scene files: every class of bad input gives a message that says where and what.
#include "helpers.h"

#include <gtest/gtest.h>
#include <fstream>

namespace drape::test {
namespace {

// The error message load_scene_text gives for `text`, or "" when it loads.
std::string scene_error(const std::string& text, const std::vector<Override>& overrides = {}) {
  try {
    (void)load_scene_text(text, "bad.toml", "bad", DRAPE_SOURCE_DIR "/scenes", overrides);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    return e.what();
  }
  return "";
}

TEST(SceneErrors, UnknownKeyNamesLineAndSuggests) {
  const std::string e = scene_error("[simulation]\nfps = 30\nsubstep = 3\n");
  EXPECT_NE(e.find("bad.toml:3:1:"), std::string::npos) << e;  // the key, not its value
  EXPECT_NE(e.find("simulation.substep"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'substeps'"), std::string::npos) << e;
}

TEST(SceneErrors, UnknownSectionSuggests) {
  const std::string e = scene_error("[simulaton]\nfps = 30\n");
  EXPECT_NE(e.find("did you mean 'simulation'"), std::string::npos) << e;
}

TEST(SceneErrors, WrongType) {
  const std::string e = scene_error("[simulation]\nfps = \"sixty\"\n");
  EXPECT_NE(e.find("bad.toml:2:7:"), std::string::npos) << e;
  EXPECT_NE(e.find("expected an integer, got a string"), std::string::npos) << e;
}

TEST(SceneErrors, OutOfRange) {
  EXPECT_NE(scene_error("[material]\ndensity = -0.2\n").find("material.density: must be > 0"),
            std::string::npos);
  EXPECT_NE(scene_error("[simulation]\nsubsteps = 0\n").find("must be in [1, 1e+06]"),
            std::string::npos);
  EXPECT_NE(scene_error("[[collider]]\ntype = \"sphere\"\nradius = 0\n").find("collider[0].radius"),
            std::string::npos);
  EXPECT_NE(scene_error("[[collider]]\ntype = \"plane\"\nfriction = -1\n").find("must be >= 0"),
            std::string::npos);
}

TEST(SceneErrors, MissingMeshFile) {
  const std::string e = scene_error("[cloth]\nmesh = \"no-such-mesh.obj\"\n");
  EXPECT_NE(e.find("bad.toml:2:8: cloth.mesh"), std::string::npos) << e;
  EXPECT_NE(e.find("not found"), std::string::npos) << e;
  const std::string s = scene_error("[[collider]]\ntype = \"sphere\"\nmesh = \"missing.obj\"\n");
  EXPECT_NE(s.find("collider[0].mesh"), std::string::npos) << s;
}

TEST(SceneErrors, UnknownSolverSuggests) {
  const std::string e = scene_error("[simulation]\nsolver = \"symplectic-eular\"\n");
  EXPECT_NE(e.find("did you mean 'symplectic-euler'"), std::string::npos) << e;
}

TEST(SceneErrors, BadSelectorAndRange) {
  EXPECT_NE(scene_error("[[pin]]\nselect = \"corner:top-middle\"\n").find("pin[0].select"),
            std::string::npos);
  EXPECT_NE(
      scene_error("[cloth]\ngrid = [10, 10]\n[[pin]]\nselect = \"row:10\"\n").find("in [0, 10)"),
      std::string::npos);
  EXPECT_NE(scene_error("[[pin]]\nselect = \"middle\"\n").find("unknown selector"),
            std::string::npos);
}

TEST(SceneErrors, MalformedToml) {
  const std::string e = scene_error("[simulation]\nfps = = 3\n");
  EXPECT_NE(e.find("bad.toml:2:"), std::string::npos) << e;
}

TEST(SceneErrors, InconsistentValues) {
  EXPECT_NE(scene_error("[[motion]]\nselect = \"all\"\nstart = 2.0\nend = 1.0\n")
                .find("must be after start"),
            std::string::npos);
  EXPECT_NE(scene_error("[cloth]\nu_axis = [1, 0, 0]\nv_axis = [1, 1, 0]\n").find("perpendicular"),
            std::string::npos);
  EXPECT_NE(
      scene_error("[tearing]\nmodel = \"threshold\"\n").find("neither max_force nor max_strain"),
      std::string::npos);
  EXPECT_NE(scene_error("[tearing]\nenabled = true\n").find("needs a strength in N/m"),
            std::string::npos);
  EXPECT_NE(scene_error("[tearing]\nmodel = \"progressive\"\nstrength = 50\nmax_force = 1\n")
                .find("belongs to tearing.model = \"threshold\""),
            std::string::npos);
  EXPECT_NE(scene_error("[tearing]\nstrength = 50\nmax_per_step = 0\n").find("max_per_step"),
            std::string::npos);
  EXPECT_NE(scene_error("[simulation]\nsolver = \"xpbd\"\n[material]\nstretch = inf\n"
                        "[tearing]\nstrength = 50\n")
                .find("must be finite"),
            std::string::npos);
  EXPECT_NE(scene_error("[[cut]]\nfrom = [0, 0, 0]\n").find("cut[0].to: missing"),
            std::string::npos);
  EXPECT_NE(scene_error("[[cut]]\nfrom = [0, 0, 0]\nto = [0, 0, 0]\n").find("zero length"),
            std::string::npos);
  EXPECT_NE(scene_error("[cloth]\ngravity = [0, 0]\n").find("unknown key"), std::string::npos);
  EXPECT_NE(scene_error("[simulation]\ngravity = [0, 0]\n").find("array of 3 numbers"),
            std::string::npos);
}

TEST(SceneOverrides, SetChangesValuesAndReportsItself) {
  const Settings s = load_scene("hanging", {parse_override("simulation.substeps=40"),
                                            parse_override("simulation.solver=verlet"),
                                            parse_override("cloth.grid=[10, 12]")});
  EXPECT_EQ(s.simulation.substeps, 40);
  EXPECT_EQ(s.simulation.solver, "verlet");
  EXPECT_EQ(s.cloth.nv, 12);
  try {
    (void)load_scene("drape", {parse_override("collider.0.frction=0.1")});
    FAIL() << "the misspelt override loaded";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("--set collider.0.frction=0.1"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'friction'"), std::string::npos) << m;
  }
  EXPECT_EQ(load_scene("drape", {parse_override("collider.1.friction=0.1")}).colliders[1].friction,
            0.1);
  EXPECT_THROW((void)parse_override("novalue"), Error);
  EXPECT_THROW((void)load_scene("drape", {parse_override("collider.7.friction=0")}), Error);
}

TEST(SceneFiles, UnknownSceneNameSuggests) {
  try {
    (void)load_scene("hangin");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'hanging'"), std::string::npos) << e.what();
  }
}

TEST(SceneFiles, EveryBuiltinSceneLoadsAndMatchesItsFile) {
  const auto scenes = builtin_scenes();
  ASSERT_GE(scenes.size(), 4u);
  for (const BuiltinScene& b : scenes) {
    const Settings builtin = load_scene(b.name);
    const Settings file = load_scene(std::string(DRAPE_SOURCE_DIR "/scenes/") + b.name + ".toml");
    EXPECT_FALSE(b.description.empty()) << b.name;
    EXPECT_EQ(builtin.simulation.substeps, file.simulation.substeps) << b.name;
    EXPECT_EQ(builtin.cloth.nu, file.cloth.nu) << b.name;
  }
}

TEST(SceneFiles, SphereIsFittedToTheObjMesh) {
  const Settings s = load_scene("drape");
  ASSERT_EQ(s.colliders[0].type, ColliderType::kSphere);
  EXPECT_NEAR(s.colliders[0].radius, 0.3, 1e-6);
  EXPECT_NEAR(s.colliders[0].center.y(), 0.3, 1e-6);
  EXPECT_NEAR(s.colliders[0].center.x(), 0.0, 1e-6);
  // A mesh that is not a sphere is refused.
  const std::string e =
      scene_error("[[collider]]\ntype = \"sphere\"\nmesh = \"../tests/data/flat.obj\"\n");
  EXPECT_NE(e.find("does not define a sphere"), std::string::npos) << e;
}

}  // namespace
}  // namespace drape::test

namespace drape::test {
namespace {

TEST(SceneErrors, GridKeysOnAMeshClothAndMissingArrayEntries) {
  const std::string e = scene_error("[cloth]\nmesh = \"meshes/sphere.obj\"\nv_axis = [1, 0, 0]\n");
  EXPECT_NE(e.find("applies to grid cloths only"), std::string::npos) << e;
  EXPECT_NE(scene_error("[cloth]\nscale = 2.0\n").find("applies to mesh cloths only"),
            std::string::npos);
  try {
    (void)load_scene("hanging", {parse_override("collider.0.friction=0.2")});
    FAIL();
  } catch (const Error& e2) {
    EXPECT_NE(std::string(e2.what()).find("no [[collider]] entries"), std::string::npos)
        << e2.what();
  }
}

TEST(SceneFiles, SelectAllOnAMeshClothIsCheap) {
  // "all" on a mesh is checked for syntax only at load (the mesh's size is known at bake).
  const Settings s =
      load_scene_text("[cloth]\nmesh = \"meshes/sphere.obj\"\n[[pin]]\nselect = \"all\"\n",
                      "m.toml", "m", DRAPE_SOURCE_DIR "/scenes");
  Kinematics k;
  (void)build_model(s, &k);
  EXPECT_EQ(k.pinned.size(), 482u);
}

// A bare built-in name is the built-in scene, even beside a file of that name (the drape
// binary in its build folder is called "drape"); a path or an extension names the file.
TEST(SceneFiles, BareBuiltinNameWinsOverAFileOfThatName) {
  const std::string dir = scratch_dir("bare_name");
  {
    std::ofstream(dir + "/hanging") << "\x7f"
                                    << "ELF not a scene";
  }
  const auto here = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  EXPECT_EQ(load_scene("hanging").source, "<built-in hanging>");
  EXPECT_THROW(load_scene("./hanging"), Error);  // the file, which is no TOML
  std::filesystem::current_path(here);
}

}  // namespace
}  // namespace drape::test

namespace drape::test {
namespace {

// The default scene is the report's Fig. 5 set-up with self-collision on; `report` keeps the
// report's exact model (issue 22: the first preview a user sees must not pass through itself).
TEST(SceneFiles, DefaultIsTheReportSceneWithSelfCollision) {
  const Settings d = load_scene(kDefaultScene), r = load_scene("report");
  EXPECT_TRUE(d.collision.self);
  EXPECT_FALSE(r.collision.self);
  EXPECT_EQ(d.cloth.nu, r.cloth.nu);
  EXPECT_EQ(d.cloth.nv, r.cloth.nv);
  EXPECT_EQ(d.material.stretch_warp, r.material.stretch_warp);
  EXPECT_EQ(d.material.bending, BendingModel::kSprings);
  EXPECT_EQ(d.simulation.substeps, r.simulation.substeps);
  EXPECT_EQ(d.colliders.size(), r.colliders.size());
}

}  // namespace
}  // namespace drape::test

namespace drape::test {
namespace {

// A fabric chosen with --set cloth.material takes effect on a scene whose [material] sets
// every field (hanging: the report's numbers): the table gives way to the fabric, and --set
// material.KEY still tunes it. `drape info` names the fabric and its moduli.
TEST(Scene, AFabricChosenWithSetReplacesTheScenesMaterial) {
  MaterialSettings leather;
  for (const MaterialSettings& m : material_library())
    if (m.name == "leather") leather = m;
  ASSERT_EQ(leather.name, "leather");
  const Settings plain = load_scene("hanging", {});
  ASSERT_NE(plain.material.density, leather.density);
  const Settings chosen = load_scene("hanging", {{"cloth.material", "leather"}});
  EXPECT_EQ(chosen.material.name, "leather");
  EXPECT_EQ(chosen.material.density, leather.density);
  EXPECT_EQ(chosen.material.stretch_warp, leather.stretch_warp);
  EXPECT_EQ(chosen.material.bend_warp, leather.bend_warp);
  EXPECT_EQ(chosen.material.bending, BendingModel::kDihedral);  // the fabric's, not "springs"
  const Settings tuned =
      load_scene("hanging", {{"material.density", "0.5"}, {"cloth.material", "leather"}});
  EXPECT_EQ(tuned.material.density, 0.5);
  EXPECT_EQ(tuned.material.shear, leather.shear);
  const CliResult info = run_cli("info hanging --set cloth.material=leather");
  EXPECT_EQ(info.code, 0) << info.output;
  EXPECT_NE(info.output.find("material:    leather: "), std::string::npos) << info.output;
  EXPECT_NE(info.output.find(fmt::format("stretch {:.4g}", leather.stretch_warp)),
            std::string::npos)
      << info.output;
}

}  // namespace
}  // namespace drape::test
