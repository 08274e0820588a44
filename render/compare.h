// Side-by-side comparison of solidray with POV-Ray on the same scene file.
#pragma once

#include "render/image.h"
#include "render/session.h"

#include <string>
#include <vector>

namespace solidray {

// How far two 8-bit images are apart (errors in units of 1/255 of the full range).
struct ImageMetrics {
  double mean_error = 0.0;     // mean absolute channel difference
  double max_error = 0.0;      // largest channel difference
  double rms = 0.0;            // root mean square channel difference
  double psnr = 0.0;           // dB over the full range (infinite for identical images)
  double share_over_8 = 0.0;   // share of pixels with a channel differing by more than 8/255
  double share_over_1 = 0.0;   // share of pixels with a channel differing by more than 1/255
  double ssim = 1.0;           // mean SSIM of 8×8 blocks, on luminance
  double mean_shift = 0.0;     // largest difference of the two images' mean channel values
  struct Worst {
    int x, y;
    double error;
  };
  std::vector<Worst> worst;  // the largest differences, worst first
};

// Metrics of b against a; both images must have the same size.
ImageMetrics compare_images(const Image& a, const Image& b);

// What `solidray compare` was asked.
struct CompareRequest {
  RenderRequest render;          // scene, size, threads, AA, libraries, -D values
  std::string out_dir;           // where povray.png, solidray.png, diff.png, ... go
  double max_bad_share = 0.005;  // at most this share of pixels over 8/255
  double min_psnr = 40.0;        // and at least this PSNR
  // The looser bar for noise patterns, which cannot match pixel for pixel without POV-Ray's own
  // random tables: when min_ssim > 0, the images pass on block SSIM and mean colour instead.
  double min_ssim = 0.0;
  double max_mean_shift = 4.0;  // in 1/255 units
  // --sampled-bar: a scene with sampled features (sampled_features in session.h) is held to the
  // statistical bar of the scene tests that sample, unless a --min-ssim bar was given.
  bool sampled_bar = false;
  bool quiet = false;
};

// Renders with both, writes the report files, returns kExitOk when within the bar, kExitImagesDiffer
// when not, or another ExitCode when something failed.
int run_compare(const CompareRequest& request);

}  // namespace solidray
