// A thread count that adapts to busy cores: the step runs on all the threads it may use, and
// now and then a few steps on the other count (one thread, or all of them again) measure whether
// that would be faster; the faster count is kept. With a CPU-bound neighbour on one core, the
// colour barriers wait for a descheduled thread and one thread wins; on quiet cores the threads
// do. The solvers' results are the same bits for any thread count, so switching changes only
// the time.
#pragma once

#include <chrono>

namespace drape::detail {

class ThreadChoice {
 public:
  // The count for the next step, given the most the run allows (> 1).
  int next(int most) {
    most_ = most;
    ++step_;
    if (probing_ == 0 && (step_ == kFirst || step_ % kEvery == 0)) probing_ = kProbe;
    const bool wide = probing_ > 0 ? !wide_ : wide_;
    start_ = std::chrono::steady_clock::now();
    return wide ? most_ : 1;
  }
  // After the step: its time into the running means, and the decision at a probe's end.
  void done() {
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (probing_ > 0) {
      probe_ += s;
      if (--probing_ == 0) {
        if (probe_ < 0.9 * current_ * kProbe) wide_ = !wide_;
        probe_ = 0.0;
      }
      return;
    }
    current_ = current_ == 0.0 ? s : 0.9 * current_ + 0.1 * s;  // mean step time, s
  }

 private:
  static constexpr long kFirst = 24;   // the first probe, once the mean has settled
  static constexpr long kEvery = 256;  // steps between probes
  static constexpr int kProbe = 8;     // steps a probe lasts
  bool wide_ = true;                   // all threads (else one)
  int most_ = 1, probing_ = 0;
  long step_ = 0;
  double current_ = 0.0, probe_ = 0.0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace drape::detail
