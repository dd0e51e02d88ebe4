// Fuzzes the checkpoint reader (`drape run --resume`): the input is one byte choosing a small
// scene and then a checkpoint's payload; the fuzzer frames it with the magic, version, size and
// checksum, so that mutations reach the payload's fields instead of stopping at the checksum.
// What reads is then stepped a frame. Only drape::Error may come out. The checkpoint is an
// in-memory file (memfd) read through /proc/self/fd/N.
//
// The seeds (fuzz/corpus/checkpoint) are this target's own checkpoints: run it with
// DRAPE_CHECKPOINT_SEEDS=DIR and it writes one per scene into DIR and exits.
#include <drape/error.h>
#include <drape/scene.h>
#include <drape/simulation.h>

#include <fmt/format.h>
#include <sys/mman.h>
#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

struct Scene {
  const char* name;
  std::vector<drape::Override> sets;
  int frames;  // stepped before a seed's checkpoint
};

// One of each kind of state a checkpoint carries: a solver's iterate, progressive tearing and
// its cuts, self-collision and contact, scripted cuts.
const std::vector<Scene>& scenes() {
  static const std::vector<Scene> s = {
      {"hanging", {{"cloth.grid", "[6, 6]"}, {"simulation.solver", "projective"}}, 3},
      {"rip", {{"cloth.grid", "[8, 8]"}, {"simulation.solver", "xpbd"}}, 12},
      {"fold", {{"cloth.grid", "[6, 6]"}, {"simulation.solver", "implicit-euler"}}, 3},
      {"notch", {{"cloth.grid", "[8, 8]"}, {"simulation.substeps", "20"}}, 2}};
  return s;
}

constexpr const char* kIdentity = "fuzz";

std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 1099511628211ull;
  return h;
}

std::vector<std::uint8_t> framed(const std::uint8_t* payload, std::size_t size) {
  std::vector<std::uint8_t> out = {'D', 'R', 'A', 'P', 'E', 'C', 'K', 'P'};
  const std::uint32_t version = 1;
  const std::uint64_t n = size, sum = fnv1a(payload, size);
  const auto put = [&out](const void* p, std::size_t k) {
    out.insert(out.end(), static_cast<const std::uint8_t*>(p),
               static_cast<const std::uint8_t*>(p) + k);
  };
  put(&version, 4), put(&n, 8), put(payload, size), put(&sum, 8);
  return out;
}

void write_seeds(const std::string& dir) {
  for (std::size_t i = 0; i < scenes().size(); ++i) {
    const Scene& scene = scenes()[i];
    drape::Simulation sim(drape::load_scene(scene.name, scene.sets));
    for (int f = 0; f < scene.frames; ++f) sim.advance_frame();
    const std::string path = fmt::format("{}/{}.bin", dir, scene.name);
    sim.write_checkpoint(path, kIdentity);
    std::ifstream in(path, std::ios::binary);
    std::vector<std::uint8_t> file(std::istreambuf_iterator<char>(in), {});
    in.close();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);  // selector + payload
    out.put(char(i));
    out.write(reinterpret_cast<const char*>(file.data()) + 20, std::streamsize(file.size() - 28));
  }
}

int scratch_file() {
  const int fd = ::memfd_create("checkpoint.bin", 0);
  if (fd < 0) std::abort();
  return fd;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("DRAPE_CHECKPOINT_SEEDS")) {
    write_seeds(dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const int fd = scratch_file();
  static const std::string path = "/proc/self/fd/" + std::to_string(fd);
  static std::vector<drape::Settings> settings = [] {
    std::vector<drape::Settings> s;
    for (const Scene& scene : scenes()) s.push_back(drape::load_scene(scene.name, scene.sets));
    return s;
  }();
  const std::vector<std::uint8_t> file = framed(data + 1, size - 1);
  if (::ftruncate(fd, 0) != 0) std::abort();
  for (std::size_t done = 0; done < file.size();) {
    const ssize_t n = ::pwrite(fd, file.data() + done, file.size() - done, off_t(done));
    if (n <= 0) std::abort();
    done += std::size_t(n);
  }
  try {
    drape::Simulation sim(settings[data[0] % settings.size()]);
    sim.read_checkpoint(path, kIdentity);
    sim.advance_frame();
  } catch (const drape::Error&) {
  }
  return 0;
}
