#include "render/progress.h"

#include <algorithm>

namespace solidray {

WorkMeter::WorkMeter(int64_t pass1_samples, int64_t aa_pixels, double samples_per_refined)
    : pass1_total_(pass1_samples), aa_pixels_(aa_pixels), prior_per_refined_(samples_per_refined) {}

void WorkMeter::add_pass1(int64_t samples, int64_t decided, int64_t refined) {
  pass1_done_ += samples;
  decided_ += decided;
  decided_refined_ += refined;
}

void WorkMeter::start_pass2(int64_t refined) {
  pass1_done_ = pass1_total_;
  in_pass2_ = true;
  refined_total_ = refined;
}

void WorkMeter::add_pass2(int64_t pixels, int64_t refined, int64_t samples) {
  pass2_pixels_ += pixels;
  pass2_refined_ += refined;
  pass2_samples_ += samples;
}

double WorkMeter::expected() const {
  // What a refined pixel costs: measured once the AA pass has refined some, else the prior.
  const double per_refined = pass2_refined_ > 0 ? double(pass2_samples_) / double(pass2_refined_) : prior_per_refined_;
  double aa_samples = 0.0;
  if (in_pass2_) {
    aa_samples = double(pass2_samples_) + double(std::max<int64_t>(0, refined_total_ - pass2_refined_)) * per_refined;
  } else if (decided_ > 0) {
    // Pass 1 so far: the share of refined pixels among those already decided, over all of them.
    aa_samples = double(aa_pixels_) * double(decided_refined_) / double(decided_) * per_refined;
  }
  return double(pass1_total_) + aa_samples;
}

double WorkMeter::fraction() const {
  const double total = expected();
  return total > 0.0 ? std::clamp(double(done()) / total, 0.0, 1.0) : 1.0;
}

double eta_seconds(double elapsed, double fraction) {
  return fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
}

}  // namespace solidray
