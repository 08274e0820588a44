// A render's progress counted in samples (camera rays through the picture), so that the share
// shown and the time left follow the work done rather than the pixels passed: pass 1 traces one
// sample per pixel (or pixel corner); the anti-aliasing pass traces many more, but only where
// neighbours differ, which pass 1 reveals as it goes.
#pragma once

#include <cstdint>

namespace solidray {

// The accounting: samples done, and the samples the whole render is expected to take.
class WorkMeter {
 public:
  // pass1_samples: the samples of pass 1; aa_pixels: the pixels the AA pass decides (0 without
  // AA); samples_per_refined: what a refined pixel costs until the AA pass has measured it (method
  // 1: exactly R², method 2: an estimate).
  WorkMeter(int64_t pass1_samples, int64_t aa_pixels, double samples_per_refined);
  // Pass 1 traced `samples` more; of the pixels it could already decide, `decided` were, and
  // `refined` of those need the AA pass (the share the estimate extends to all aa_pixels).
  void add_pass1(int64_t samples, int64_t decided, int64_t refined);
  // Pass 1 is over and exactly `refined` of the aa_pixels need the AA pass.
  void start_pass2(int64_t refined);
  // The AA pass finished `pixels` pixels, `refined` of them with `samples` samples.
  void add_pass2(int64_t pixels, int64_t refined, int64_t samples);
  // Samples traced so far.
  int64_t done() const { return pass1_done_ + pass2_samples_; }
  // Samples the render is expected to take: exact once pass 1 is over with method 1.
  double expected() const;
  // done() / expected(), in [0, 1].
  double fraction() const;

 private:
  int64_t pass1_total_, aa_pixels_;
  double prior_per_refined_;
  int64_t pass1_done_ = 0, decided_ = 0, decided_refined_ = 0;
  bool in_pass2_ = false;
  int64_t refined_total_ = 0, pass2_pixels_ = 0, pass2_refined_ = 0, pass2_samples_ = 0;
};

// Seconds left at the rate the finished work took: elapsed × (1 − f) / f; 0 before any work.
double eta_seconds(double elapsed, double fraction);

}  // namespace solidray
