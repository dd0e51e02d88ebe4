// Scene files: TOML text -> Settings, validated once. Every key is documented in docs/scenes.md.
#include <drape/error.h>
#include <drape/scene.h>
#include <drape/solvers.h>

#include "io/assets.h"
#include "io/toml_reader.h"
#include "model/selectors.h"
#include "scene/material_library.h"
#include "scene/scene_sections.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

namespace drape {

using detail::Range;
using detail::TableReader;

namespace {

// The solvers that take constraints (infinite stiffness, tethers), for messages: "xpbd".
std::string constraint_solvers() {
  std::string names;
  for (const SolverTraits& t : solvers())
    if (t.constraints) names += (names.empty() ? "" : "\" or \"") + std::string(t.name);
  return names;
}

}  // namespace

namespace detail {

// [[name]] arrays of tables; a single [name] table is accepted as an array of one.
std::vector<const toml::table*> table_array(const toml::table& root, const std::string& key,
                                            const std::string& source) {
  std::vector<const toml::table*> out;
  const toml::node* n = root.get(key);
  if (!n) return out;
  if (const toml::table* t = n->as_table()) return {t};
  const toml::array* a = n->as_array();
  if (a)
    for (const toml::node& e : *a) {
      if (!e.is_table())
        a = nullptr;
      else
        out.push_back(e.as_table());
    }
  if (!a)
    throw Error(ErrorKind::kInput, fmt::format("{}: {} must be written as [[{}]] tables",
                                               detail::where(*n, source), key, key));
  return out;
}

void hash_bytes(std::uint64_t& h, std::string_view bytes) {
  for (const char c : bytes) h = (h ^ std::uint8_t(c)) * 1099511628211ull;
}

// FNV-1a 64 of the scene's table (toml++ prints keys in order, so equal scenes print equally)
// and of each mesh file it names, as 16 hex digits.
std::string fingerprint(const toml::table& root, const Settings& s) {
  std::uint64_t h = 14695981039346656037ull;
  std::ostringstream text;
  text << root;
  hash_bytes(h, text.str());
  std::vector<std::string> meshes = {s.cloth.mesh};
  for (const ColliderSettings& c : s.colliders) meshes.push_back(c.mesh);
  for (const std::string& m : meshes) {
    hash_bytes(h, "\nmesh " + m + "\n");
    if (!m.empty()) hash_asset(s.base_dir, m, s.source, h);
  }
  return fmt::format("{:016x}", h);
}

void check_readable_asset(TableReader& r, const std::string& key, const std::string& path,
                          const Settings& s) {
  try {
    check_asset(s.base_dir, path, s.source);
  } catch (const Error& e) {
    r.fail(key, e.what());
  }
}

const toml::table& section_table(const toml::table& root, const std::string& key,
                                 const std::string& source) {
  static const toml::table empty;
  const toml::node* n = root.get(key);
  if (!n) return empty;
  if (!n->is_table())
    throw Error(ErrorKind::kInput,
                fmt::format("{}: [{}] must be a table", detail::where(*n, source), key));
  return *n->as_table();
}

}  // namespace detail

using detail::check_grid_memory;
using detail::check_readable_asset;
using detail::read_collider;
using detail::read_output;
using detail::section_table;
using detail::table_array;

namespace {

const std::vector<std::string> kSections = {"description", "simulation", "cloth",  "material",
                                            "collider",    "collision",  "pin",    "motion",
                                            "tearing",     "cut",        "output", "render"};

void read_simulation(const toml::table& t, const std::string& source, SimulationSettings& s) {
  TableReader r(t, "simulation", source);
  r.read("duration", s.duration, Range::closed(1e-6, 1e6));
  r.read("fps", s.fps, Range::closed(1, 10000));
  if (const double frames = std::round(s.duration * double(s.fps)); frames > detail::kMaxFrames)
    r.fail(r.has("duration") ? "duration" : "fps",
           fmt::format("{:g} s at {} fps is {:g} frames; a run has at most {} (shorten "
                       "simulation.duration or lower simulation.fps)",
                       s.duration, s.fps, frames, detail::kMaxFrames));
  if (const toml::node* n = t.get("substeps"); n && n->is_string()) {
    std::string word;
    r.read("substeps", word, {"auto"});
    s.substeps = SimulationSettings::kAutoSubsteps;
  } else {
    r.read("substeps", s.substeps, Range::closed(1, 1000000));
  }
  r.read("solver", s.solver, solver_names());
  r.read("gravity", s.gravity);
  r.read("threads", s.threads, Range::closed(0, 256));
  r.read("cg_tolerance", s.cg_tolerance, {0.0, 1.0, true, true});
  r.read("cg_max_iterations", s.cg_max_iterations, Range::closed(1, 100000));
  r.read("preconditioner", s.preconditioner, {"block-jacobi", "cholesky"});
  r.read("iterations", s.iterations, Range::closed(1, 10000));
  r.read("tethers", s.tethers);
  r.read("precision", s.precision, {"float", "double"});
  r.read("pd_iterations", s.pd_iterations, Range::closed(1, 10000));
  if (const SolverTraits* solver = find_solver(s.solver); s.tethers && !solver->constraints)
    r.fail("tethers",
           fmt::format("tethers are constraints of simulation.solver = \"{}\", not of {}",
                       constraint_solvers(), s.solver));
  r.finish();
}

}  // namespace

// Also used for the material library's files (scene/material_library.cpp).
void read_material_fields(detail::TableReader& r, MaterialSettings& m) {
  r.read("description", m.description);
  r.read("source", m.source);
  r.read("density", m.density, Range::positive());
  // `inf` makes an inextensible (zero-compliance) constraint, which only xpbd can simulate.
  // `stretch` sets both directions; `stretch_warp` / `stretch_weft` then override one.
  if (r.has("stretch")) {
    r.read("stretch", m.stretch_warp, Range::non_negative_or_inf());
    m.stretch_weft = m.stretch_warp;
  }
  r.read("stretch_warp", m.stretch_warp, Range::non_negative_or_inf());
  r.read("stretch_weft", m.stretch_weft, Range::non_negative_or_inf());
  r.read("shear", m.shear, Range::non_negative_or_inf());
  if (r.has("shear_kes")) {  // KES-FB1 G in gf/(cm deg) -> N/m (docs/validation.md)
    if (r.has("shear")) r.fail("shear_kes", "give shear (N/m) or shear_kes (gf/cm/deg), not both");
    double g = 0.0;
    r.read("shear_kes", g, Range::non_negative());
    m.shear = g * kKesShearToModulus;
  }
  std::string bending;
  r.read("bending", bending, {"dihedral", "springs"});
  if (!bending.empty())
    m.bending = bending == "springs" ? BendingModel::kSprings : BendingModel::kDihedral;
  // Rigidities of real fabrics lie between about 1e-7 and 1e-3 N*m; a value of order one is
  // almost surely the report's spring modulus (N/m), which is now `bend_spring`.
  constexpr double kMaxRigidity = 0.1;  // N*m
  for (const char* key : {"bend", "bend_warp", "bend_weft"}) {
    double b = 0.0;
    if (!r.has(key)) continue;
    r.read(key, b, Range::non_negative());
    if (b > kMaxRigidity)
      r.fail(key, fmt::format("{} N*m is not a fabric's bending rigidity (silk ~1e-6, denim ~1e-4, "
                              "at most {}); for the report's skip-one springs write "
                              "bending = \"springs\" and bend_spring = {} (N/m)",
                              b, kMaxRigidity, b));
    if (std::string_view(key) != "bend_weft") m.bend_warp = b;
    if (std::string_view(key) != "bend_warp") m.bend_weft = b;
  }
  r.read("bend_spring", m.bend_spring, Range::non_negative_or_inf());
  r.read("damping", m.damping, Range::non_negative());
  r.read("drag", m.drag, Range::non_negative());
  r.read("friction", m.friction, Range::closed(0.0, 10.0));
  r.read("tear_warp", m.tear_warp, Range::non_negative());
  r.read("tear_weft", m.tear_weft, Range::non_negative());
}

namespace {

void read_cloth(const toml::table& t, Settings& s) {
  ClothSettings& c = s.cloth;
  TableReader r(t, "cloth", s.source);
  r.read_pair("grid", c.nu, c.nv, Range::closed(2, 4096));
  r.read_pair("size", c.width, c.height, Range::positive());
  r.read("center", c.center);
  r.read("u_axis", c.u_axis, true);
  r.read("v_axis", c.v_axis, true);
  r.read("mesh", c.mesh);
  r.read("scale", c.mesh_scale, Range::positive());
  r.read("velocity", c.velocity);
  std::string shape, diagonals;
  r.read("shape", shape, {"rectangle", "disk"});
  r.read("diagonals", diagonals, {"crossed", "shared"});
  c.shared_diagonals = diagonals == "shared";
  if (shape == "disk") c.shape = ClothShape::kDisk;
  r.read_points("outline", c.outline, 3);
  if (!c.outline.empty()) {
    if (r.has("shape")) r.fail("outline", "give either `shape` or `outline`, not both");
    c.shape = ClothShape::kPolygon;
  }
  std::string material;
  r.read("material", material, detail::material_names());
  if (!material.empty()) s.material = detail::find_material(material);
  if (!c.mesh.empty()) {
    for (const char* grid_key : {"grid", "size", "v_axis", "shape", "outline", "diagonals"})
      if (r.has(grid_key)) r.fail(grid_key, "applies to grid cloths only (this cloth is a mesh)");
    check_readable_asset(r, "mesh", c.mesh, s);
  }
  if (c.mesh.empty() && r.has("scale")) r.fail("scale", "applies to mesh cloths only");
  c.u_axis.normalize();
  c.v_axis.normalize();
  if (c.is_grid() && std::abs(c.u_axis.dot(c.v_axis)) > 1e-6)
    r.fail("v_axis", "must be perpendicular to u_axis");
  r.finish();
}

void read_material(const toml::table& t, const std::string& source, MaterialSettings& m) {
  TableReader r(t, "material", source);
  read_material_fields(r, m);
  r.finish();
}

void read_collision(const toml::table& t, const std::string& source, CollisionSettings& c) {
  TableReader r(t, "collision", source);
  r.read("continuous", c.continuous);
  r.read("self", c.self);
  r.read("self_thickness", c.self_thickness, Range::positive());
  r.read("self_friction", c.self_friction, Range::non_negative());
  c.self_static_friction = std::max(c.self_static_friction, c.self_friction);
  r.read("self_static_friction", c.self_static_friction, Range::non_negative());
  if (c.self_static_friction < c.self_friction)
    r.fail("self_static_friction",
           fmt::format("must be at least self_friction ({})", c.self_friction));
  r.read("self_iterations", c.self_iterations, Range::closed(1, 100));
  r.finish();
}

// Selectors are checked here, with the file position, when the cloth is a grid; a mesh's
// vertex count is known only once the model is built, which checks index ranges again.
void read_selectors(TableReader& r, std::vector<std::string>& select, const Settings& s) {
  r.read_strings("select", select);
  if (select.empty()) r.fail("select", "missing; e.g. select = \"corner:top-left\"");
  const int nu = s.cloth.is_grid() ? s.cloth.nu : 0, nv = s.cloth.is_grid() ? s.cloth.nv : 0;
  const std::size_t count = s.cloth.is_grid() ? std::size_t(nu) * std::size_t(nv) : 0;
  for (const std::string& sel : select) {
    const detail::Selection found = detail::resolve_selector(sel, nu, nv, count);
    if (!found.error.empty()) r.fail("select", found.error);
  }
}

PinSettings read_pin(const toml::table& t, const std::string& section, const Settings& s) {
  PinSettings p;
  TableReader r(t, section, s.source);
  read_selectors(r, p.select, s);
  r.finish();
  return p;
}

MotionSettings read_motion(const toml::table& t, const std::string& section, const Settings& s) {
  MotionSettings m;
  TableReader r(t, section, s.source);
  read_selectors(r, m.select, s);
  r.read("direction", m.direction, true);
  m.direction.normalize();
  r.read("speed", m.speed, Range::non_negative());
  r.read("angular_velocity", m.angular_velocity);
  r.read("pivot", m.pivot);
  if (r.has("pivot") && !r.has("angular_velocity"))
    r.fail("pivot", "a pivot needs an angular_velocity to turn about");
  r.read("start", m.start, Range::non_negative());
  r.read("end", m.end, Range::non_negative());
  if (m.end <= m.start) r.fail("end", fmt::format("must be after start ({} s)", m.start));
  r.finish();
  return m;
}

void check_inextensible(const toml::table& root, const Settings& s) {
  const MaterialSettings& m = s.material;
  const SolverTraits* solver = find_solver(s.simulation.solver);
  if (solver == nullptr || solver->constraints) return;  // an unknown one is refused already
  for (const auto& [key, value] : {std::pair{"stretch_warp", m.stretch_warp},
                                   {"stretch_weft", m.stretch_weft},
                                   {"shear", m.shear},
                                   {"bend_spring", m.bend_spring}}) {
    if (std::isfinite(value)) continue;
    TableReader r(section_table(root, "material", s.source), "material", s.source);
    const std::string written =
        std::string_view(key).starts_with("stretch") && !r.has(key) ? "stretch" : key;
    r.fail(written, fmt::format("inf (inextensible) needs simulation.solver = \"{}\"; {} needs "
                                "a finite stiffness",
                                constraint_solvers(), s.simulation.solver));
  }
}

bool overridden(const std::vector<Override>& overrides, std::string_view path) {
  return std::any_of(overrides.begin(), overrides.end(),
                     [&](const Override& o) { return o.path == path; });
}

// Prints a note to stderr, once per process for the same text.
void note_once(const std::string& text) {
  static std::mutex mutex;
  static std::set<std::string> printed;
  const std::lock_guard lock(mutex);
  if (printed.insert(text).second) fmt::print(stderr, "drape: note: {}\n", text);
}

const std::vector<std::string> kThresholdKeys = {"max_force", "max_strain"};
const std::vector<std::string> kProgressiveKeys = {"strength", "strength_warp", "strength_weft",
                                                   "max_per_step", "crack_speed"};

void read_tearing(const toml::table& t, const std::string& source, const MaterialSettings& m,
                  const std::vector<Override>& overrides, TearingSettings& tear) {
  TableReader r(t, "tearing", source);
  tear.enabled = true;  // writing a [tearing] section turns it on unless enabled = false
  r.read("enabled", tear.enabled);
  // Without a model key, the keys written choose: max_force / max_strain are the threshold
  // rule's, anything else is progressive (the default).
  std::string model = r.has("max_force") || r.has("max_strain") ? "threshold" : "progressive";
  const bool inferred = !r.has("model");
  r.read("model", model, {"progressive", "threshold"});
  tear.model = model == "threshold" ? TearingModel::kThreshold : TearingModel::kProgressive;
  // A model chosen on the command line (--set tearing.model=..., or --set tearing.max_force=...
  // on a scene that names no model) makes the scene's keys of the other model moot: they are
  // ignored, with a note, rather than refused at a line the user never wrote.
  const bool by_override =
      inferred ? model == "threshold" && std::all_of(kThresholdKeys.begin(), kThresholdKeys.end(),
                                                     [&](const std::string& k) {
                                                       return !r.has(k) ||
                                                              overridden(overrides, "tearing." + k);
                                                     })
               : overridden(overrides, "tearing.model");
  std::vector<std::string> ignored_keys;
  if (by_override) {
    std::string ignored;
    for (const std::string& k : model == "threshold" ? kProgressiveKeys : kThresholdKeys)
      if (!overridden(overrides, "tearing." + k) && r.has(k)) {  // has(): read, so known
        ignored_keys.push_back(k);
        ignored += fmt::format("{}tearing.{}", ignored.empty() ? "" : ", ", k);
      }
    if (!ignored.empty())
      note_once(
          fmt::format("tearing.model = \"{}\" (set on the command line) ignores the {} "
                      "model's keys in {}: {}",
                      model, model == "threshold" ? "progressive" : "threshold", source, ignored));
  }
  if (tear.model == TearingModel::kThreshold) {
    r.read("max_force", tear.max_force, Range::non_negative());
    r.read("max_strain", tear.max_strain, Range::non_negative());
    if (tear.enabled && tear.max_force == 0.0 && tear.max_strain == 0.0)
      r.fail("max_force",
             "tearing is enabled but neither max_force nor max_strain is set (> 0) for the "
             "threshold model");
  } else {
    // The strength defaults to the material's tear_warp / tear_weft (N/m).
    double strength = 0.0;
    r.read("strength", strength, Range::non_negative());
    tear.strength_warp = strength > 0.0 ? strength : m.tear_warp;
    tear.strength_weft = strength > 0.0 ? strength : m.tear_weft;
    r.read("strength_warp", tear.strength_warp, Range::non_negative());
    r.read("strength_weft", tear.strength_weft, Range::non_negative());
    r.read("max_per_step", tear.max_per_step, Range::closed(1, 1e9));
    r.read("crack_speed", tear.crack_speed, Range::non_negative());
    for (const std::string& key : kThresholdKeys)
      if (r.has(key) &&
          std::find(ignored_keys.begin(), ignored_keys.end(), key) == ignored_keys.end())
        r.fail(key,
               "belongs to tearing.model = \"threshold\"; the progressive model reads "
               "strength (N/m)");
    if (tear.enabled &&
        !(std::isfinite(m.stretch_warp) && std::isfinite(m.stretch_weft) && std::isfinite(m.shear)))
      r.fail("model",
             "progressive tearing reads the membrane's stress from its stretch and shear moduli, "
             "which must be finite (not inf); use model = \"threshold\" with max_strain for "
             "an inextensible cloth");
    if (tear.enabled && !(tear.strength_warp > 0.0 && tear.strength_weft > 0.0))
      r.fail("strength",
             "progressive tearing needs a strength in N/m: tearing.strength (or strength_warp "
             "and strength_weft), or the material's tear_warp and tear_weft");
  }
  r.finish();
}

CutSettings read_cut(const toml::table& t, const std::string& section, const std::string& source) {
  CutSettings c;
  TableReader r(t, section, source);
  for (const char* key : {"from", "to"})
    if (!r.has(key))
      r.fail(key, "missing; a cut runs from = [x, y, z] to = [x, y, z] (m, at rest)");
  r.read("from", c.from);
  r.read("to", c.to);
  r.read("time", c.time, Range::non_negative());
  if ((c.to - c.from).norm() == 0.0) r.fail("to", "the cut has zero length (to = from)");
  r.finish();
  return c;
}

void read_render(const toml::table& t, const std::string& source, RenderSettings& o) {
  TableReader r(t, "render", source);
  r.read("width", o.width, Range::closed(16, 8192));
  r.read("height", o.height, Range::closed(16, 8192));
  if (r.has("eye")) {
    Vec3 eye;
    r.read("eye", eye);
    o.eye = eye;
  }
  if (r.has("target")) {
    Vec3 target;
    r.read("target", target);
    o.target = target;
  }
  if (o.eye && o.target && (*o.eye - *o.target).norm() == 0.0)
    r.fail("target", "the camera's eye and target are the same point");
  r.read("fov", o.fov, {1.0, 170.0, false, false});
  for (auto [key, colour] : {std::pair{"front", &o.front}, std::pair{"back", &o.back},
                             std::pair{"background", &o.background}}) {
    r.read(key, *colour);
    for (int k = 0; k < 3; ++k)
      if (!((*colour)[k] >= 0.0 && (*colour)[k] <= 1.0))
        r.fail(key, "a colour is three numbers in [0, 1] (red, green, blue)");
  }
  r.read("shadows", o.shadows);
  r.read("samples", o.samples, Range::closed(1, 16));
  r.finish();
}

// Walks `path` ("collider.0.friction") into the document, creating tables as needed, and sets
// the value. Array segments are indices.
void apply_override(toml::table& root, const Override& o) {
  const std::string source = fmt::format("--set {}={}", o.path, o.value);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + o.value, source);
  } catch (const toml::parse_error&) {
    parsed.insert("v", o.value);  // not TOML: take it as a plain string
  }
  if (!parsed.contains("v") || parsed.size() != 1)
    throw Error(ErrorKind::kInput, fmt::format("{}: the value must be one TOML value", source));
  std::vector<std::string> segments;
  std::stringstream ss(o.path);
  for (std::string seg; std::getline(ss, seg, '.');) {
    if (seg.empty())
      throw Error(ErrorKind::kInput, fmt::format("{}: empty key in the path", source));
    segments.push_back(seg);
  }
  toml::node* current = &root;
  for (std::size_t i = 0; i + 1 < segments.size(); ++i) {
    const std::string& seg = segments[i];
    toml::node* next = nullptr;
    if (toml::table* t = current->as_table()) {
      const std::string& after = segments[i + 1];
      const bool index_follows =
          !after.empty() && after.find_first_not_of("0123456789") == std::string::npos;
      if (!t->contains(seg) && index_follows)
        throw Error(ErrorKind::kInput,
                    fmt::format("{}: the scene has no [[{}]] entries; --set changes existing "
                                "entries only (add them to the scene file)",
                                source, seg));
      if (!t->contains(seg)) t->insert(seg, toml::table{});
      next = t->get(seg);
    } else if (toml::array* a = current->as_array()) {
      char* end = nullptr;
      const long index = std::strtol(seg.c_str(), &end, 10);
      if (*end != '\0' || index < 0 || std::size_t(index) >= a->size())
        throw Error(ErrorKind::kInput,
                    fmt::format("{}: '{}' is not an index of the {} entries there", source, seg,
                                a->size()));
      next = a->get(std::size_t(index));
    }
    if (!next || !(next->is_table() || next->is_array()))
      throw Error(ErrorKind::kInput, fmt::format("{}: '{}' is not a table", source, seg));
    current = next;
  }
  toml::table* target = current->as_table();
  if (!target)
    throw Error(ErrorKind::kInput, fmt::format("{}: the last key must name a table entry", source));
  target->insert_or_assign(segments.back(), std::move(*parsed.get("v")));
}

}  // namespace

Override parse_override(std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw Error(
        ErrorKind::kInput,
        fmt::format("--set {}: expected key.path=value, e.g. simulation.substeps=40", text));
  return {std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
}

Settings load_scene_text(std::string_view toml_text, const std::string& source,
                         const std::string& name, const std::string& base_dir,
                         const std::vector<Override>& overrides) {
  toml::table root = detail::parse_toml(toml_text, source);
  // A fabric chosen with --set cloth.material is the whole material: the scene's [material]
  // gives way to it (its keys would shadow the fabric's one by one), and only --set
  // material.KEY tunes it further.
  if (std::any_of(overrides.begin(), overrides.end(),
                  [](const Override& o) { return o.path == "cloth.material"; }))
    root.erase("material");
  for (const Override& o : overrides) apply_override(root, o);

  Settings s;
  s.name = name;
  s.source = source;
  s.base_dir = base_dir;
  TableReader top(root, "", source);
  top.read("description", s.description);
  for (const std::string& key : kSections) top.has(key);  // known top-level keys
  top.finish();

  read_simulation(section_table(root, "simulation", source), source, s.simulation);
  read_cloth(section_table(root, "cloth", source), s);
  read_material(section_table(root, "material", source), source, s.material);
  const auto colliders = table_array(root, "collider", source);
  for (std::size_t i = 0; i < colliders.size(); ++i)
    s.colliders.push_back(read_collider(*colliders[i], fmt::format("collider[{}]", i), s));
  const auto pins = table_array(root, "pin", source);
  for (std::size_t i = 0; i < pins.size(); ++i)
    s.pins.push_back(read_pin(*pins[i], fmt::format("pin[{}]", i), s));
  const auto motions = table_array(root, "motion", source);
  for (std::size_t i = 0; i < motions.size(); ++i)
    s.motions.push_back(read_motion(*motions[i], fmt::format("motion[{}]", i), s));
  if (root.contains("tearing"))
    read_tearing(section_table(root, "tearing", source), source, s.material, overrides, s.tearing);
  read_collision(section_table(root, "collision", source), source, s.collision);
  const auto cuts = table_array(root, "cut", source);
  for (std::size_t i = 0; i < cuts.size(); ++i)
    s.cuts.push_back(read_cut(*cuts[i], fmt::format("cut[{}]", i), source));
  read_output(section_table(root, "output", source), source, s.output);
  read_render(section_table(root, "render", source), source, s.render);
  check_inextensible(root, s);
  check_grid_memory(root, s);
  s.fingerprint = detail::fingerprint(root, s);
  return s;
}

Settings load_scene(const std::string& path_or_name, const std::vector<Override>& overrides) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // A bare built-in name ("drape", no folder, no extension) is the built-in scene even when a
  // file of that name lies in the current folder (the drape binary itself, in its build folder).
  const bool bare =
      path_or_name.find('/') == std::string::npos && !fs::path(path_or_name).has_extension();
  const auto* builtin = bare ? detail::find_embedded_asset(path_or_name + ".toml") : nullptr;
  if (!builtin && fs::is_regular_file(path_or_name, ec)) {
    std::ifstream in(path_or_name, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    if (!in) throw Error(ErrorKind::kInput, fmt::format("{}: cannot read the file", path_or_name));
    const fs::path p(path_or_name);
    const std::string base = p.parent_path().empty() ? "." : p.parent_path().string();
    return load_scene_text(text.str(), path_or_name, p.stem().string(), base, overrides);
  }
  if (const auto* asset = builtin ? builtin : detail::find_embedded_asset(path_or_name + ".toml")) {
    const std::string_view text(reinterpret_cast<const char*>(asset->data), asset->size);
    return load_scene_text(text, fmt::format("<built-in {}>", path_or_name), path_or_name, "",
                           overrides);
  }
  std::vector<std::string> names;
  for (const BuiltinScene& b : builtin_scenes()) names.push_back(b.name);
  const std::string near = detail::closest_match(path_or_name, names);
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  throw Error(
      ErrorKind::kInput,
      fmt::format("{}: no such scene file or built-in scene{}; built-in scenes: {}", path_or_name,
                  near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near), list));
}

std::vector<BuiltinScene> builtin_scenes() {
  std::vector<BuiltinScene> out;
  for (auto* a = detail::embedded_assets_begin(); a != detail::embedded_assets_end(); ++a) {
    const std::string_view path(a->path);
    if (path.find('/') != std::string_view::npos || !path.ends_with(".toml")) continue;
    const std::string name(path.substr(0, path.size() - 5));
    std::string description;
    try {
      const toml::table t =
          toml::parse(std::string_view(reinterpret_cast<const char*>(a->data), a->size), name);
      description = t["description"].value_or(std::string());
    } catch (const toml::parse_error&) {
      description = "(does not parse)";
    }
    out.push_back({name, description});
  }
  return out;
}

}  // namespace drape
