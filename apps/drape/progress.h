// A one-line progress bar on a terminal (nothing when stderr is not a terminal).
#pragma once

#include <chrono>

namespace drape::cli {

class Progress {
 public:
  Progress(int total, bool enabled);
  void update(int done);  // redraws at most 10 times a second
  void finish();          // clears the line

 private:
  int total_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace drape::cli
