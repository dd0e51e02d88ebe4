// The scene's [output] table: where a run writes, and in which formats.
#include <drape/cache.h>

#include "scene/scene_sections.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <algorithm>

namespace drape::detail {

namespace {

// `formats = ["obj", "pc2", ...]`, each name also split at commas ("pc2,glb", as --format has
// it): into o.obj and o.caches.
void read_formats(TableReader& r, OutputSettings& o) {
  std::vector<std::string> given;
  r.read_strings("formats", given);
  std::vector<std::string> names;
  for (const std::string& g : given)
    for (std::size_t at = 0; at <= g.size();) {
      const std::size_t comma = std::min(g.find(',', at), g.size());
      names.push_back(g.substr(at, comma - at));
      at = comma + 1;
    }
  bool obj = false;
  o.caches.clear();
  for (const std::string& n : names) {
    if (n != "obj" && !cache_format(n))
      r.fail("formats", fmt::format("unknown format '{}'; known: obj, {}", n,
                                    fmt::join(cache_format_names(), ", ")));
    if (std::count(names.begin(), names.end(), n) > 1)
      r.fail("formats", fmt::format("'{}' is listed twice", n));
    if (n == "obj")
      obj = true;
    else
      o.caches.push_back(n);
  }
  o.obj = obj;
}

}  // namespace

void read_output(const toml::table& t, const std::string& source, OutputSettings& o) {
  TableReader r(t, "output", source);
  r.read("dir", o.dir);
  const bool obj_given = r.has("obj"), formats_given = r.has("formats");
  r.read("obj", o.obj);
  const bool obj = o.obj;
  if (formats_given) read_formats(r, o);
  if (obj_given && formats_given && obj != o.obj)
    r.fail("obj", fmt::format("obj = {} disagrees with formats, which {} \"obj\"; give one",
                              obj ? "true" : "false", o.obj ? "lists" : "leaves out"));
  r.read("every", o.every, Range::closed(1, 1e9));
  r.finish();
}

}  // namespace drape::detail
