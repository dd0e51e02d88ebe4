// `drape sweep` (apps/drape/sweep_command.cpp): the Python sweep runner, drape.sweep.
#pragma once

#include <string>
#include <vector>

namespace drape::cli {

// Replaces this process with `DRAPE_PYTHON_EXECUTABLE -m drape.sweep ARGS...`, the package's
// folder (the build tree's, else the installed one) first on PYTHONPATH; returns only on
// failure, with the error printed.
int sweep(const std::vector<std::string>& args);

}  // namespace drape::cli
