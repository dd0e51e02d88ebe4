// `drape lab`: the cantilever and Cusick drape tests on a library material, and the
// registration of all three tests (`lab validate` runs in validate_command.cpp).
#include "lab_command.h"

#include "command.h"
#include "output_folder.h"
#include "validate_command.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace drape::cli {

namespace {

struct CantileverOptions {
  std::string material;
  std::string direction = "warp";
  int segments = 40;
  std::vector<std::string> sets;
};

struct DrapeOptions {
  std::string material;
  double edge = 0.0075;             // m, mesh spacing
  double ramp = DrapeSetup{}.ramp;  // periods over which gravity grows (DrapeSetup::ramp)
  std::string out;
  bool force = false;
  std::vector<std::string> sets;
  std::uint64_t seed = 0;  // the specimen's waviness (DrapeSetup::seed), 0 = flat
  int seeds = 0;           // > 0: seeds 1 .. seeds, with mean and spread
};

void print_material(const MaterialSettings& m) {
  fmt::print("material {}: {}\n  source: {}\n", m.name, m.description, m.source);
  fmt::print(
      "  density {} kg/m^2, stretch {} / {} N/m (warp / weft), shear {:.4g} N/m, bending {} / {} "
      "N*m, friction {}\n",
      m.density, m.stretch_warp, m.stretch_weft, m.shear, m.bend_warp, m.bend_weft, m.friction);
}

int lab_cantilever(const CantileverOptions& o) {
  CantileverSetup setup;
  setup.material = o.material;
  setup.weft = o.direction == "weft";
  setup.bias = o.direction == "bias";
  setup.segments = o.segments;
  setup.overrides = parse_overrides(o.sets);
  const CantileverResult r = cantilever_test(setup);
  const Settings& s = r.scene;
  fmt::print("ASTM D1388 cantilever, {} direction, strip {} mm wide\n", o.direction,
             setup.width * 1e3);
  print_material(s.material);
  fmt::print("  solver {}, dt {:.3g} s, {} segments along the overhang, clamped on the platform\n",
             s.simulation.solver, s.simulation.dt(), setup.segments);
  fmt::print("{:>12} {:>12} {:>10} {:>8}\n", "overhang mm", "tip drop mm", "angle deg", "frames");
  for (const CantileverShape& t : r.tries)
    fmt::print("{:>12.3f} {:>12.3f} {:>10.3f} {:>8}\n", t.overhang * 1e3, t.tip_drop * 1e3,
               t.chord_angle, t.frames);
  fmt::print("overhang at {} degrees: {:.2f} mm\n", kCantileverAngle, r.overhang * 1e3);
  fmt::print("bending length c = overhang / 2: {:.2f} mm\n", r.bending_length * 1e3);
  fmt::print("flexural rigidity G = W g c^3: {:.4g} N*m  (W g = {:.4g} N/m^2)\n", r.rigidity,
             r.weight);
  fmt::print("material B ({}): {:.4g} N*m, G / B = {:.4f}\n", o.direction, r.material_rigidity,
             r.rigidity / r.material_rigidity);
  return 0;
}

// Sample mean and standard deviation.
std::pair<double, double> mean_spread(const std::vector<double>& v) {
  double mean = 0.0, var = 0.0;
  for (double x : v) mean += x / double(v.size());
  for (double x : v) var += (x - mean) * (x - mean);
  return {mean, v.size() > 1 ? std::sqrt(var / double(v.size() - 1)) : 0.0};
}

// `--seeds N`: the test at seeds 1 .. N, one line each, then the mean and spread; the outputs
// are seed 1's.
DrapeResult drape_over_seeds(DrapeSetup setup, int seeds) {
  std::vector<double> dc, nodes;
  DrapeResult first;
  fmt::print("{:>6} {:>8} {:>6} {:>8}\n", "seed", "DC", "nodes", "frames");
  for (int k = 1; k <= seeds; ++k) {
    setup.seed = std::uint64_t(k);
    DrapeResult r = drape_test(setup);
    fmt::print("{:>6} {:>8.3f} {:>6} {:>8}\n", k, r.coefficient, r.nodes, r.frames);
    std::fflush(stdout);
    dc.push_back(r.coefficient);
    nodes.push_back(r.nodes);
    if (k == 1) first = std::move(r);
  }
  const auto [dc_mean, dc_sd] = mean_spread(dc);
  const auto [n_mean, n_sd] = mean_spread(nodes);
  fmt::print(
      "over {} seeds (waviness {} mm): DC = {:.3f} +- {:.3f} (min {:.3f}, max {:.3f}), "
      "nodes = {:.1f} +- {:.1f} (min {}, max {})\n",
      seeds, setup.waviness * 1e3, dc_mean, dc_sd, *std::min_element(dc.begin(), dc.end()),
      *std::max_element(dc.begin(), dc.end()), n_mean, n_sd,
      *std::min_element(nodes.begin(), nodes.end()), *std::max_element(nodes.begin(), nodes.end()));
  return first;
}

int lab_drape(const DrapeOptions& o) {
  DrapeSetup setup;
  setup.material = o.material;
  setup.edge = o.edge;
  setup.ramp = o.ramp;
  setup.overrides = parse_overrides(o.sets);
  setup.seed = o.seed;
  // Check the scene (and the material name) before anything is written.
  (void)load_scene_text(drape_scene(setup), "<lab drape>", "lab-drape", "", setup.overrides);
  const std::filesystem::path dir = o.out.empty()
                                        ? std::filesystem::path("out") / ("lab-drape-" + o.material)
                                        : std::filesystem::path(o.out);
  prepare_output(dir, o.force, kLabDrapeOutputs);
  fmt::print(
      "Cusick drape test: specimen {} mm on a {} mm support disk, gravity ramped over {} "
      "periods of the overhang's first bending mode\n",
      setup.specimen * 1e3, setup.disk * 1e3, setup.ramp);
  const DrapeResult r = o.seeds > 0 ? drape_over_seeds(setup, o.seeds) : drape_test(setup);
  const Settings& s = r.scene;
  print_material(s.material);
  fmt::print("  solver {}, dt {:.3g} s, grid spacing {} mm ({} particles), {} after {} frames\n",
             s.simulation.solver, s.simulation.dt(), 1e3 * s.cloth.width / (s.cloth.nu - 1),
             r.model.particle_count,
             r.at_rest ? std::string("at rest")
                       : fmt::format("shadow steady (DC within 0.0003 over 250 frames; "
                                     "fastest particle {:.2g} m/s)",
                                     r.speed),
             r.frames);
  fmt::print("shadow area {:.1f} cm^2, specimen {:.1f} cm^2, disk {:.1f} cm^2\n",
             r.shadow_area * 1e4, r.specimen_area * 1e4, r.disk_area * 1e4);
  fmt::print("drape coefficient DC = {:.3f}, nodes {}{}\n", r.coefficient, r.nodes,
             o.seeds > 0   ? " (seed 1)"
             : o.seed == 0 ? " (flat specimen)"
                           : fmt::format(" (seed {})", o.seed));
  const std::string png = (dir / "shadow.png").string(), obj = (dir / "frame_rest.obj").string();
  write_png_gray(png, r.image_size, r.image_size, r.shadow);
  write_obj(obj, r.model, r.state);
  fmt::print("wrote {} (top view, {:.2g} mm pixels) and {}\n", png, r.pixel * 1e3, obj);
  return 0;
}

constexpr const char* kRampHelp =
    "periods of the overhang's first bending mode over which gravity grows to g before the "
    "specimen settles (default 30; 0 drops it)";

void add_cantilever(CLI::App& lab) {
  const auto o = std::make_shared<CantileverOptions>();
  CLI::App* cmd = lab.add_subcommand("cantilever", "ASTM D1388 cantilever bending test");
  cmd->add_option("material", o->material, "library material")->required();
  cmd->add_option("--direction", o->direction,
                  "strip direction: warp, weft, or bias (45 degrees to both, and to the grid)")
      ->check(CLI::IsMember({"warp", "weft", "bias"}));
  cmd->add_option("--segments", o->segments, "elements along the overhang")
      ->check(CLI::Range(4, 2000));
  cmd->add_option("--set,-s", o->sets, "override a key of the generated scene: key.path=value");
  run_on_parse(*cmd, [o] { return lab_cantilever(*o); });
}

void add_drape(CLI::App& lab) {
  const auto o = std::make_shared<DrapeOptions>();
  CLI::App* cmd = lab.add_subcommand("drape", "Cusick drape test (BS 5058, ISO 9073-9)");
  cmd->add_option("material", o->material, "library material")->required();
  cmd->add_option("--edge", o->edge, "mesh spacing in metres (default 0.0075)")
      ->check(finite_range(0.001, 0.05));
  cmd->add_option("--ramp", o->ramp, kRampHelp)->check(finite_range(0.0, 1000.0));
  cmd->add_option("--out,-o", o->out,
                  "folder for the shadow PNG and final OBJ (default out/lab-drape-MATERIAL)");
  cmd->add_flag("--force,-f", o->force,
                fmt::format("replace the test's outputs in a non-empty folder ({}), "
                            "nothing else",
                            output_list(kLabDrapeOutputs)));
  cmd->add_option("--set,-s", o->sets, "override a key of the generated scene: key.path=value");
  cmd->add_option("--seed", o->seed,
                  "seed of the specimen's waviness, 0 = flat (default 0; README, lab drape)")
      ->check(at_least(0));
  cmd->add_option("--seeds", o->seeds,
                  "run seeds 1..N and print DC and nodes per seed with their mean and spread")
      ->check(CLI::Range(1, 1000))
      ->excludes("--seed");
  run_on_parse(*cmd, [o] { return lab_drape(*o); });
}

// `lab validate`: the drape test against the published sets.
void add_validate(CLI::App& lab) {
  const auto o = std::make_shared<ValidateOptions>();
  CLI::App* cmd = lab.add_subcommand(
      "validate", "the Cusick test on published fabrics (materials/validation/), against their DC");
  cmd->add_option("files", o->files,
                  "validation set files (default: the built-in materials/validation/*.toml)");
  cmd->add_option("--seeds", o->seeds, "seeds 1..N per fabric (default 3)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--edge", o->edge, "mesh spacing in metres (default 0.0075)")
      ->check(finite_range(0.001, 0.05));
  cmd->add_option("--ramp", o->ramp, kRampHelp)->check(finite_range(0.0, 1000.0));
  cmd->add_option("--set,-s", o->sets,
                  "override a key of every generated scene, after the fabric's values");
  cmd->add_option("--only", o->only, "run only the fabrics whose name or set name contains NAME");
  cmd->add_option("--jobs,-j", o->jobs, "cases run side by side (default: the hardware threads)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--out,-o", o->out,
                  "folder for validation.csv and .png (default out/lab-validate)");
  cmd->add_flag(
      "--force,-f", o->force,
      fmt::format("replace the command's outputs in a non-empty folder ({}), nothing else",
                  output_list(kLabValidateOutputs)));
  run_on_parse(*cmd, [o] { return lab_validate(*o); });
}

}  // namespace

void add_lab_command(CLI::App& parent) {
  CLI::App* lab = parent.add_subcommand("lab", "the textile lab's standard fabric tests");
  lab->require_subcommand(1);
  add_cantilever(*lab);
  add_drape(*lab);
  add_validate(*lab);
}

}  // namespace drape::cli
