// drape.Simulation: a scene stepped from Python.
//
// Arrays. The library keeps the state as structure of arrays (x, y, z separate vectors), and no
// N x 3 NumPy view onto three separate allocations exists. So the binding keeps packed N x 3
// mirrors (positions, velocities) that it refreshes after every step, run and edit: one copy of
// 48 N bytes per call, not per read; `positions` returns the same array every time, and it
// follows the simulation (read it once, it shows the state after later steps). A direct view of
// the vectors was rejected: a tear or a cut grows them, which would leave a view dangling.
//
// Threads. run() steps without the GIL, so another Python thread can call in meanwhile. A tear
// grows the state's vectors in the middle of a frame, so everything that reads the state (stats,
// pin_reaction, pick, the arrays, ...) takes the same mutex that each frame's step holds; a
// reader that finds it taken waits for the frame without the GIL. The lock is per frame, not per
// run, so a reader sees the state between two frames. A second thread that steps or edits while
// a run goes on is refused instead (`busy_`): its changes would land at an arbitrary frame.
// `positions` is read-only (writing it would not move the cloth, and teleporting particles would
// break the step's caches); `velocities` is writable, and what is written there is the state's
// at the next step. rest_positions and triangles are read-only mirrors of the model, refreshed
// when the topology changes (a tear or a cut); after such a change the arrays are new objects.
#include "sim_binding.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <drape/drape.h>

#include <fmt/format.h>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>

namespace py = pybind11;

namespace drape::python {

namespace {

py::array read_only_view(const py::array& owner) {
  py::array view = owner.attr("view")();
  view.attr("setflags")(py::arg("write") = false);
  return view;
}

// Holds `state` for a reader or an edit that has the GIL: if a frame is being stepped, waits for
// it without the GIL (the stepping thread takes the GIL back between frames).
class StateLock {
 public:
  explicit StateLock(std::mutex& state) : lock_(state, std::try_to_lock) {
    if (lock_.owns_lock()) return;
    py::gil_scoped_release release;
    lock_.lock();
  }

 private:
  std::unique_lock<std::mutex> lock_;
};

// What a callback returned: None or True goes on, False stops; anything else is refused (a
// NumPy bool, from a comparison of the arrays, counts as a bool).
bool keep_going(const py::object& more) {
  if (more.is_none()) return true;
  if (PyBool_Check(more.ptr())) return more.ptr() == Py_True;
  const py::handle type = py::type::handle_of(more);
  if (py::str(type.attr("__module__")).cast<std::string>() == "numpy" &&
      py::str(type.attr("__name__")).cast<std::string>().starts_with("bool"))
    return py::bool_(more);
  throw py::type_error(
      "run: the callback must return True, False or None (False stops the run), "
      "not " +
      py::repr(more).cast<std::string>() + " (" +
      py::str(type.attr("__name__")).cast<std::string>() + ")");
}

// The wrapper: the simulation and its mirrors. `busy_` refuses a second thread that steps or
// edits the same simulation (the GIL is released while it steps); `state_` is held while the
// state changes or is read (see "Threads" above).
class PySimulation {
 public:
  PySimulation(const std::string& scene, const std::vector<std::string>& sets, bool is_text,
               const std::string& base_dir) {
    const std::vector<Override> overrides = overrides_from(sets);
    Settings settings = is_text ? load_scene_text(scene, "<dict>", "dict", base_dir, overrides)
                                : load_scene(scene, overrides);
    sim_ = std::make_unique<Simulation>(std::move(settings));
    refresh();
  }

  void frames(int count, const py::object& callback) {
    if (count < 0) throw py::value_error("run: frames must be 0 or more");
    Guard guard(busy_);
    // The mirrors are fresh here and after a callback, the only times Python can write them.
    write_back_velocities();
    try {
      for (int f = 0; f < count; ++f) {
        {
          py::gil_scoped_release release;
          std::lock_guard<std::mutex> lock(state_);
          sim_->advance_frame();
        }
        // Ctrl-C: Python's handler only sets a flag; without a callback nothing would look at it.
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (callback.is_none()) continue;
        locked_refresh();
        const py::object more = callback(py::cast(this, py::return_value_policy::reference));
        {
          StateLock lock(state_);
          write_back_velocities();
        }
        if (!keep_going(more)) break;
      }
    } catch (...) {
      locked_refresh();
      throw;
    }
    locked_refresh();
  }

  py::dict stats() {
    FrameStats s;
    {
      StateLock lock(state_);
      s = sim_->stats();
    }
    py::dict d;
    d["frame"] = s.frame, d["time"] = s.time, d["kinetic"] = s.kinetic;
    d["potential"] = s.potential, d["elastic"] = s.elastic, d["total"] = s.total;
    d["max_strain"] = s.max_strain, d["broken_springs"] = s.broken_springs;
    d["pieces"] = s.pieces, d["collider_penetrations"] = s.collider_penetrations;
    d["self_intersections"] = s.self_intersections, d["cg_iterations"] = s.solver_iterations;
    d["cg_residual"] = s.solver_residual, d["step_ms"] = s.step_ms;
    return d;
  }

  // An edit: the library call, then the mirrors (a cut can grow the cloth).
  template <typename F>
  auto edit(F&& f) {
    Guard guard(busy_);
    StateLock lock(state_);
    write_back_velocities();
    auto result = f(*sim_);
    refresh();
    return result;
  }

  // A read of the state: f(sim) under the state's lock. f returns a C++ value (the Python object
  // is made after the lock is let go).
  template <typename F>
  auto read(F&& f) {
    StateLock lock(state_);
    return f(static_cast<const Simulation&>(*sim_));
  }

  py::array positions() {
    return read([this](const Simulation&) { return positions_view_; });
  }
  py::array velocities() {
    return read([this](const Simulation&) { return velocities_; });
  }
  py::array rest_positions() {
    return read([this](const Simulation&) { return rest_view_; });
  }
  py::array triangles() {
    return read([this](const Simulation&) { return triangles_view_; });
  }

 private:
  // Held while stepping or editing; a callback's edits (the same thread) get in again.
  struct Guard {
    explicit Guard(std::recursive_mutex& busy) : busy_(busy) {
      if (!busy_.try_lock())
        throw std::runtime_error("this simulation is stepping in another thread");
    }
    ~Guard() { busy_.unlock(); }
    std::recursive_mutex& busy_;
  };

  static void pack(double* out, const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& z) {
    for (std::size_t i = 0; i < x.size(); ++i)
      out[3 * i] = x[i], out[3 * i + 1] = y[i], out[3 * i + 2] = z[i];
  }

  void refresh() {
    const State& s = sim_->state();
    const Model& m = sim_->model();
    const std::size_t n = s.x.size(), t = m.triangles.size() / 3;
    const bool topology = n != count_ || sim_->tears().size() != tears_seen_ || t != tri_count_;
    if (n != count_) {
      positions_ = py::array_t<double>({py::ssize_t(n), py::ssize_t(3)});
      velocities_ = py::array_t<double>({py::ssize_t(n), py::ssize_t(3)});
      positions_view_ = read_only_view(positions_);
      count_ = n;
    }
    pack(static_cast<double*>(positions_.mutable_data()), s.x, s.y, s.z);
    pack(static_cast<double*>(velocities_.mutable_data()), s.vx, s.vy, s.vz);
    if (!topology) return;
    py::array_t<double> rest({py::ssize_t(n), py::ssize_t(3)});
    pack(rest.mutable_data(), m.rest_x, m.rest_y, m.rest_z);
    rest_view_ = read_only_view(rest);
    py::array_t<std::int32_t> tri({py::ssize_t(t), py::ssize_t(3)});
    if (t > 0) std::memcpy(tri.mutable_data(), m.triangles.data(), 3 * t * sizeof(std::int32_t));
    triangles_view_ = read_only_view(tri);
    tears_seen_ = sim_->tears().size();
    tri_count_ = t;
  }

  void locked_refresh() {
    StateLock lock(state_);
    refresh();
  }

  void write_back_velocities() {
    State& s = sim_->mutable_state();
    if (s.vx.size() != count_) return;
    const double* v = velocities_.data();
    for (std::size_t i = 0; i < count_; ++i)
      s.vx[i] = v[3 * i], s.vy[i] = v[3 * i + 1], s.vz[i] = v[3 * i + 2];
  }

  std::unique_ptr<Simulation> sim_;
  py::array_t<double> positions_, velocities_;             // N x 3, m and m/s, packed; owned here
  py::array positions_view_, rest_view_, triangles_view_;  // read-only views handed out
  std::size_t count_ = ~std::size_t(0), tri_count_ = 0, tears_seen_ = 0;
  std::recursive_mutex busy_;
  std::mutex state_;  // held by a frame's step, a read and an edit
};

// A point or a direction from Python, refused unless all three coordinates are finite.
Vec3 finite_vec3(const char* where, const char* what, const std::array<double, 3>& a) {
  if (!std::isfinite(a[0]) || !std::isfinite(a[1]) || !std::isfinite(a[2]))
    throw py::value_error(fmt::format("{}: {} must be three finite numbers, not ({}, {}, {})",
                                      where, what, a[0], a[1], a[2]));
  return Vec3(a[0], a[1], a[2]);
}

// A particle index, refused with an IndexError unless the cloth has it.
void check_particle(const char* where, const Simulation& sim, std::int32_t p) {
  const std::size_t n = sim.model().particle_count;
  if (p < 0 || std::size_t(p) >= n)
    throw py::index_error(
        fmt::format("{}: particle {} is out of range: the cloth has {} "
                    "particles, 0 to {}",
                    where, p, n, std::int64_t(n) - 1));
}

void check_particles(const char* where, const Simulation& sim,
                     const std::vector<std::int32_t>& particles) {
  for (std::int32_t p : particles) check_particle(where, sim, p);
}

void set_pinned(PySimulation& s, const char* where, const std::vector<std::int32_t>& particles,
                bool pinned) {
  s.edit([&](Simulation& sim) {
    check_particles(where, sim, particles);  // all of them before any is changed
    for (std::int32_t p : particles) sim.set_pinned(p, pinned);
    return 0;
  });
}

void bind_edits(py::class_<PySimulation>& c) {
  c.def(
       "pin",
       [](PySimulation& s, const std::vector<std::int32_t>& particles) {
         set_pinned(s, "pin", particles, true);
       },
       py::arg("particles"), "holds the particles where they are (as the viewer's x key)")
      .def(
          "unpin",
          [](PySimulation& s, const std::vector<std::int32_t>& particles) {
            set_pinned(s, "unpin", particles, false);
          },
          py::arg("particles"), "frees held particles")
      .def("is_pinned",
           [](PySimulation& s, std::int32_t p) {
             return s.read([p](const Simulation& sim) {
               check_particle("is_pinned", sim, p);
               return sim.is_pinned(p);
             });
           })
      .def(
          "move",
          [](PySimulation& s, const std::vector<std::int32_t>& particles,
             const std::array<double, 3>& velocity, double duration) {
            const Vec3 v = finite_vec3("move", "velocity", velocity);
            if (!(std::isfinite(duration) && duration >= 0.0))
              throw py::value_error(
                  fmt::format("move: duration must be a finite number of seconds, 0 or more, "
                              "not {}",
                              duration));
            s.edit([&](Simulation& sim) {
              check_particles("move", sim, particles);
              sim.move(particles, v, duration);
              return 0;
            });
          },
          py::arg("particles"), py::arg("velocity"), py::arg("duration"),
          "moves the particles at velocity (m/s) for duration (s) from now")
      .def(
          "cut",
          [](PySimulation& s, const std::array<double, 3>& from, const std::array<double, 3>& to,
             bool at_rest) {
            const Vec3 a = finite_vec3("cut", "start", from), b = finite_vec3("cut", "end", to);
            return s.edit([&](Simulation& sim) { return sim.cut(a, b, at_rest); });
          },
          py::arg("start"), py::arg("end"), py::arg("at_rest") = false,
          "cuts along the segment (m); returns the edges cut")
      .def(
          "grab",
          [](PySimulation& s, std::int32_t particle, const std::array<double, 3>& target) {
            const Vec3 t = finite_vec3("grab", "target", target);
            s.edit([&](Simulation& sim) {
              check_particle("grab", sim, particle);
              sim.grab(particle, t);
              return 0;
            });
          },
          py::arg("particle"), py::arg("target"),
          "pulls the particle towards target (m), as the viewer's mouse drag")
      .def("release", [](PySimulation& s) {
        s.edit([](Simulation& sim) {
          sim.release();
          return 0;
        });
      });
}

std::array<double, 3> arr(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<PySimulation> c(m, "Simulation");
  c.def(py::init<const std::string&, const std::vector<std::string>&, bool, const std::string&>(),
        py::arg("scene"), py::arg("sets"), py::arg("is_text"), py::arg("base_dir"))
      .def(
          "step", [](PySimulation& s) { s.frames(1, py::none()); },
          "one frame: the scene's substeps, then the blow-up check")
      .def("run", &PySimulation::frames, py::arg("frames"), py::arg("callback") = py::none(),
           "frames frames; callback(sim) after each, returning True or None to go on and False "
           "to stop; Ctrl-C raises KeyboardInterrupt between frames")
      .def("stats", &PySimulation::stats, "the current frame's stats.csv row, as a dict")
      .def_property_readonly(
          "time",
          [](PySimulation& s) {
            return s.read([](const Simulation& sim) { return sim.state().time; });
          })
      .def_property_readonly(
          "frame",
          [](PySimulation& s) { return s.read([](const Simulation& sim) { return sim.frame(); }); })
      .def_property_readonly(
          "dt",
          [](PySimulation& s) { return s.read([](const Simulation& sim) { return sim.dt(); }); })
      .def_property_readonly(
          "name",
          [](PySimulation& s) {
            return s.read([](const Simulation& sim) { return sim.settings().name; });
          })
      .def_property_readonly("grabbed",
                             [](PySimulation& s) {
                               return s.read([](const Simulation& sim) { return sim.grabbed(); });
                             })
      .def_property_readonly("positions", &PySimulation::positions)
      .def_property_readonly("velocities", &PySimulation::velocities)
      .def_property_readonly("rest_positions", &PySimulation::rest_positions)
      .def_property_readonly("triangles", &PySimulation::triangles)
      .def("pin_reaction",
           [](PySimulation& s) {
             return s.read([](const Simulation& sim) { return arr(sim.pin_reaction()); });
           })
      .def(
          "pick",
          [](PySimulation& s, const std::array<double, 3>& origin,
             const std::array<double, 3>& direction) {
            const Vec3 o = finite_vec3("pick", "origin", origin);
            const Vec3 d = finite_vec3("pick", "direction", direction);
            return s.read([&](const Simulation& sim) { return sim.pick(o, d); });
          },
          py::arg("origin"), py::arg("direction"),
          "the particle nearest where the ray first meets the cloth, or -1");
  bind_edits(c);
}

}  // namespace drape::python
