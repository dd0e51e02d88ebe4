// `drape sweep`: sweeps are Python (python/drape/sweep.py, on Dask distributed), so the CLI
// hands its arguments to the interpreter the module was built for, unchanged (--help too).
#include "sweep_command.h"

#include "command.h"

#include <fmt/format.h>
#include <unistd.h>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace drape::cli {

namespace {

// Replaces this process with `DRAPE_PYTHON_EXECUTABLE -m drape.sweep ARGS...`, the package's
// folder (the build tree's, else the installed one) first on PYTHONPATH; returns only on
// failure, with the error printed.
int sweep(const std::vector<std::string>& args) {
#if defined(DRAPE_PYTHON_EXECUTABLE)
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string dir = fs::exists(fs::path(DRAPE_PYTHON_BUILD_DIR) / "drape", ec)
                              ? DRAPE_PYTHON_BUILD_DIR
                              : DRAPE_PYTHON_INSTALL_DIR;
  const char* old = std::getenv("PYTHONPATH");
  const std::string path = old && *old ? dir + ":" + old : dir;
  setenv("PYTHONPATH", path.c_str(), 1);
  std::vector<std::string> words = {DRAPE_PYTHON_EXECUTABLE, "-m", "drape.sweep"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  execv(DRAPE_PYTHON_EXECUTABLE, argv.data());
  fmt::print(stderr, "drape: error: cannot run {}: {}\n", DRAPE_PYTHON_EXECUTABLE,
             std::strerror(errno));
  return 3;
#else
  (void)args;
  fmt::print(stderr,
             "drape: error: this drape was built without the Python module (DRAPE_PYTHON=OFF); "
             "sweeps need it\n");
  return 2;
#endif
}

}  // namespace

void add_sweep_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand("sweep",
                                        "run a sweep file's cases on Dask (python3 -m "
                                        "drape.sweep; see its --help)");
  cmd->prefix_command();
  cmd->allow_extras();
  cmd->set_help_flag();
  run_on_parse(*cmd, [cmd] { return sweep(cmd->remaining()); });
}

}  // namespace drape::cli
