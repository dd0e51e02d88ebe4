// `drape lab validate`: every fabric of the published sets through the Cusick test, at seeds
// 1..N, against its measured DC; a table per set, the statistics, validation.csv and
// validation.png.
#include "validate_command.h"

#include "command.h"
#include "output_folder.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

namespace drape::cli {

namespace {

// A selected fabric and what its seeds gave.
struct Row {
  std::size_t set = 0;
  const ValidationFabric* fabric = nullptr;
  std::vector<double> dc, nodes;  // the seeds that settled
  std::vector<std::string> errors;
  double dc_mean = 0.0, dc_sd = 0.0, nodes_mean = 0.0;
  bool ok() const { return !dc.empty(); }
  double error() const { return dc_mean - fabric->dc; }
};

struct Stats {
  std::size_t n = 0, within = 0;
  double mae = 0.0, bias = 0.0, spearman = 0.0;
};

constexpr double kWithin = 0.10;  // the "close enough" band on DC

// Sample mean and standard deviation (0 for one value).
std::pair<double, double> mean_sd(const std::vector<double>& v) {
  double mean = 0.0, var = 0.0;
  for (double x : v) mean += x / double(v.size());
  for (double x : v) var += (x - mean) * (x - mean);
  return {mean, v.size() > 1 ? std::sqrt(var / double(v.size() - 1)) : 0.0};
}

Stats stats_of(const std::vector<const Row*>& rows) {
  Stats s;
  std::vector<double> measured, simulated;
  for (const Row* r : rows) {
    if (!r->ok()) continue;
    ++s.n;
    s.mae += std::abs(r->error());
    s.bias += r->error();
    if (std::abs(r->error()) <= kWithin + 1e-12) ++s.within;
    measured.push_back(r->fabric->dc);
    simulated.push_back(r->dc_mean);
  }
  if (s.n > 0) {
    s.mae /= double(s.n);
    s.bias /= double(s.n);
  }
  s.spearman = spearman(measured, simulated);
  return s;
}

// Pads to `width` characters, counting UTF-8 code points (for "±" and "—").
std::string pad(const std::string& s, std::size_t width, bool right = true) {
  std::size_t chars = 0;
  for (unsigned char ch : s) chars += (ch & 0xC0) != 0x80;
  const std::string fill(width > chars ? width - chars : 0, ' ');
  return right ? fill + s : s + fill;
}

std::vector<ValidationSet> load_sets(const ValidateOptions& o) {
  if (o.files.empty()) return builtin_validation_sets();
  std::vector<ValidationSet> sets;
  for (const std::string& f : o.files) sets.push_back(load_validation_set(f));
  return sets;
}

// The fabrics --only keeps, in file order; each scene is checked before anything runs.
std::vector<Row> select_rows(const std::vector<ValidationSet>& sets, const ValidateOptions& o,
                             const std::vector<Override>& extra) {
  std::vector<Row> rows;
  for (std::size_t s = 0; s < sets.size(); ++s)
    for (const ValidationFabric& f : sets[s].fabrics) {
      if (!o.only.empty() && f.name.find(o.only) == std::string::npos &&
          sets[s].name.find(o.only) == std::string::npos)
        continue;
      const DrapeSetup setup = validation_setup(sets[s], f, o.edge, 1, extra);
      (void)load_scene_text(drape_scene(setup), "<lab validate>", "lab-validate", "",
                            setup.overrides);
      rows.push_back({s, &f, {}, {}, {}, 0.0, 0.0, 0.0});
    }
  if (rows.empty())
    throw Error(ErrorKind::kInput,
                fmt::format("--only {}: no fabric or set name contains it", o.only));
  return rows;
}

void print_header(const std::vector<ValidationSet>& sets, const std::vector<Row>& rows,
                  const ValidateOptions& o, int jobs) {
  fmt::print("Cusick drape against published measurements (drape lab validate)\n");
  for (std::size_t s = 0; s < sets.size(); ++s) {
    const auto chosen =
        std::count_if(rows.begin(), rows.end(), [s](const Row& r) { return r.set == s; });
    fmt::print(
        "set {} ({}): {} fabrics, {} selected; specimen {} mm on a {} mm disk; marker: {}\n  {}\n",
        sets[s].name, sets[s].file, sets[s].fabrics.size(), chosen, sets[s].specimen * 1e3,
        sets[s].disk * 1e3, plot_marker_name(int(s)), sets[s].source);
  }
  const MaterialSettings m = material_library().front();  // "default"
  fmt::print(
      "inputs from each fabric: density, bend_warp, bend_weft (as the set measured them), shear "
      "from shear_kes if given, else shear_fast (N/m), stretch_warp / stretch_weft where given; "
      "nothing is fitted to the measured DC\n"
      "inputs no set gives (unless --set changes them), from the library's \"{}\" material: "
      "damping {} N*s/m, friction {}; where a fabric gives none, stretch {} / {} N/m (warp / "
      "weft) and shear {} N/m; air drag "
      "set by the lab test (near critical damping of the overhang's first bending mode)\n",
      m.name, m.damping, m.friction, m.stretch_warp, m.stretch_weft, m.shear);
  std::string sets_text;
  for (const std::string& s : o.sets) sets_text += " --set " + s;
  fmt::print(
      "grid spacing {} mm, seeds 1..{} (waviness {} mm), gravity ramped over {} periods, {} "
      "cases on {} threads{}\n",
      o.edge * 1e3, o.seeds, DrapeSetup{}.waviness * 1e3, o.ramp,
      rows.size() * std::size_t(o.seeds), jobs, sets_text);
  std::fflush(stdout);
}

// The cases, seeds 1..N of each row in order, run on `jobs` threads; progress on stderr.
void simulate(std::vector<Row>& rows, const std::vector<ValidationSet>& sets,
              const ValidateOptions& o, const std::vector<Override>& extra, int jobs) {
  std::vector<ValidationCase> cases;
  for (const Row& r : rows)
    for (int k = 1; k <= o.seeds; ++k) {
      cases.push_back({validation_setup(sets[r.set], *r.fabric, o.edge, std::uint64_t(k), extra),
                       0.0,
                       0,
                       0,
                       {}});
      cases.back().setup.ramp = o.ramp;
    }
  std::size_t finished = 0;
  run_validation(cases, jobs, [&](const ValidationCase& c, std::size_t i) {
    const Row& r = rows[i / std::size_t(o.seeds)];
    fmt::print(stderr, "[{}/{}] {} {} seed {}: {}\n", ++finished, cases.size(), sets[r.set].name,
               r.fabric->name, c.setup.seed,
               c.error.empty()
                   ? fmt::format("DC {:.3f}, {} nodes, {} frames", c.coefficient, c.nodes, c.frames)
                   : "failed: " + c.error);
  });
  for (std::size_t i = 0; i < cases.size(); ++i) {
    Row& r = rows[i / std::size_t(o.seeds)];
    if (!cases[i].error.empty()) {
      r.errors.push_back(fmt::format("seed {}: {}", cases[i].setup.seed, cases[i].error));
      continue;
    }
    r.dc.push_back(cases[i].coefficient);
    r.nodes.push_back(cases[i].nodes);
  }
  for (Row& r : rows) {
    if (!r.ok()) continue;
    std::tie(r.dc_mean, r.dc_sd) = mean_sd(r.dc);
    r.nodes_mean = mean_sd(r.nodes).first;
  }
}

void print_stats(const std::string& what, const Stats& s) {
  fmt::print(
      "{}: {} fabrics, mean absolute error {:.3f}, mean error {:+.3f}, Spearman {}, "
      "within {:.2f}: {} of {}\n",
      what, s.n, s.mae, s.bias,
      std::isnan(s.spearman) ? std::string("n/a") : fmt::format("{:.3f}", s.spearman), kWithin,
      s.within, s.n);
}

void print_table(const ValidationSet& set, const std::vector<const Row*>& rows, int seeds) {
  std::size_t width = 6;
  for (const Row* r : rows) width = std::max(width, r->fabric->name.size());
  fmt::print("\n{}\n{} {} {} {} {} {}\n", set.name, pad("fabric", width, false), pad("DC meas", 8),
             pad(fmt::format("DC sim (mean ± sd, {} seeds)", seeds), 30), pad("nodes meas", 10),
             pad("nodes sim", 9), pad("error", 7));
  for (const Row* r : rows) {
    const ValidationFabric& f = *r->fabric;
    const std::string sim = !r->ok() ? "failed"
                            : r->dc.size() > 1
                                ? fmt::format("{:.3f} ± {:.3f}", r->dc_mean, r->dc_sd)
                                : fmt::format("{:.3f} ± —", r->dc_mean);
    fmt::print("{} {} {} {} {} {}\n", pad(f.name, width, false),
               pad(fmt::format("{:.3f}", f.dc), 8), pad(sim, 30),
               pad(f.nodes ? fmt::format("{}", *f.nodes) : "—", 10),
               pad(r->ok() ? fmt::format("{:.1f}", r->nodes_mean) : "—", 9),
               pad(r->ok() ? fmt::format("{:+.3f}", r->error()) : "—", 7));
    for (const std::string& e : r->errors) fmt::print("  {}: {}\n", f.name, e);
  }
}

void write_csv(const std::filesystem::path& path, const std::vector<ValidationSet>& sets,
               const std::vector<Row>& rows) {
  std::ofstream out(path);
  out << "set,fabric,measured_dc,sim_dc_mean,sim_dc_sd,seeds,measured_nodes,sim_nodes_mean,"
         "error\n";
  for (const Row& r : rows) {
    const ValidationFabric& f = *r.fabric;
    out << fmt::format("{},\"{}\",{},{},{},{},{},{},{}\n", sets[r.set].name, f.name, f.dc,
                       r.ok() ? fmt::format("{:.4f}", r.dc_mean) : "",
                       r.dc.size() > 1 ? fmt::format("{:.4f}", r.dc_sd) : "", r.dc.size(),
                       f.nodes ? fmt::format("{}", *f.nodes) : "",
                       r.ok() ? fmt::format("{:.2f}", r.nodes_mean) : "",
                       r.ok() ? fmt::format("{:.4f}", r.error()) : "");
  }
  out.close();
  if (!out) throw Error(ErrorKind::kIo, fmt::format("{}: cannot write", path.string()));
}

void report(const std::vector<ValidationSet>& sets, const std::vector<Row>& rows, int seeds) {
  std::vector<const Row*> all;
  for (const Row& r : rows) all.push_back(&r);
  for (std::size_t s = 0; s < sets.size(); ++s) {
    std::vector<const Row*> mine;
    for (const Row* r : all)
      if (r->set == s) mine.push_back(r);
    if (mine.empty()) continue;
    print_table(sets[s], mine, seeds);
    print_stats(sets[s].name, stats_of(mine));
  }
  fmt::print("\n");
  print_stats("all sets", stats_of(all));
}

}  // namespace

int lab_validate(const ValidateOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ValidationSet> sets = load_sets(o);
  const std::vector<Override> extra = parse_overrides(o.sets);
  std::vector<Row> rows = select_rows(sets, o, extra);
  const std::filesystem::path dir = o.out.empty() ? "out/lab-validate" : o.out;
  prepare_output(dir, o.force, kLabValidateOutputs);
  const std::size_t cases = rows.size() * std::size_t(o.seeds);
  const int jobs = int(std::min<std::size_t>(
      o.jobs > 0 ? std::size_t(o.jobs) : std::max(1u, std::thread::hardware_concurrency()), cases));
  print_header(sets, rows, o, jobs);
  simulate(rows, sets, o, extra, jobs);
  report(sets, rows, o.seeds);
  write_csv(dir / "validation.csv", sets, rows);
  std::vector<PlotPoint> points;
  for (const Row& r : rows)
    if (r.ok()) points.push_back({r.fabric->dc, r.dc_mean, r.dc_sd, int(r.set)});
  write_png_rgb((dir / "validation.png").string(), validation_plot(points));
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fmt::print(
      "wrote {} and {} (x measured DC, y simulated, 0..1; y = x solid, +-{} dotted) in "
      "{:.0f} s\n",
      (dir / "validation.csv").string(), (dir / "validation.png").string(), kWithin, wall);
  const bool failed =
      std::any_of(rows.begin(), rows.end(), [](const Row& r) { return !r.errors.empty(); });
  if (failed) fmt::print(stderr, "drape: error: some cases failed (listed under their fabric)\n");
  return failed ? exit_code(ErrorKind::kBlowUp) : 0;
}

}  // namespace drape::cli
