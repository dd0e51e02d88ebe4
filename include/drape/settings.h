// Settings: what the user asked for, validated once (by the scene loader), with defaults and
// units at the declaration. Nothing here is derived; the model (model.h) is built from it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace drape {

using Vec3 = Eigen::Vector3d;

struct SimulationSettings {
  double duration = 5.0;  // s, simulated time of a run
  int fps = 60;           // frames per second (one output frame each)
  // Solver steps per frame, dt = 1 / (fps * substeps); kAutoSubsteps ("auto", the default):
  // the solver picks them from the scene when the simulation is made (solvers/step_choice.cpp),
  // and Simulation::resolved() holds the number chosen (settings() keeps "auto").
  static constexpr int kAutoSubsteps = 0;
  int substeps = kAutoSubsteps;
  std::string solver = "symplectic-euler";
  Vec3 gravity{0.0, -9.81, 0.0};  // m/s^2
  int threads = 0;  // worker threads, 0 = all cores; results are the same bits for any count
  double cg_tolerance = 1e-6;   // implicit-euler: CG stops at this relative residual
  int cg_max_iterations = 500;  // implicit-euler: CG iteration cap per step
  // implicit-euler: CG's preconditioner, "block-jacobi" (each particle's 3x3 block) or
  // "cholesky" (a sparse factor of the whole matrix, refreshed when CG needs more than a few
  // iterations: for sheets of a few thousand particles, settling or stiff).
  std::string preconditioner = "block-jacobi";
  int iterations = 1;  // xpbd: constraint iterations per step
  // xpbd: long-range attachments (Kim, Chentanez & Mueller 2012): each particle stays within
  // its rest distance of the nearest pinned particle, which holds inextensible cloth at few sweeps.
  bool tethers = false;
  // xpbd: the precision of the constraint sweeps, "float" (SIMD batches twice as wide) or
  // "double"; the state, time and energies are double either way.
  std::string precision = "float";
  int pd_iterations = 10;  // projective: local-global iterations per step

  bool auto_substeps() const { return substeps == kAutoSubsteps; }
  double dt() const { return 1.0 / (double(fps) * double(substeps)); }  // once substeps is set
  int frame_count() const;  // frames in `duration` (rounded to nearest)
};

// How bending is modelled: a dihedral hinge per interior edge with a true rigidity (N*m), or the
// report's springs that skip one particle (no linear rigidity; kept for comparison).
enum class BendingModel { kDihedral, kSprings };

// KES-FB1 shear rigidity G, gf/(cm degree), as the shear modulus per radian (N/m): 1 gf/(cm deg) =
// 9.80665e-3 N / 0.01 m / (pi/180 rad) = 56.19 N/m (the `shear_kes` key; docs/validation.md).
inline constexpr double kKesShearToModulus = 9.80665e-3 / 0.01 * 180.0 / 3.14159265358979323846;

// A fabric's constitutive parameters, all per unit width or area so that they do not depend on
// the grid: model.cpp maps them onto springs and hinges by each element's share of the sheet.
// Warp is the cloth's u axis (grid columns), weft its v axis.
struct MaterialSettings {
  std::string name = "default";
  std::string description;      // one line, for `drape materials`
  std::string source;           // where the numbers come from (library materials)
  double density = 0.2;         // kg/m^2, areal density
  double stretch_warp = 500.0;  // N/m, membrane stretch modulus along u (force/width/strain)
  double stretch_weft = 500.0;  // N/m, the same along v
  double shear = 50.0;          // N/m, in-plane shear modulus (`shear_kes`: from KES G)
  BendingModel bending = BendingModel::kDihedral;
  double bend_warp = 1e-5;   // N*m, bending rigidity B per unit width, curvature along u
  double bend_weft = 1e-5;   // N*m, the same for curvature along v
  double bend_spring = 5.0;  // N/m, modulus of the skip-one springs (bending = "springs")
  double damping = 0.005;    // N*s/m, viscous modulus along springs (force per width per strain/s)
  double drag = 0.05;        // N*s/m^3 = kg/(m^2 s), air drag per unit area and velocity
  double friction = 0.5;     // Coulomb coefficient on colliders that do not set their own
  double tear_warp = 0.0;    // N/m, breaking strength per unit width along u (0 = not given)
  double tear_weft = 0.0;    // N/m, the same along v
};

// The outline of a grid cloth: the whole rectangle, the disk (ellipse) inscribed in it, or a
// polygon.
enum class ClothShape { kRectangle, kDisk, kPolygon };

struct ClothSettings {
  // Either a rectangular grid (mesh empty) or a triangle mesh read from an OBJ file.
  int nu = 70;          // particles along the width (u axis, columns)
  int nv = 70;          // particles along the height (v axis, rows, row 0 = top)
  double width = 1.0;   // m, along u
  double height = 1.0;  // m, along v
  ClothShape shape = ClothShape::kRectangle;  // grid cells kept: all, or those inside the shape
  // Grid shear springs: both diagonals of each cell ("crossed"), or only the one its two
  // triangles share ("shared"), which does not resist folds along it (model.cpp).
  bool shared_diagonals = false;
  // kPolygon: the outline in sheet coordinates (m along u and v from the centre), in order.
  std::vector<std::array<double, 2>> outline;
  Vec3 center{0.0, 1.0, 0.0};    // m, centre of the sheet (grid) or translation (mesh)
  Vec3 u_axis{1.0, 0.0, 0.0};    // direction of the columns (unit after validation)
  Vec3 v_axis{0.0, 0.0, 1.0};    // direction from row 0 to the last row (unit, orthogonal to u)
  std::string mesh;              // path of an OBJ triangle mesh, resolved against the scene
  double mesh_scale = 1.0;       // mesh coordinates are multiplied by this, then translated
  Vec3 velocity{0.0, 0.0, 0.0};  // m/s, initial velocity of every particle
  bool is_grid() const { return mesh.empty(); }
};

enum class ColliderType { kPlane, kSphere, kCapsule, kBox, kMesh };

// A collider's pose over time, x_world = R(t) (x - pivot) + pivot + T(t) for a point x of the
// shape as written in the scene: either constant velocities over [start, end], or keyframes.
struct ColliderKeyframe {
  double time = 0.0;             // s
  Vec3 offset{0.0, 0.0, 0.0};    // m, translation T at that time
  Vec3 rotation{0.0, 0.0, 0.0};  // degrees about x, then y, then z (about the pivot)
};

struct ColliderMotion {
  Vec3 velocity{0.0, 0.0, 0.0};             // m/s, linear
  Vec3 angular_velocity{0.0, 0.0, 0.0};     // rad/s, about `pivot` (axis = direction)
  std::optional<Vec3> pivot;                // m; default: the shape's centre (point for a plane)
  double start = 0.0;                       // s, the motion begins
  double end = 1e300;                       // s, and ends (the collider then stays where it is)
  std::vector<ColliderKeyframe> keyframes;  // if any: the pose is interpolated between them
  bool moves() const {
    return !keyframes.empty() || velocity.squaredNorm() > 0.0 ||
           angular_velocity.squaredNorm() > 0.0;
  }
};

struct ColliderSettings {
  ColliderType type = ColliderType::kPlane;
  Vec3 point{0.0, 0.0, 0.0};   // plane: a point on it (m)
  Vec3 normal{0.0, 1.0, 0.0};  // plane: outward unit normal
  Vec3 center{0.0, 0.0, 0.0};  // sphere, box: centre (m); mesh: translation; sphere fitted to mesh
  double radius = 0.5;         // sphere, capsule: radius (m); fitted when a sphere has `mesh`
  Vec3 from{0.0, 0.0, 0.0};    // capsule: centre of one end cap (m)
  Vec3 to{0.0, 1.0, 0.0};      // capsule: centre of the other end cap (m)
  Vec3 size{1.0, 1.0, 1.0};    // box: full extents along its axes (m)
  Vec3 rotation{0.0, 0.0, 0.0};  // box, mesh: degrees about x, then y, then z (about center)
  std::string mesh;              // mesh: closed OBJ triangle mesh; sphere: OBJ fitted by a sphere
  double scale = 1.0;     // mesh: coordinates are multiplied by this, rotated, then translated
  double friction = 0.5;  // Coulomb coefficient while sliding (kinetic), 0 = frictionless
  double static_friction = 0.5;  // Coulomb coefficient to start sliding (>= friction)
  double restitution = 0.0;      // normal velocity kept after impact, 0 = inelastic
  double thickness = 0.005;      // m, contact offset: particles are kept this far out
  ColliderMotion motion;
};

// Contact settings for the whole scene ([collision]).
struct CollisionSettings {
  bool continuous = true;         // swept test against colliders: nothing tunnels through in a step
  bool self = false;              // cloth against its own triangles
  double self_thickness = 0.004;  // m, the distance kept between two layers of cloth
  double self_friction = 0.3;     // cloth on cloth, kinetic
  double self_static_friction = 0.4;  // cloth on cloth, static
  int self_iterations = 3;            // contact sweeps per step
};

// Particles chosen by selectors such as "corner:top-left", "row:0", "col:3", "index:17", "all".
struct PinSettings {
  std::vector<std::string> select;
};

// The selected particles move kinematically for t in [start, end]: with velocity
// speed * direction, and turning at angular_velocity about pivot (which moves with them).
struct MotionSettings {
  std::vector<std::string> select;
  Vec3 direction{1.0, 0.0, 0.0};         // unit after validation
  double speed = 0.1;                    // m/s
  Vec3 angular_velocity{0.0, 0.0, 0.0};  // rad/s, axis = direction, right-handed
  Vec3 pivot{0.0, 0.0, 0.0};             // m, a point on the axis at `start`
  double start = 0.0;                    // s
  double end = 1.0;                      // s
};

enum class TearingModel : std::uint8_t { kProgressive, kThreshold };

struct TearingSettings {
  bool enabled = false;
  // "progressive" (the default): an edge of the triangle mesh tears when the membrane's tension
  // across it passes the fabric's strength, a few edges per step, and the mesh splits there.
  // "threshold": the report's rule, a spring breaks when its force or strain passes a limit.
  TearingModel model = TearingModel::kProgressive;
  double max_force = 0.0;      // threshold: N, elastic force above which a spring breaks (0 = none)
  double max_strain = 0.0;     // threshold: strain (dL/L) above which a spring breaks (0 = none)
  double strength_warp = 0.0;  // progressive: N/m, tension across the warp (u) that tears it
  double strength_weft = 0.0;  // progressive: N/m, the same across the weft (v)
  int max_per_step = 1;        // progressive: edges that may tear in one step (most loaded first)
  // progressive: m/s, the fastest a crack runs. An overloaded edge of rest length l gathers
  // damage at (crack_speed / l) (1 - strength / load) and tears when it reaches 1; damage never
  // heals, so repeated overloads add up. 0 tears an overloaded edge at once.
  double crack_speed = 1.0;
};

// A scripted cut: at `time`, the cloth is cut along the mesh edges that follow the segment
// from -> to (points near the cloth at rest).
struct CutSettings {
  Vec3 from{0.0, 0.0, 0.0}, to{0.0, 0.0, 0.0};  // m, in the rest configuration
  double time = 0.0;                            // s
};

struct OutputSettings {
  std::string dir;  // output folder; empty = "out/<scene name>"
  bool obj = true;  // one OBJ per written frame
  int every = 1;    // write an OBJ every N frames (stats.csv gets every frame)
  // Animation caches besides the OBJ frames, from `formats`: "pc2", "mdd", "glb", "usda"
  // (cloth.pc2 ...), one sample per written frame.
  std::vector<std::string> caches;
};

// Pictures: `drape run` (its preview.png, and every frame with --render), `drape render` and
// the viewer. Colours are RGB in [0, 1].
struct RenderSettings {
  int width = 1280;                   // pixels
  int height = 720;                   // pixels
  std::optional<Vec3> eye;            // m, camera position; default: fitted to the scene
  std::optional<Vec3> target;         // m, the point looked at; default: the centre of the scene
  double fov = 35.0;                  // degrees, vertical field of view
  Vec3 front{0.78, 0.22, 0.20};       // cloth, front side (the side its normals face)
  Vec3 back{0.92, 0.78, 0.48};        // cloth, back side
  Vec3 background{0.62, 0.70, 0.80};  // sky at the horizon
  bool shadows = true;                // shadow of the cloth and colliders from the key light
  int samples = 4;                    // multisampling (antialiasing), 1 = off
};

struct Settings {
  std::string name = "scene";  // scene name (file stem or built-in name)
  std::string description;     // one line, shown by `drape scenes`
  std::string source;          // where it came from, for messages ("scenes/drape.toml")
  std::string base_dir;        // folder that relative paths resolve against ("" = built-in)
  // What the scene says, as 16 hex digits: FNV-1a 64 of its TOML after the overrides and of the
  // meshes it reads. A resumed run compares it, so that an edited scene file is noticed.
  std::string fingerprint;
  SimulationSettings simulation;
  ClothSettings cloth;
  MaterialSettings material;
  std::vector<ColliderSettings> colliders;
  CollisionSettings collision;
  std::vector<PinSettings> pins;
  std::vector<MotionSettings> motions;
  TearingSettings tearing;
  std::vector<CutSettings> cuts;
  OutputSettings output;
  RenderSettings render;
};

}  // namespace drape
