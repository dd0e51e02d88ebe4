// `drape lab validate`: published Cusick measurements (materials/validation/*.toml) read, turned
// into drape tests of the "default" material with the fabric's measured density, bending and
// shear, and run side by side. Nothing is fitted to the measured DC.
#include <drape/error.h>
#include <drape/lab.h>

#include "io/assets.h"
#include "io/toml_reader.h"
#include "scene/scene_sections.h"

#include <fmt/format.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <numeric>
#include <sstream>
#include <thread>

namespace drape {

namespace {

using detail::Range;
using detail::TableReader;

constexpr std::string_view kSetPrefix = "materials/validation/";

void require(TableReader& r, std::string_view key) {
  if (!r.has(key)) r.fail(key, "missing (every fabric needs it: docs/validation.md)");
}

// (0, 0.1] N*m: as a scene's bend keys (read_material_fields), a fabric's B is far below 0.1.
Range rigidity_range() {
  return {0.0, 0.1, true, false};
}

void read_optional(TableReader& r, std::string_view key, std::optional<double>& out, Range range) {
  if (!r.has(key)) return;
  double v = 0.0;
  r.read(key, v, range);
  out = v;
}

ValidationFabric read_fabric(const toml::table& t, std::size_t index, const std::string& file) {
  ValidationFabric f;
  f.where = detail::where(t, file);
  TableReader r(t, fmt::format("fabric[{}]", index), file);
  for (const char* key : {"name", "density", "bend_warp", "bend_weft", "dc"}) require(r, key);
  r.read("name", f.name);
  if (f.name.empty()) r.fail("name", "must not be empty");
  r.read("density", f.density, Range::positive());
  r.read("bend_warp", f.bend_warp, rigidity_range());
  r.read("bend_weft", f.bend_weft, rigidity_range());
  r.read("dc", f.dc, Range::closed(0.0, 1.0));
  read_optional(r, "shear_kes", f.shear_kes, Range::positive());
  read_optional(r, "shear_fast", f.shear_fast, Range::positive());
  read_optional(r, "bend_warp_kes", f.bend_warp_kes, rigidity_range());
  read_optional(r, "bend_weft_kes", f.bend_weft_kes, rigidity_range());
  read_optional(r, "stretch_warp", f.stretch_warp, Range::positive());
  read_optional(r, "stretch_weft", f.stretch_weft, Range::positive());
  read_optional(r, "thickness", f.thickness, Range::positive());
  if (r.has("nodes")) {
    int n = 0;
    r.read("nodes", n, Range::closed(1.0, 100.0));
    f.nodes = n;
  }
  r.finish();
  return f;
}

}  // namespace

ValidationSet parse_validation_set(std::string_view text, const std::string& file,
                                   const std::string& name) {
  const toml::table root = detail::parse_toml(text, file);
  ValidationSet set;
  set.name = name;
  set.file = file;
  TableReader top(root, "", file);
  if (!top.has("source"))
    top.fail("source", "missing: the citation of the set (authors, year, table)");
  top.read("source", set.source);
  if (set.source.empty()) top.fail("source", "must not be empty");
  top.read("specimen", set.specimen, Range::positive());
  top.read("disk", set.disk, Range::positive());
  if (!(set.specimen > set.disk))
    top.fail("disk", fmt::format("must be smaller than the specimen ({} m, got {} m)", set.specimen,
                                 set.disk));
  top.has("fabric");
  top.finish();
  const auto tables = detail::table_array(root, "fabric", file);
  if (tables.empty()) throw Error(ErrorKind::kInput, fmt::format("{}: no [[fabric]] tables", file));
  for (std::size_t i = 0; i < tables.size(); ++i) {
    ValidationFabric f = read_fabric(*tables[i], i, file);
    for (const ValidationFabric& g : set.fabrics)
      if (g.name == f.name)
        throw Error(ErrorKind::kInput, fmt::format("{}: fabric[{}].name: '{}' is already at {}",
                                                   f.where, i, f.name, g.where));
    set.fabrics.push_back(std::move(f));
  }
  return set;
}

ValidationSet load_validation_set(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in || !std::filesystem::is_regular_file(path))
    throw Error(ErrorKind::kInput, fmt::format("{}: cannot read the validation set", path));
  return parse_validation_set(text.str(), path, std::filesystem::path(path).stem().string());
}

std::vector<ValidationSet> builtin_validation_sets() {
  std::vector<ValidationSet> out;
  for (auto* a = detail::embedded_assets_begin(); a != detail::embedded_assets_end(); ++a) {
    const std::string_view path(a->path);
    if (!path.starts_with(kSetPrefix) || !path.ends_with(".toml")) continue;
    const std::string name(path.substr(kSetPrefix.size(), path.size() - kSetPrefix.size() - 5));
    const std::string_view text(reinterpret_cast<const char*>(a->data), a->size);
    out.push_back(parse_validation_set(text, fmt::format("<built-in {}>", path), name));
  }
  std::sort(out.begin(), out.end(),
            [](const ValidationSet& x, const ValidationSet& y) { return x.name < y.name; });
  return out;
}

std::vector<Override> validation_overrides(const ValidationFabric& f) {
  // fmt's "{}" is the shortest text that reads back as the same double, and valid TOML.
  std::vector<Override> out = {{"material.density", fmt::format("{}", f.density)},
                               {"material.bend_warp", fmt::format("{}", f.bend_warp)},
                               {"material.bend_weft", fmt::format("{}", f.bend_weft)}};
  if (f.shear_kes)
    out.push_back({"material.shear_kes", fmt::format("{}", *f.shear_kes)});
  else if (f.shear_fast)
    out.push_back({"material.shear", fmt::format("{}", *f.shear_fast)});
  if (f.stretch_warp) out.push_back({"material.stretch_warp", fmt::format("{}", *f.stretch_warp)});
  if (f.stretch_weft) out.push_back({"material.stretch_weft", fmt::format("{}", *f.stretch_weft)});
  return out;
}

DrapeSetup validation_setup(const ValidationSet& set, const ValidationFabric& fabric, double edge,
                            std::uint64_t seed, const std::vector<Override>& extra) {
  auto is_shear = [](const Override& o) {
    return o.path == "material.shear" || o.path == "material.shear_kes";
  };
  const bool user_shear = std::any_of(extra.begin(), extra.end(), is_shear);
  DrapeSetup setup;
  setup.material = "default";
  setup.edge = edge;
  setup.specimen = set.specimen;
  setup.disk = set.disk;
  setup.seed = seed;
  for (Override& o : validation_overrides(fabric))
    if (!(user_shear && is_shear(o))) setup.overrides.push_back(std::move(o));
  setup.overrides.insert(setup.overrides.end(), extra.begin(), extra.end());
  return setup;
}

void run_validation(std::vector<ValidationCase>& cases, int jobs,
                    const std::function<void(const ValidationCase&, std::size_t)>& done) {
  std::atomic<std::size_t> next{0};
  std::mutex report;
  auto work = [&] {
    for (std::size_t i = next++; i < cases.size(); i = next++) {
      ValidationCase& c = cases[i];
      try {
        const DrapeResult r = drape_test(c.setup);
        c.coefficient = r.coefficient;
        c.nodes = r.nodes;
        c.frames = r.frames;
      } catch (const std::exception& e) {
        c.error = e.what();
      }
      if (done) {
        const std::lock_guard<std::mutex> lock(report);
        done(c, i);
      }
    }
  };
  const int workers = std::clamp(jobs, 1, int(std::max<std::size_t>(cases.size(), 1)));
  std::vector<std::thread> pool;
  for (int k = 1; k < workers; ++k) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

std::vector<double> average_ranks(const std::vector<double>& values) {
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(values.size(), 0.0);
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i + 1;
    while (j < order.size() && values[order[j]] == values[order[i]]) ++j;
    const double rank = 0.5 * double(i + 1 + j);  // the mean of ranks i+1 .. j
    for (std::size_t k = i; k < j; ++k) ranks[order[k]] = rank;
    i = j;
  }
  return ranks;
}

// Spearman (1904): Pearson's product-moment correlation of the ranks, ties at average rank.
double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (a.size() != b.size() || a.size() < 2) return nan;
  const std::vector<double> ra = average_ranks(a), rb = average_ranks(b);
  const double mean = 0.5 * double(a.size() + 1);  // ranks 1..n average (n+1)/2, ties too
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  if (saa == 0.0 || sbb == 0.0) return nan;
  return sab / std::sqrt(saa * sbb);
}

}  // namespace drape
