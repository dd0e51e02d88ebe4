// `drape lab validate` (apps/drape/validate_command.cpp): the Cusick test against published
// measurements, and its plot (validate_plot.cpp); lab_command.cpp registers it.
#pragma once

#include <drape/lab.h>
#include <drape/output.h>

#include <string>
#include <vector>

namespace drape::cli {

struct ValidateOptions {
  std::vector<std::string> files;   // set files; empty: the built-in materials/validation/ sets
  int seeds = 3;                    // seeds 1 .. seeds per fabric
  double edge = DrapeSetup{}.edge;  // m, grid spacing
  double ramp = DrapeSetup{}.ramp;  // periods over which gravity grows (DrapeSetup::ramp)
  std::vector<std::string> sets;    // --set overrides, applied after each fabric's values
  std::string only;                 // run only fabrics whose name or set name contains this
  int jobs = 0;                     // worker threads; 0: the hardware's
  std::string out;                  // default out/lab-validate
  bool force = false;
};
int lab_validate(const ValidateOptions& o);

// One fabric on the plot: measured DC (x), simulated mean (y) and its spread over seeds.
struct PlotPoint {
  double measured = 0.0;
  double simulated = 0.0;
  double spread = 0.0;  // sample SD over seeds (0: one seed)
  int series = 0;       // the set: its marker
};
// The marker of a series, in words, for the legend the command prints.
std::string plot_marker_name(int series);
// Simulated against measured DC, both axes 0..1 (grid every 0.1, labels every 0.2), the line
// y = x and the band y = x +- 0.1 dotted, each point with its +- SD bar.
Image validation_plot(const std::vector<PlotPoint>& points);

}  // namespace drape::cli
