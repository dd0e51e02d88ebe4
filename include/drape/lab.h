// The textile lab: the two standard fabric tests, run on drape's cloth.
//   ASTM D1388 cantilever: a strip slides off a platform until its tip reaches the 41.5 degree
//   line; the overhang L gives the bending length c = L/2 and the rigidity G = W g c^3.
//   Cusick drape (BS 5058 / ISO 9073-9): a circular specimen on a smaller support disk settles
//   under gravity; DC = (A_shadow - A_disk) / (A_specimen - A_disk) from its top-view shadow.
// Each test writes a scene (TOML) and runs it to rest, so `--set` overrides work as in `run`.
#pragma once

#include <drape/model.h>
#include <drape/scene.h>
#include <drape/settings.h>
#include <drape/state.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace drape {

class Simulation;

// Runs a simulation until it is at rest: every particle slower than `speed` (m/s) for ten
// frames in a row. Returns the frames taken; throws Error(kBlowUp) if the scene blows up and
// Error(kInput) if it does not settle within `max_frames`. `steady`, when given, is asked after
// each frame whether what is measured no longer changes; if it says so first, the frames taken
// are returned negated.
int settle(Simulation& sim, double speed, int max_frames,
           const std::function<bool(int)>& steady = {});
// The speed of the fastest free (not held) particle, m/s.
double fastest_speed(const State& state);

struct CantileverSetup {
  std::string material = "default";  // a library material (`drape materials`)
  bool weft = false;                 // a weft strip (long axis along v) instead of a warp one
  bool bias = false;                 // a strip at 45 degrees to warp and weft (and to the grid)
  int segments = 40;                 // elements along the overhang
  double width = 0.025;              // m, strip width (the standard's 25 mm)
  std::vector<Override> overrides;   // applied to the generated scene, as `--set`
};

// One clamped overhang at rest.
struct CantileverShape {
  double overhang = 0.0;     // m, L
  double tip_drop = 0.0;     // m, how far the tip fell below the platform
  double tip_reach = 0.0;    // m, horizontal distance from the platform edge to the tip
  double chord_angle = 0.0;  // degrees below the horizontal of the edge-to-tip chord
  int frames = 0;            // frames to rest
};

// Refuses (Error(kInput), naming the parameter, its value and the valid range) segments outside
// 4 to 2000, a width that is not a finite number of metres above 0, and weft and bias both set.
// cantilever_scene and cantilever_test call it first.
void check_cantilever_setup(const CantileverSetup& setup);
// The scene of a strip clamped on the platform (x <= 0) with overhang L along +x.
std::string cantilever_scene(const CantileverSetup& setup, double overhang);
// Settles that scene and measures the tip. The tip is the mean of the particles at the far end;
// the chord runs from the platform edge (x = 0) to it.
CantileverShape cantilever_shape(const Settings& scene, double overhang);

struct CantileverResult {
  Settings scene;                      // the last overhang's scene (material and solver as run)
  double overhang = 0.0;               // m, L at which the chord angle is 41.5 degrees
  double bending_length = 0.0;         // m, c = L / 2
  double weight = 0.0;                 // N/m^2, W g
  double rigidity = 0.0;               // N*m, G = W g c^3, the test's flexural rigidity
  double material_rigidity = 0.0;      // N*m, the material's B in the tested direction
  std::vector<CantileverShape> tries;  // every overhang tried, in order
};

// The test: finds the overhang whose chord angle is 41.5 degrees (to 0.01 degrees).
CantileverResult cantilever_test(const CantileverSetup& setup);

inline constexpr double kCantileverAngle = 41.5;  // degrees, ASTM D1388's line

struct DrapeSetup {
  std::string material = "default";  // a library material
  double edge = 0.0075;              // m, grid spacing of the specimen (halving it moves DC < 0.03)
  double specimen = 0.30;            // m, specimen diameter (the standard's 30 cm)
  double disk = 0.18;                // m, support disk diameter (18 cm)
  std::vector<Override> overrides;   // applied to the generated scene, as `--set`
  // 0: a flat specimen (symmetric: the grid alone picks the folds). Otherwise the seed of the
  // specimen's waviness (drape_perturbation), which breaks the symmetry as a real one does.
  std::uint64_t seed = 0;
  double waviness = 1e-3;  // m, the most the waviness lifts or lowers the rim
  // Gravity grows from 0 to g over this many periods of the overhang's first bending mode
  // before the specimen settles: the slow loading of a specimen laid on the instrument, whose
  // folds form one by one rather than all at once (0: a drop, whose dynamics pick the folds).
  double ramp = 30.0;
};

// A real specimen is never quite flat. For seed > 0 the overhang (outside the support disk) is
// lifted by y = a s sum_k w_k cos(k phi + p_k), s = (r - R_disk) / (R - R_disk), for the
// azimuthal waves k = 1 .. 12 with weights w_k and phases p_k drawn from the seed (splitmix64;
// sum |w_k| = 1, so |y| <= a = waviness at the rim). Smooth, so every grid spacing sees the
// same shape; the same seed gives the same bits. Seed 0 leaves the state as it is.
void drape_perturbation(const DrapeSetup& setup, const Model& model, State& state);

struct DrapeResult {
  Settings scene;
  Model model;  // the specimen, and its state at rest
  State state;
  int frames = 0;  // frames to rest
  // False when the run stopped because the shadow was steady (DC within 3e-4 over 250 frames)
  // while some particles still moved, up to `speed` m/s: a hem that jitters, or a creep too
  // slow to change DC in its third decimal.
  bool at_rest = true;
  double speed = 0.0;
  double shadow_area = 0.0;    // m^2, top view of the draped specimen
  double specimen_area = 0.0;  // m^2, the flat specimen (its cells)
  double disk_area = 0.0;      // m^2
  double coefficient = 0.0;    // DC = (A_shadow - A_disk) / (A_specimen - A_disk)
  int nodes = 0;               // folds: maxima of the shadow's outline around the disk
  // The top-view shadow: image_size^2 grey pixels of `pixel` metres, centred on the disk;
  // 0 = shadow, 160 = the disk, 255 = background.
  int image_size = 0;
  double pixel = 0.0;
  std::vector<std::uint8_t> shadow;
};

// Refuses (Error(kInput), naming the parameter, its value and the valid range) a setup whose
// specimen, disk, edge, ramp or waviness is not finite or out of range, or whose specimen is
// not larger than its disk. drape_scene and drape_test call it first.
void check_drape_setup(const DrapeSetup& setup);
// The scene of a circular specimen clamped on the support disk (a `shape = "disk"` grid).
std::string drape_scene(const DrapeSetup& setup);
// Settles it and measures the drape coefficient and the nodes.
DrapeResult drape_test(const DrapeSetup& setup);

// Published Cusick measurements (materials/validation/*.toml, docs/validation.md): one fabric
// as its source gives it, in SI. Only density, bend_warp/bend_weft, the shear and the stretch
// moduli (where given) drive the simulation; the other fields are kept for the record.
struct ValidationFabric {
  std::string name;
  std::string where;                    // "file:line:col" of its [[fabric]] table
  double density = 0.0;                 // kg/m^2
  double bend_warp = 0.0;               // N*m, as the set's bending is measured (FAST, Shirley)
  double bend_weft = 0.0;               // N*m
  std::optional<double> shear_kes;      // gf/(cm deg), KES-FB1 G (material.shear_kes)
  std::optional<double> shear_fast;     // N/m, FAST (bias extension) shear rigidity
  std::optional<double> bend_warp_kes;  // N*m, KES-FB2 B (not used by the run)
  std::optional<double> bend_weft_kes;  // N*m
  std::optional<double> stretch_warp;   // N/m, a tensile secant modulus (FAST E100)
  std::optional<double> stretch_weft;   // N/m
  std::optional<double> thickness;      // m (not used)
  std::optional<int> nodes;             // measured node count
  double dc = 0.0;                      // measured drape coefficient, in [0, 1]
};

struct ValidationSet {
  std::string name;                       // the file's stem: "petrak2021"
  std::string file;                       // where it was read from, for messages
  std::string source;                     // the citation (required)
  double specimen = 0.30;                 // m, specimen diameter
  double disk = 0.18;                     // m, support disk diameter
  std::vector<ValidationFabric> fabrics;  // in file order
};

// Parses a set; unknown keys, values out of range and missing required keys are refused with
// Error(kInput) "file:line:col: key: what".
ValidationSet parse_validation_set(std::string_view text, const std::string& file,
                                   const std::string& name);
// Reads a set file from disk.
ValidationSet load_validation_set(const std::string& path);
// The sets compiled into the binary (materials/validation/*.toml), sorted by name.
std::vector<ValidationSet> builtin_validation_sets();

// The `--set` overrides that give the "default" library material a fabric's measured inputs:
// density, bend_warp, bend_weft, and shear_kes if given, else shear = shear_fast if given.
std::vector<Override> validation_overrides(const ValidationFabric& fabric);
// The Cusick setup of one fabric of a set: the fabric's overrides, then `extra` (a user
// `--set` of material.shear or material.shear_kes replaces the fabric's shear).
DrapeSetup validation_setup(const ValidationSet& set, const ValidationFabric& fabric, double edge,
                            std::uint64_t seed, const std::vector<Override>& extra);

// One simulated case and what came of it.
struct ValidationCase {
  DrapeSetup setup;
  double coefficient = 0.0;
  int nodes = 0;
  int frames = 0;
  std::string error;  // not empty when the case failed (it did not settle, it blew up)
};
// Runs every case's drape_test on `jobs` threads (each case on one); the results sit at their
// case's index, so they do not depend on `jobs`. `done` (if set) is called after each case,
// from the worker that ran it, under a lock.
void run_validation(std::vector<ValidationCase>& cases, int jobs,
                    const std::function<void(const ValidationCase&, std::size_t)>& done = {});

// Ranks 1..n, ties given the average of the ranks they span.
std::vector<double> average_ranks(const std::vector<double>& values);
// Spearman's rank correlation: Pearson's r of the average ranks. NaN for fewer than two values
// or when either side is constant.
double spearman(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace drape
