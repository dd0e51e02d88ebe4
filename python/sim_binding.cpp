// drape.Simulation: a scene stepped from Python.
//
// Arrays. The library keeps the state as structure of arrays (x, y, z separate vectors), and no
// N x 3 NumPy view onto three separate allocations exists. So the binding keeps packed N x 3
// mirrors (positions, velocities) that it refreshes after every step, run and edit: one copy of
// 48 N bytes per call, not per read; `positions` returns the same array every time, and it
// follows the simulation (read it once, it shows the state after later steps). A direct view of
// the vectors was rejected: a tear or a cut grows them, which would leave a view dangling.
// `positions` is read-only (writing it would not move the cloth, and teleporting particles would
// break the step's caches); `velocities` is writable, and what is written there is the state's
// at the next step. rest_positions and triangles are read-only mirrors of the model, refreshed
// when the topology changes (a tear or a cut); after such a change the arrays are new objects.
#include "sim_binding.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <drape/drape.h>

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

// The wrapper: the simulation and its mirrors. `busy_` refuses a second thread on the same
// simulation (the GIL is released while it steps).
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
          sim_->advance_frame();
        }
        if (callback.is_none()) continue;
        refresh();
        py::object more = callback(py::cast(this, py::return_value_policy::reference));
        write_back_velocities();
        if (!more.is_none() && !py::cast<bool>(more)) break;
      }
    } catch (...) {
      refresh();
      throw;
    }
    refresh();
  }

  py::dict stats() const {
    const FrameStats s = sim_->stats();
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
    write_back_velocities();
    auto result = f(*sim_);
    refresh();
    return result;
  }

  Simulation& sim() { return *sim_; }
  const py::array& positions() const { return positions_view_; }
  const py::array& velocities() const { return velocities_; }
  const py::array& rest_positions() const { return rest_view_; }
  const py::array& triangles() const { return triangles_view_; }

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
};

Vec3 vec3(const std::array<double, 3>& a) {
  return Vec3(a[0], a[1], a[2]);
}

void bind_edits(py::class_<PySimulation>& c) {
  c.def(
       "pin",
       [](PySimulation& s, const std::vector<std::int32_t>& particles) {
         s.edit([&](Simulation& sim) {
           for (std::int32_t p : particles) sim.set_pinned(p, true);
           return 0;
         });
       },
       py::arg("particles"), "holds the particles where they are (as the viewer's x key)")
      .def(
          "unpin",
          [](PySimulation& s, const std::vector<std::int32_t>& particles) {
            s.edit([&](Simulation& sim) {
              for (std::int32_t p : particles) sim.set_pinned(p, false);
              return 0;
            });
          },
          py::arg("particles"), "frees held particles")
      .def("is_pinned", [](PySimulation& s, std::int32_t p) { return s.sim().is_pinned(p); })
      .def(
          "move",
          [](PySimulation& s, const std::vector<std::int32_t>& particles,
             const std::array<double, 3>& velocity, double duration) {
            s.edit([&](Simulation& sim) {
              sim.move(particles, vec3(velocity), duration);
              return 0;
            });
          },
          py::arg("particles"), py::arg("velocity"), py::arg("duration"),
          "moves the particles at velocity (m/s) for duration (s) from now")
      .def(
          "cut",
          [](PySimulation& s, const std::array<double, 3>& from, const std::array<double, 3>& to,
             bool at_rest) {
            return s.edit([&](Simulation& sim) { return sim.cut(vec3(from), vec3(to), at_rest); });
          },
          py::arg("start"), py::arg("end"), py::arg("at_rest") = false,
          "cuts along the segment (m); returns the edges cut")
      .def(
          "grab",
          [](PySimulation& s, std::int32_t particle, const std::array<double, 3>& target) {
            s.edit([&](Simulation& sim) {
              sim.grab(particle, vec3(target));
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
           "frames frames; callback(sim) after each, and a False return stops the run")
      .def("stats", &PySimulation::stats, "the current frame's stats.csv row, as a dict")
      .def_property_readonly("time", [](PySimulation& s) { return s.sim().state().time; })
      .def_property_readonly("frame", [](PySimulation& s) { return s.sim().frame(); })
      .def_property_readonly("dt", [](PySimulation& s) { return s.sim().dt(); })
      .def_property_readonly("name", [](PySimulation& s) { return s.sim().settings().name; })
      .def_property_readonly("grabbed", [](PySimulation& s) { return s.sim().grabbed(); })
      .def_property_readonly("positions", &PySimulation::positions)
      .def_property_readonly("velocities", &PySimulation::velocities)
      .def_property_readonly("rest_positions", &PySimulation::rest_positions)
      .def_property_readonly("triangles", &PySimulation::triangles)
      .def("pin_reaction", [](PySimulation& s) { return arr(s.sim().pin_reaction()); })
      .def(
          "pick",
          [](PySimulation& s, const std::array<double, 3>& origin,
             const std::array<double, 3>& direction) {
            return s.sim().pick(vec3(origin), vec3(direction));
          },
          py::arg("origin"), py::arg("direction"),
          "the particle nearest where the ray first meets the cloth, or -1");
  bind_edits(c);
}

}  // namespace drape::python
