#include "progress.h"

#include <fmt/format.h>
#include <unistd.h>
#include <cstdio>
#include <string>

namespace drape::cli {

Progress::Progress(int total, bool enabled)
    : total_(total),
      enabled_(enabled && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void Progress::update(int done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0.0 ? done / elapsed : 0.0;
  const double eta = rate > 0.0 ? (total_ - done) / rate : 0.0;
  const int width = 30;
  const int filled = total_ > 0 ? done * width / total_ : width;
  fmt::print(stderr, "\r  [{}{}] {:>3}%  frame {}/{}  {:.1f} frames/s  ETA {:.0f} s   ",
             std::string(std::size_t(filled), '#'), std::string(std::size_t(width - filled), '.'),
             total_ > 0 ? done * 100 / total_ : 100, done, total_, rate, eta);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_) return;
  fmt::print(stderr, "\r{}\r", std::string(100, ' '));
  std::fflush(stderr);
}

}  // namespace drape::cli
