// The drape command line: the list of its commands, each registering itself from its own file
// (add_X_command, command.h), and the exit status of what goes wrong. Uses only the public
// API.
#include <drape/drape.h>

#include "bench_command.h"
#include "command.h"
#include "export_command.h"
#include "info_command.h"
#include "lab_command.h"
#include "materials_command.h"
#include "render_command.h"
#include "run_command.h"
#include "scenes_command.h"
#include "sweep_command.h"
#include "view_command.h"

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <exception>

using namespace drape;

#if defined(__SANITIZE_ADDRESS__)
// LeakSanitizer (the sanitizer build): allocations that the OpenGL driver, the X client
// libraries, GLFW and the UndefinedBehaviorSanitizer runtime keep for the life of the process.
// drape's own code is not listed, so a leak there still fails the run.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libLLVM\nleak:swrast_dri\nleak:libgallium\nleak:libEGL_mesa\nleak:libGLX_mesa\n"
         "leak:libglapi\nleak:libGL.so\nleak:libEGL.so\nleak:libX11\nleak:libxcb\n"
         "leak:libglfw\nleak:libdrm\nleak:libepoxy\nleak:libubsan.so\n";
}
#endif

namespace {

// In the order `drape --help` lists them.
constexpr void (*kCommands[])(CLI::App&) = {cli::add_run_command,    cli::add_render_command,
                                            cli::add_view_command,   cli::add_export_command,
                                            cli::add_scenes_command, cli::add_info_command,
                                            cli::add_bench_command,  cli::add_materials_command,
                                            cli::add_lab_command,    cli::add_sweep_command};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"drape: a cloth simulator"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "drape 0.1.0");
  for (const auto add : kCommands) add(app);
  try {
    app.parse(argc, argv);  // parses, checks, then runs the chosen command (its callback)
    return 0;
  } catch (const CLI::RuntimeError& e) {  // the command's own non-zero exit status
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : cli::exit_code(ErrorKind::kInput);
  } catch (const Error& e) {
    fmt::print(stderr, "drape: error: {}\n", e.what());
    return cli::exit_code(e.kind());
  } catch (const std::exception& e) {
    fmt::print(stderr, "drape: error: {}\n", e.what());
    return 1;
  }
}
