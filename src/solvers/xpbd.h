#pragma once
#include "solvers/solver.h"
#include "solvers/xpbd_kernel.h"

#include <cstdint>
#include <vector>

namespace drape {

// XPBD with graph-coloured distance constraints, tethers and contact constraints; see xpbd.cpp.
// `Real` is the precision of the constraint sweeps (float by default, double on request).
template <class Real>
class Xpbd final : public Solver {
 public:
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

  // Springs in colour order, padded to whole SIMD batches (xpbd_kernel.h), each colour sorted by
  // particle so that a sweep streams through memory; and the slot of each spring.
  detail::DistanceTable<Real> springs_;
  std::vector<std::int32_t> spring_slot_;
  detail::Colouring hinges_, angles_;
  std::vector<double> angle_lambda_;   // per angle spring, 3 components, N*m*s^2
  std::vector<double> hinge_lambda_;   // per hinge, N*m*s^2
  std::vector<double> hinge_alpha_;    // per hinge, 1/(k h^2) in 1/(N*m*s^2); -1 = inactive
  double compliance_dt_ = -1.0;        // the dt alpha~ was computed for
  std::size_t compliance_broken_ = 0;  // broken springs when alpha~ was computed
  // Tethers: particle tether_particle_[g] stays within tether_length_[k] of tether_anchor_[k]
  // for k in tether_begin_[g] .. tether_begin_[g+1].
  std::vector<std::int32_t> tether_begin_, tether_particle_, tether_anchor_;
  std::vector<Real> tether_length_;   // m
  std::vector<double> px_, py_, pz_;  // m, positions at the start of the step
  // The step works on Real copies of the predicted positions, relative to `origin_` (the
  // first particle's position at the start of the step), and adds their change to the double
  // state (see xpbd_kernel.h for why float is safe).
  detail::Particles<Real> fp_;
  Vec3 origin_ = Vec3::Zero();
  Vec3 packed(std::int32_t i) const {
    const Real* q = fp_.at(std::size_t(i));
    return Vec3(double(q[0]), double(q[1]), double(q[2]));
  }
  void add(std::int32_t i, double step, const Vec3& g) {
    Real* q = fp_.at(std::size_t(i));
    q[0] += Real(step * g.x()), q[1] += Real(step * g.y()), q[2] += Real(step * g.z());
  }
  Real inverse_mass(std::int32_t i) const { return fp_.at(std::size_t(i))[3]; }
};

}  // namespace drape
