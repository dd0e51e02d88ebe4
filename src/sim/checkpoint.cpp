// Checkpoints: everything a run carries from one step to the next, in one versioned binary
// file with a checksum, so that a killed run resumes with the same bits as one never stopped.
//
// Layout: "DRAPECKP", format version (u32), payload size (u64), payload, FNV-1a 64 of the
// payload. The payload starts with the run's identity and the model's baked sizes, so that a
// checkpoint of another scene is refused before anything is taken. The mesh is not stored:
// the cuts and tears that split it are, and reading replays them on the freshly baked model
// (the split depends only on the model and the slots cut), which keeps the file small.
#include <drape/error.h>
#include <drape/simulation.h>

#include "collision/collider.h"
#include "collision/self.h"
#include "io/binary.h"
#include "solvers/solver.h"
#include "tearing/progressive.h"
#include "tearing/split.h"

#include <fmt/format.h>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

namespace drape {

namespace {

constexpr char kMagic[8] = {'D', 'R', 'A', 'P', 'E', 'C', 'K', 'P'};
constexpr std::uint32_t kVersion = 1;

std::uint64_t fnv1a(const std::vector<std::uint8_t>& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::uint8_t b : bytes) h = (h ^ b) * 1099511628211ull;
  return h;
}

void put_state(detail::BinaryWriter& out, const State& s) {
  for (const auto* v :
       {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.inv_mass, &s.stiffness, &s.damping})
    out.put(*v);
  out.put(s.broken);
  out.put(std::uint64_t(s.broken_count));
  out.put(s.time);
}

void get_state(detail::BinaryReader& in, State& s, std::size_t particles, std::size_t springs) {
  for (auto* v : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.inv_mass})
    in.get(*v, particles, "a particle array");
  for (auto* v : {&s.stiffness, &s.damping}) in.get(*v, springs, "a spring array");
  in.get(s.broken, springs, "the broken springs");
  s.broken_count = std::size_t(in.get<std::uint64_t>());
  in.get(s.time);
}

void put_kinematics(detail::BinaryWriter& out, const Kinematics& k) {
  out.put(k.pinned);
  out.put(std::uint64_t(k.motions.size()));
  for (const Motion& m : k.motions) {
    out.put(m.particles);
    out.put(m.velocity), out.put(m.start), out.put(m.end);
    out.put(m.angular_velocity), out.put(m.pivot);
  }
  out.put(k.grabbed);
  out.put(k.grab_target);
}

void get_kinematics(detail::BinaryReader& in, Kinematics& k, std::size_t particles) {
  const auto check = [&](const std::vector<std::int32_t>& ps) {
    for (std::int32_t p : ps)
      if (p < 0 || std::size_t(p) >= particles) in.fail("a kinematic particle is out of range");
  };
  in.get(k.pinned);
  check(k.pinned);
  const auto motions = in.get<std::uint64_t>();
  if (motions > (1u << 20)) in.fail("too many motions");
  k.motions.resize(std::size_t(motions));
  for (Motion& m : k.motions) {
    in.get(m.particles);
    check(m.particles);
    in.get(m.velocity), in.get(m.start), in.get(m.end);
    in.get(m.angular_velocity), in.get(m.pivot);
  }
  in.get(k.grabbed);
  in.get(k.grab_target);
  if (k.grabbed >= 0 && std::size_t(k.grabbed) >= particles) in.fail("the grab is out of range");
}

void put_tears(detail::BinaryWriter& out, const std::vector<TearEvent>& tears) {
  out.put(std::uint64_t(tears.size()));
  for (const TearEvent& t : tears) {
    out.put(t.time), out.put(t.frame), out.put(t.a), out.put(t.b), out.put(t.position);
    out.put(t.load), out.put(t.force), out.put(t.piece_a), out.put(t.piece_b);
  }
}

void get_tears(detail::BinaryReader& in, std::vector<TearEvent>& tears) {
  const auto n = in.get<std::uint64_t>();
  if (n > (1u << 28)) in.fail("too many tears");
  tears.resize(std::size_t(n));
  for (TearEvent& t : tears) {
    in.get(t.time), in.get(t.frame), in.get(t.a), in.get(t.b), in.get(t.position);
    in.get(t.load), in.get(t.force), in.get(t.piece_a), in.get(t.piece_b);
  }
}

// The last force evaluation: velocity Verlet starts a step from it, tearing and the pin
// reaction read it.
void put_forces(detail::BinaryWriter& out, const StepContext& c) {
  for (const auto* v :
       {&c.fx, &c.fy, &c.fz, &c.spring_fx, &c.spring_fy, &c.spring_fz, &c.spring_length,
        &c.spring_tension, &c.hinge_forces.fx, &c.hinge_forces.fy, &c.hinge_forces.fz,
        &c.angle_forces.fx, &c.angle_forces.fy, &c.angle_forces.fz})
    out.put(*v);
  out.put(std::uint8_t(c.have_forces));
}

void get_forces(detail::BinaryReader& in, StepContext& c) {
  for (auto* v : {&c.fx, &c.fy, &c.fz, &c.spring_fx, &c.spring_fy, &c.spring_fz, &c.spring_length,
                  &c.spring_tension, &c.hinge_forces.fx, &c.hinge_forces.fy, &c.hinge_forces.fz,
                  &c.angle_forces.fx, &c.angle_forces.fy, &c.angle_forces.fz})
    in.get(*v, v->size(), "a force array");
  c.have_forces = in.get<std::uint8_t>() != 0;
}

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kIo, fmt::format("{}: cannot read the checkpoint", path));
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

void Simulation::forget_caches() {
  if (self_) self_ = std::make_unique<detail::SelfCollision>(model_, settings_.collision);
  colliders_->forget_clearances();
}

void Simulation::write_checkpoint(const std::string& path, const std::string& identity) {
  detail::BinaryWriter out;
  out.put(identity);
  out.put(std::uint64_t(baked_particles_));
  out.put(std::uint64_t(cut_log_.size()));
  for (const CutBatch& b : cut_log_) {
    out.put(b.slots), out.put(b.loads), out.put(b.time), out.put(b.frame);
  }
  out.put(frame_), out.put(steps_), out.put(std::uint64_t(next_cut_));
  put_state(out, state_);
  put_kinematics(out, kinematics_);
  out.put(driven_);
  put_tears(out, tears_);
  put_forces(out, *context_);
  solver_->save(out);
  if (progressive_) progressive_->save(out);

  const std::vector<std::uint8_t>& payload = out.bytes();
  const std::string part = path + ".part";
  std::FILE* f = std::fopen(part.c_str(), "wb");
  bool ok = f != nullptr;
  if (ok) {
    const std::uint64_t size = payload.size(), sum = fnv1a(payload);
    ok = std::fwrite(kMagic, 1, 8, f) == 8 && std::fwrite(&kVersion, 4, 1, f) == 1 &&
         std::fwrite(&size, 8, 1, f) == 1 &&
         std::fwrite(payload.data(), 1, payload.size(), f) == payload.size() &&
         std::fwrite(&sum, 8, 1, f) == 1;
    ok = std::fclose(f) == 0 && ok;
  }
  std::error_code ec;
  if (ok) std::filesystem::rename(part, path, ec);
  if (!ok || ec) {
    std::filesystem::remove(part, ec);
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot write the checkpoint", path));
  }
  forget_caches();
}

void Simulation::read_checkpoint(const std::string& path, const std::string& identity) {
  const std::vector<std::uint8_t> file = read_file(path);
  constexpr std::size_t kHead = 8 + 4 + 8, kTail = 8;
  const auto fail = [&](const std::string& what) {
    throw Error(ErrorKind::kInput, fmt::format("{}: not a valid checkpoint: {}", path, what));
  };
  if (file.size() < kHead + kTail || !std::equal(kMagic, kMagic + 8, file.begin()))
    fail("it is not a drape checkpoint");
  std::uint32_t version = 0;
  std::uint64_t size = 0, sum = 0;
  std::memcpy(&version, file.data() + 8, 4);
  std::memcpy(&size, file.data() + 12, 8);
  if (version != kVersion)
    fail(fmt::format("format version {}, this drape reads version {}", version, kVersion));
  if (size != file.size() - kHead - kTail) fail("its size does not match (truncated?)");
  const std::vector<std::uint8_t> payload(file.begin() + kHead, file.end() - kTail);
  std::memcpy(&sum, file.data() + file.size() - kTail, 8);
  if (sum != fnv1a(payload)) fail("the checksum does not match (the file is corrupt)");

  detail::BinaryReader in(payload.data(), payload.size(), path);
  std::string written_for;
  in.get(written_for);
  if (written_for != identity)
    fail(fmt::format("it was written for another run ({}), not this one ({})", written_for,
                     identity));
  if (in.get<std::uint64_t>() != baked_particles_)
    fail("it was written for a cloth of another size");
  replay_cuts(in);
  in.get(frame_), in.get(steps_);
  // A frame is `substeps` steps; steps taken one by one (step()) come on top of whole frames.
  if (frame_ < 0 || frame_ >= std::numeric_limits<int>::max() ||
      steps_ < std::int64_t(frame_) * resolved_.substeps)
    fail(fmt::format("its frame and step counts ({}, {}) are not those of a run of this scene",
                     frame_, steps_));
  next_cut_ = std::size_t(in.get<std::uint64_t>());
  if (next_cut_ > resolved_.cuts.size()) fail("it has done more cuts than the scene has");
  get_state(in, state_, model_.particle_count, model_.springs.size());
  get_kinematics(in, kinematics_, model_.particle_count);
  in.get(driven_, model_.particle_count, "the driven particles");
  get_tears(in, tears_);
  get_forces(in, *context_);
  solver_->load(in);
  if (progressive_) progressive_->load(in);
  if (!in.done()) fail("it holds more than this scene's run does");
  forget_caches();
}

// The cuts and tears of the checkpointed run, replayed in order on the freshly baked model.
void Simulation::replay_cuts(detail::BinaryReader& in) {
  const auto batches = in.get<std::uint64_t>();
  if (batches > 0 && !splitter_) in.fail("it has tears but this scene does not tear");
  if (batches > (1u << 24)) in.fail("too many cuts");
  for (std::uint64_t k = 0; k < batches; ++k) {
    CutBatch b;
    in.get(b.slots), in.get(b.loads), in.get(b.time), in.get(b.frame);
    for (std::int32_t slot : b.slots)
      if (slot < 0 || std::size_t(slot) >= model_.triangles.size())
        in.fail("a cut is out of range");
    if (!b.loads.empty() && b.loads.size() != b.slots.size()) in.fail("a cut's loads do not match");
    if (splitter_->cut(model_, state_, kinematics_, b.slots, b.loads, b.time, b.frame, tears_))
      rebake(kinematics_.pinned, true);
    cut_log_.push_back(std::move(b));
  }
}

}  // namespace drape
