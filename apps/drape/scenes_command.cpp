// `drape scenes`: each built-in scene's name and description, the default marked.
#include "scenes_command.h"

#include "command.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <algorithm>

namespace drape::cli {

namespace {

int list_scenes() {
  std::size_t width = 0;
  for (const BuiltinScene& s : builtin_scenes()) width = std::max(width, s.name.size());
  for (const BuiltinScene& s : builtin_scenes())
    fmt::print("{:<{}} {}{}\n", s.name, width, s.description,
               s.name == kDefaultScene ? " (default)" : "");
  return 0;
}

}  // namespace

void add_scenes_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand("scenes", "list the built-in scenes");
  run_on_parse(*cmd, [] { return list_scenes(); });
}

}  // namespace drape::cli
