#pragma once
#include "solvers/solver.h"

#include <cstdint>
#include <vector>

namespace drape {

// XPBD with graph-coloured distance constraints, tethers and contact constraints; see xpbd.cpp.
class Xpbd final : public Solver {
 public:
  // Items grouped by colour: colour c is positions offset[c] .. offset[c+1] of `order` (the
  // item at each position); no two in a colour share a particle, except in the overflow colour
  // `serial` (-1 if none).
  struct Colouring {
    std::vector<std::int32_t> order, offset;
    int serial = -1;
  };

  explicit Xpbd(const SolverOptions& options)
      : iterations_(options.iterations), tethers_(options.tethers) {}
  void prepare(const Model& model, const Kinematics& kinematics, StepContext& ctx) override;
  void advance(const Model& model, State& state, StepContext& ctx) override;
  void evaluate_forces(const Model& model, const State& state, StepContext& ctx) override;

 private:
  // The passes of a step; each is a work-shared loop, called from inside the step's one
  // parallel region (or serially when the step runs on one thread).
  void predict(const Model& m, State& s, const StepContext& ctx);
  void solve_springs();
  void solve_tethers(const State& s);
  void solve_hinge(const Model& m, std::int32_t h);
  void solve_angle(const Model& m, std::int32_t k, double h);
  void solve_contacts(const StepContext& ctx);
  void update_velocities(State& s, double h);
  void damp_springs(double h);
  void store_velocities(State& s);
  void refresh_compliance(const Model& m, const State& s, double h);
  void build_tethers(const Model& m, const Kinematics& kinematics, const StepContext& ctx);

  int iterations_ = 1;    // constraint sweeps per step
  bool tethers_ = false;  // long-range attachments to the kinematic particles

  // Springs in colour order (slot k of the arrays below), each colour sorted by particle so
  // that a sweep streams through memory: ends, rest length, alpha~ = 1/(k h^2) (-1 = inactive),
  // damping, the step's multiplier; and the slot of each spring.
  Colouring springs_;
  std::vector<std::int32_t> slot_a_, slot_b_, spring_slot_;  // springs_.order: slot -> spring
  std::vector<double> slot_rest_, slot_alpha_, slot_damping_,
      slot_lambda_;  // m, m/N/s^2, N*s/m, N*s^2
  Colouring hinges_, angles_;
  std::vector<double> angle_lambda_;   // per angle spring, 3 components, N*m*s^2
  std::vector<double> hinge_lambda_;   // per hinge, N*m*s^2
  std::vector<double> hinge_alpha_;    // per hinge, 1/(k h^2) in 1/(N*m*s^2); -1 = inactive
  double compliance_dt_ = -1.0;        // the dt alpha~ was computed for
  std::size_t compliance_broken_ = 0;  // broken springs when alpha~ was computed
  // Tethers: particle tether_particle_[g] stays within tether_length_[k] of tether_anchor_[k]
  // for k in tether_begin_[g] .. tether_begin_[g+1].
  std::vector<std::int32_t> tether_begin_, tether_particle_, tether_anchor_;
  std::vector<double> tether_length_;  // m
  std::vector<double> px_, py_, pz_;   // m, positions at the start of the step
  // The step works on packed particles, 4 doubles each (x, y, z, inverse mass; vx, vy, vz, 0):
  // a constraint's gathers then touch one cache line per particle. The state stays
  // structure-of-arrays; predict packs it and the velocity passes unpack it.
  std::vector<double> pos_, vel_;
  Vec3 packed(std::int32_t i) const {
    const double* q = &pos_[4 * std::size_t(i)];
    return Vec3(q[0], q[1], q[2]);
  }
};

}  // namespace drape
