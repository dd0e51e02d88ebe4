// Fuzzes the scene loader: TOML scene text, then, after a line "%%", one `--set` override per
// line (key.path=value). Only drape::Error may come out; any other exception, a crash or a
// sanitizer report fails the run.
#include <drape/error.h>
#include <drape/scene.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kSeparator = "\n%%\n";
  const std::size_t cut = input.find(kSeparator);
  const std::string_view scene = input.substr(0, cut);
  std::vector<std::string_view> lines;
  if (cut != std::string_view::npos) {
    std::string_view rest = input.substr(cut + kSeparator.size());
    while (!rest.empty()) {
      const std::size_t end = rest.find('\n');
      lines.push_back(rest.substr(0, end));
      rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    }
  }
  try {
    std::vector<drape::Override> overrides;
    for (const std::string_view line : lines) overrides.push_back(drape::parse_override(line));
    // base_dir "" resolves meshes to the built-in assets: no file system access.
    (void)drape::load_scene_text(scene, "fuzz.toml", "fuzz", "", overrides);
  } catch (const drape::Error&) {
  }
  return 0;
}
