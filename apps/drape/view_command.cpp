// `drape view`: its options; the window, input and panels are the viewer's (viewer/viewer.cpp).
#include "view_command.h"

#include "command.h"
#include "viewer/viewer.h"

#include <memory>

namespace drape::cli {

void add_view_command(CLI::App& parent) {
  const auto o = std::make_shared<ViewOptions>();
  CLI::App* cmd = parent.add_subcommand("view", "open a scene in the interactive viewer");
  cmd->add_option("scene", o->scene, "scene file or built-in name (default: drape)");
  cmd->add_option("--set,-s", o->sets, "override a scene key: key.path=value");
  CLI::Option* frames =
      cmd->add_option("--frames", o->frames,
                      "show this many frames, then exit (for scripts and tests; default: until "
                      "closed)")
          ->check(at_least(1));
  cmd->add_option("--screenshot", o->screenshot,
                  "write a PNG of the window at the last of --frames")
      ->needs(frames);
  cmd->add_option("--script", o->script, "a file of timed inputs to play (see docs/viewer.md)");
  cmd->add_option("--width", o->width, "window width")->check(CLI::Range(64, 8192));
  cmd->add_option("--height", o->height, "window height")->check(CLI::Range(64, 8192));
  run_on_parse(*cmd, [o] { return view(*o); });
}

}  // namespace drape::cli
