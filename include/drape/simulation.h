// The simulation: settings -> model -> state, and the step that advances the state.
#pragma once

#include <drape/frame_data.h>
#include <drape/kinematics.h>
#include <drape/model.h>
#include <drape/settings.h>
#include <drape/state.h>

#include <memory>
#include <string>
#include <vector>

namespace drape {

// The substeps that keep a grid scene's explicit stability margin when its grid becomes
// n x n: with stiffness per width, k stays and m shrinks with the spacing squared, so the
// stable dt ~ sqrt(m / k) shrinks like the spacing. (The scene's substeps for a mesh cloth.)
int substeps_for_grid(const Settings& scene, int n);

// What a run resolved from its settings, kept beside them: the choices the scene left to drape
// and what may change during the run. Simulation::settings() stays as the scene was read.
struct ResolvedSettings {
  int substeps = 1;               // steps per frame: the scene's, or the solver's choice for "auto"
  double dt = 0.0;                // s, the time step, 1 / (fps * substeps)
  Vec3 gravity{0.0, -9.81, 0.0};  // m/s^2: the scene's, until set_gravity
  int threads = 1;                // the most threads a step may use (simulation.threads or all)
  std::vector<CutSettings> cuts;  // the scene's [[cut]]s, in time order
};

class Solver;
struct StepContext;
namespace detail {
class Splitter;
class ProgressiveTearing;
class ColliderSet;
class SelfCollision;
class BinaryReader;
class ThreadChoice;
}  // namespace detail

class Simulation {
 public:
  // Builds the model and the initial state; throws Error(kInput) for a bad scene.
  explicit Simulation(Settings settings);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // One solver step of dt: kinematics, solve, collide, tear.
  void step();
  // `substeps` steps, then the blow-up check: throws Error(kBlowUp) naming the frame.
  void advance_frame();

  FrameStats stats() const;  // of the current state (step_ms of the last frame)
  // Total force (N) that pins and scripted particles exert on the rest of the cloth, from the
  // last step's force evaluation (made now if the solver kept none). At rest it balances the
  // weight.
  Vec3 pin_reaction() const;
  // The force on the cloth from each pin set, motion, collider (see Reactions), per particle
  // m dv/dt - f: the frame's mean acceleration less the forces at the end of the frame (those
  // pin_reaction uses), summed over the particles each holds or touches. Exact at rest.
  Reactions reactions() const;
  std::vector<std::string> reaction_names() const;  // the names reactions() returns, in order
  // Cuts the cloth along the mesh edges that follow the segment from -> to (points near the
  // cloth where it is now, or at rest if `at_rest`), splitting the mesh there; the viewer's
  // mouse cut and the scene's [[cut]] use it. Returns the edges cut (0 if none could be).
  std::size_t cut(const Vec3& from, const Vec3& to, bool at_rest = false);
  // Interaction (the viewer). A grab holds one particle and moves it towards `target`,
  // closing the distance with a time constant of kGrabTime at up to kGrabSpeed: a critically
  // damped, infinitely stiff spring to the cursor that carries the whole cloth without sagging
  // and is stable with every solver. Call again to move the target.
  static constexpr double kGrabTime = 0.05;  // s
  static constexpr double kGrabSpeed = 5.0;  // m/s
  void grab(std::int32_t particle, const Vec3& target);
  void release();
  std::int32_t grabbed() const { return kinematics_.grabbed; }
  // Holds a particle where it is, or frees it; the model and the solver are re-baked for it,
  // so that it acts as a pin from the scene does (clamped bending, XPBD's tethers).
  void set_pinned(std::int32_t particle, bool pinned);
  bool is_pinned(std::int32_t particle) const;
  // Moves the particles at `velocity` (m/s) for `duration` seconds from now, as a scripted
  // motion does (the report's corner moved in a chosen direction).
  void move(const std::vector<std::int32_t>& particles, const Vec3& velocity, double duration);
  // Gravity from the next step on (m/s^2), as if the scene had said it: the lab loads a
  // specimen slowly this way. Throws Error(kInput) for a non-finite vector.
  void set_gravity(const Vec3& gravity);
  // Takes the positions, velocities, pins and time of another simulation of the same cloth, so
  // that settings can change during a run. False (and nothing taken) when the cloths differ:
  // another particle or triangle count, as after a tear.
  bool continue_from(const Simulation& other);
  // The particle nearest to where the ray origin + s dir (s > 0) first hits the cloth's
  // triangles, or -1; `hit` receives the point.
  std::int32_t pick(const Vec3& origin, const Vec3& dir, Vec3* hit = nullptr) const;

  // Checkpoints, for runs that resume (drape run --resume). `identity` names the run (its
  // scene and overrides); a checkpoint is refused unless read with the same identity into a
  // simulation of the same settings. Writing is atomic (path.part, then renamed) and also drops
  // the caches a step keeps only for speed (self-collision candidates, collider clearances), so
  // that this run and one resumed from the checkpoint go on with the same bits. Reading replays
  // the cuts and tears on the model, then takes the state, clock, kinematics and what the
  // solver and tearing carry from step to step. Both throw Error: kIo for a file that cannot be
  // written or read, kInput for a corrupt, truncated or foreign checkpoint.
  void write_checkpoint(const std::string& path, const std::string& identity);
  void read_checkpoint(const std::string& path, const std::string& identity);

  // Every edge torn or cut so far, in order.
  const std::vector<TearEvent>& tears() const { return tears_; }
  // Particles inside any collider's surface (negative signed distance), kinematic ones excluded.
  std::size_t count_penetrations() const;

  const Settings& settings() const { return settings_; }  // as the scene was read
  const ResolvedSettings& resolved() const { return resolved_; }
  const Model& model() const { return model_; }
  const Kinematics& kinematics() const { return kinematics_; }
  const State& state() const { return state_; }
  State& mutable_state() { return state_; }
  int frame() const { return frame_; }
  double dt() const { return resolved_.dt; }  // s, the run's time step

 private:
  // The stages of a step, in order (step() is their table of contents).
  void stage_scripted_cuts(double t0, double dt);
  void stage_kinematics(double t0, double dt);
  void stage_grab(double dt);
  void stage_solve(double t0, double dt);
  void stage_collide();
  void stage_clock(double dt);
  void stage_tear();

  void init_velocities();
  void init_tearing();
  void init_holders();
  void check_blow_up() const;
  FrameStats compute_stats(bool intersections) const;
  void apply_cuts(const std::vector<std::int32_t>& slots, const std::vector<double>& loads);
  // The one re-bake entry point, after a tear or a cut split the mesh (`topology`) or the held
  // particles changed from `held_before`: the model's clamped bending, the step context's
  // tables, the solver's (colours, tethers) and, for a new topology, self-collision's.
  void rebake(const std::vector<std::int32_t>& held_before, bool topology);
  void forget_caches();  // see write_checkpoint
  void replay_cuts(detail::BinaryReader& in);
  std::size_t baked_particles_ = 0;  // particles before any tear

  // One call of apply_cuts that changed the mesh, kept so a checkpoint can replay it.
  struct CutBatch {
    std::vector<std::int32_t> slots;
    std::vector<double> loads;
    double time = 0.0;
    int frame = 0;
  };
  std::vector<CutBatch> cut_log_;

  Settings settings_;
  Kinematics kinematics_;  // pins, motions and the grab: run-time, filled by build_model
  Model model_;
  ResolvedSettings resolved_;
  State state_;
  std::unique_ptr<Solver> solver_;
  std::unique_ptr<StepContext> context_;
  std::unique_ptr<detail::ThreadChoice> thread_choice_;  // picks each step's thread count
  std::unique_ptr<detail::ColliderSet> colliders_;
  std::unique_ptr<detail::SelfCollision> self_;         // cloth against itself ([collision] self)
  std::vector<double> start_x_, start_y_, start_z_;     // positions at the start of the step
  std::vector<double> frame_vx_, frame_vy_, frame_vz_;  // velocities at the start of the frame
  double frame_seconds_ = 0.0;                          // the last frame's length
  // Per particle, the pin set (0 ..) or motion (pins + 0 ..) it belongs to in the scene, or -1.
  std::vector<std::int32_t> holder_;
  std::vector<std::uint8_t> driven_;  // per particle, scratch: moved by a motion this step
  std::unique_ptr<detail::Splitter> splitter_;  // mesh cutting (progressive tearing, cuts)
  std::unique_ptr<detail::ProgressiveTearing> progressive_;
  std::vector<TearEvent> tears_;
  std::size_t next_cut_ = 0;  // scripted cuts done (of resolved_.cuts)
  std::vector<std::int32_t> tear_slots_;
  std::vector<double> tear_loads_;
  double energy_limit_ = 0.0;  // J: kinetic energy above this is a blow-up
  double last_frame_ms_ = 0.0;
  int frame_ = 0;
  std::int64_t steps_ = 0;  // steps taken; time = steps * dt
};

}  // namespace drape
