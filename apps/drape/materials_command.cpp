// `drape materials`: each library material's density, stretch and bending moduli and bending
// length, one a line.
#include "materials_command.h"

#include "command.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <cmath>

namespace drape::cli {

namespace {

int list_materials() {
  fmt::print("{:<16} {:>8} {:>9} {:>9} {:>9} {:>9} {:>6}  {}\n", "name", "kg/m^2", "S warp",
             "S weft", "B warp", "B weft", "c cm", "description");
  for (const MaterialSettings& m : material_library()) {
    const double c = std::cbrt(m.bend_warp / (m.density * 9.81));
    fmt::print("{:<16} {:>8.3f} {:>9.4g} {:>9.4g} {:>9.3g} {:>9.3g} {:>6.2f}  {}\n", m.name,
               m.density, m.stretch_warp, m.stretch_weft, m.bend_warp, m.bend_weft, 100.0 * c,
               m.description);
  }
  fmt::print(
      "S: stretch modulus (N/m); B: bending rigidity (N*m); c = (B / (rho g))^(1/3), the "
      "warp bending length\n");
  return 0;
}

}  // namespace

void add_materials_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand("materials", "list the material library");
  run_on_parse(*cmd, [] { return list_materials(); });
}

}  // namespace drape::cli
