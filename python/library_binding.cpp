// The lab's tests (include/drape/lab.h), the material library and the built-in scenes, as
// plain Python values. The tests release the GIL while they settle the cloth.
#include "sim_binding.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <drape/drape.h>
#include <drape/lab.h>

namespace py = pybind11;

namespace drape::python {

namespace {

py::dict cantilever(const std::string& material, const std::string& direction, int segments,
                    double width, const std::vector<std::string>& sets) {
  if (direction != "warp" && direction != "weft" && direction != "bias")
    throw Error(ErrorKind::kInput,
                "lab.cantilever: direction must be warp, weft or bias, not '" + direction + "'");
  CantileverSetup setup;
  setup.material = material;
  setup.weft = direction == "weft";
  setup.bias = direction == "bias";
  setup.segments = segments;
  setup.width = width;
  setup.overrides = overrides_from(sets);
  CantileverResult r;
  {
    py::gil_scoped_release release;
    r = cantilever_test(setup);
  }
  py::list tries;
  int frames = 0;
  for (const CantileverShape& t : r.tries) {
    py::dict d;
    d["overhang"] = t.overhang, d["tip_drop"] = t.tip_drop, d["tip_reach"] = t.tip_reach;
    d["chord_angle"] = t.chord_angle, d["frames"] = t.frames;
    tries.append(d);
    frames += t.frames;
  }
  py::dict d;
  d["material"] = material, d["direction"] = direction;
  d["overhang"] = r.overhang, d["bending_length"] = r.bending_length;
  d["weight"] = r.weight, d["rigidity"] = r.rigidity;
  d["material_rigidity"] = r.material_rigidity, d["frames"] = frames, d["tries"] = tries;
  return d;
}

py::dict drape(const std::string& material, double edge, double specimen, double disk,
               const std::vector<std::string>& sets) {
  DrapeSetup setup;
  setup.material = material;
  setup.edge = edge;
  setup.specimen = specimen;
  setup.disk = disk;
  setup.overrides = overrides_from(sets);
  DrapeResult r;
  {
    py::gil_scoped_release release;
    r = drape_test(setup);
  }
  py::array_t<std::uint8_t> shadow({py::ssize_t(r.image_size), py::ssize_t(r.image_size)});
  std::copy(r.shadow.begin(), r.shadow.end(), shadow.mutable_data());
  py::dict d;
  d["material"] = material, d["coefficient"] = r.coefficient, d["nodes"] = r.nodes;
  d["shadow_area"] = r.shadow_area, d["specimen_area"] = r.specimen_area;
  d["disk_area"] = r.disk_area, d["frames"] = r.frames;
  d["particles"] = r.model.particle_count, d["pixel"] = r.pixel, d["shadow"] = shadow;
  return d;
}

py::dict materials() {
  py::dict out;
  for (const MaterialSettings& m : material_library()) {
    py::dict d;
    d["description"] = m.description, d["source"] = m.source, d["density"] = m.density;
    d["stretch_warp"] = m.stretch_warp, d["stretch_weft"] = m.stretch_weft;
    d["shear"] = m.shear, d["bend_warp"] = m.bend_warp, d["bend_weft"] = m.bend_weft;
    d["damping"] = m.damping, d["drag"] = m.drag, d["friction"] = m.friction;
    d["tear_warp"] = m.tear_warp, d["tear_weft"] = m.tear_weft;
    out[py::str(m.name)] = d;
  }
  return out;
}

}  // namespace

void bind_library(py::module_& m) {
  m.def("_cantilever", &cantilever, py::arg("material"), py::arg("direction"), py::arg("segments"),
        py::arg("width"), py::arg("sets"));
  m.def("_drape", &drape, py::arg("material"), py::arg("edge"), py::arg("specimen"),
        py::arg("disk"), py::arg("sets"));
  m.def("materials", &materials, "the material library: name -> its moduli (SI units)");
  m.def(
      "scenes",
      [] {
        py::dict out;
        for (const BuiltinScene& s : builtin_scenes()) out[py::str(s.name)] = s.description;
        return out;
      },
      "the built-in scenes: name -> description");
}

}  // namespace drape::python
