// Fuzzes the reader of run.toml, the record `drape render` reads from a run folder. The reader
// takes a path, so each input goes into an in-memory file (memfd) read through
// /proc/self/fd/N: no disk writes, which would make the run ten times slower. Only drape::Error
// may come out.
#include <drape/error.h>
#include <drape/output.h>

#include <sys/mman.h>
#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

int scratch_file() {
  const int fd = ::memfd_create("run.toml", 0);
  if (fd < 0) std::abort();
  return fd;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const int fd = scratch_file();
  static const std::string path = "/proc/self/fd/" + std::to_string(fd);
  if (::ftruncate(fd, 0) != 0) std::abort();
  for (std::size_t done = 0; done < size;) {
    const ssize_t n = ::pwrite(fd, data + done, size - done, off_t(done));
    if (n <= 0) std::abort();
    done += std::size_t(n);
  }
  try {
    (void)drape::read_run_record(path);
  } catch (const drape::Error&) {
  }
  return 0;
}
