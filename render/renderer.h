// The image loop: tiles over threads, anti-aliasing, progress.
#pragma once

#include "render/image.h"
#include "render/trace.h"

#include <functional>

namespace solidray {

// A rectangle of pixels, half-open (x0 <= x < x1, y0 <= y < y1), (0, 0) the top-left pixel.
struct PixelRect {
  int x0 = 0;
  int y0 = 0;
  int x1 = 0;
  int y1 = 0;
  bool operator==(const PixelRect&) const = default;
};

// Pixels in the rectangle (0 when it is empty).
inline int64_t rect_area(const PixelRect& r) {
  return r.x1 > r.x0 && r.y1 > r.y0 ? int64_t(r.x1 - r.x0) * (r.y1 - r.y0) : 0;
}

// How to render; defaults follow POV-Ray 3.7 (800×600 from its Debian povray.ini, AA off).
struct RenderOptions {
  int width = 800;
  int height = 600;
  int threads = 0;             // 0: all cores
  bool antialias = false;
  double aa_threshold = 0.3;   // POV-Ray's +A default
  int aa_method = 1;           // POV-Ray's +AM: 1 a grid where neighbours differ, 2 recursive corner subdivision
  int aa_depth = 3;            // R: method 1 an R×R grid per supersampled pixel, method 2 up to R-1
                               // subdivisions (POV-Ray's +R3)
  double jitter = 0.0;         // > 0: AA samples move by up to ±jitter/2 of their cell (POV-Ray's +J,
                               // Jitter_Amount), by a hash of their position: renders stay reproducible
  int max_trace_level = -1;    // -1: the scene's max_trace_level
  int spp = 0;                 // > 0: stratified supersampling with this many samples per pixel
  PixelRect region;            // the pixels to render (inside width × height); empty: all of them
  bool alpha = false;          // keep an alpha channel (Image::alpha): POV-Ray's +UA
  uint64_t max_memory = uint64_t{8} << 30;  // bytes the picture's buffers may take (render_memory);
                                            // a larger render is refused before it starts
};

// Bytes the buffers of a render of render_area(options) take: the float pixels, the AA pass's
// centres or corners, and the copy the image writer encodes.
uint64_t render_memory(const RenderOptions& options);

// The pixels a render makes: options.region, or the whole picture when that is empty.
PixelRect render_area(const RenderOptions& options);

// What one render did.
struct RenderStats {
  TraceStats trace;
  int64_t pixels = 0;
  int64_t samples = 0;
  int threads = 1;
  std::vector<std::string> sampled;  // the scene's sampled features (sampled_features in session.h)
};

// Called now and then with the fraction done (0..1); may be empty.
using ProgressFn = std::function<void(double)>;

// Renders the scene's render_area: an image of that rectangle's size. Its pixels are bit for bit
// those of the same rectangle in a render of the whole picture, for any thread count, tile order
// and region (anti-aliasing reads a one-pixel apron around the region).
Image render_image(const RenderScene& scene, const RenderOptions& options, RenderStats& stats,
                   const ProgressFn& progress = {});

}  // namespace solidray
