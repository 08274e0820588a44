#include "render/renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

namespace solidray {
namespace {

constexpr int kTileSize = 32;

struct Tile {
  int x0, y0, x1, y1;
};

std::vector<Tile> make_tiles(int width, int height) {
  std::vector<Tile> tiles;
  for (int y = 0; y < height; y += kTileSize)
    for (int x = 0; x < width; x += kTileSize)
      tiles.push_back({x, y, std::min(x + kTileSize, width), std::min(y + kTileSize, height)});
  return tiles;
}

// Runs work(tile, ctx) for every tile on `threads` workers pulling from an atomic counter.
// Each worker has its own TraceContext; their statistics are summed into `stats`.
template <typename Work>
void for_each_tile(const std::vector<Tile>& tiles, int threads, int max_level, TraceStats& stats,
                   const ProgressFn& progress, Work work) {
  std::atomic<size_t> next{0};
  std::atomic<size_t> done{0};
  std::mutex mutex;
  auto worker = [&] {
    TraceContext ctx;
    ctx.max_trace_level = max_level;
    for (size_t i; (i = next.fetch_add(1)) < tiles.size();) {
      work(tiles[i], ctx);
      const size_t finished = done.fetch_add(1) + 1;
      if (progress) {
        std::lock_guard<std::mutex> lock(mutex);
        progress(double(finished) / tiles.size());
      }
    }
    ctx.stats.box_tests = ctx.scratch.box_tests;
    ctx.stats.object_tests = ctx.scratch.object_tests;
    std::lock_guard<std::mutex> lock(mutex);
    add_stats(stats, ctx.stats);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; t++) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

// POV-Ray compares neighbours on colours raised to 1/2.5 (its Antialias_Gamma), summing the
// absolute channel differences.
double aa_distance(const glm::vec3& a, const glm::vec3& b) {
  double sum = 0.0;
  for (int c = 0; c < 3; c++) {
    const double ea = std::pow(std::max(0.0f, a[c]), 1.0 / 2.5);
    const double eb = std::pow(std::max(0.0f, b[c]), 1.0 / 2.5);
    sum += std::abs(ea - eb);
  }
  return sum;
}

// Radiance through image position (px, py); black where the projection has no ray.
Vec3 sample_pixel(const RenderScene& scene, double px, double py, int width, int height, TraceContext& ctx) {
  Ray ray;
  if (!camera_ray(scene.camera, px, py, width, height, ray)) return Vec3(0.0);
  return trace_camera_ray(scene, ray, ctx);
}

// A well-mixed 32-bit hash (lowbias32), so that jitter is a pure function of pixel and sample.
uint32_t hash32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

double unit_from_hash(uint32_t h) { return (h >> 8) * (1.0 / 16777216.0); }

// AA jitter for an image position, in [-0.5, 0.5)² (POV-Ray's Jitter2d idea with a hash of our
// own): a pure function of the quantised position, so the same sample jitters the same way in
// every tile, thread and run.
glm::dvec2 jitter2d(double px, double py) {
  const uint32_t ix = uint32_t(int64_t(std::floor(px * 1021.0)));
  const uint32_t iy = uint32_t(int64_t(std::floor(py * 1019.0)));
  const uint32_t h = hash32(ix * 73856093u ^ hash32(iy * 19349663u + 0x9e3779b9u));
  return {unit_from_hash(h) - 0.5, unit_from_hash(hash32(h ^ 0x85ebca6bu)) - 0.5};
}

// One AA sample at image position (px, py), moved by the jitter scaled to `scale` (0: none).
Vec3 aa_sample(const RenderScene& scene, double px, double py, double scale, int width, int height,
               TraceContext& ctx) {
  if (scale > 0.0) {
    const glm::dvec2 j = jitter2d(px, py);
    px += j.x * scale;
    py += j.y * scale;
  }
  return sample_pixel(scene, px, py, width, height, ctx);
}

// POV-Ray's method 2 for one pixel (AdaptiveSupersamplingM2 / SubdivideOnePixel): the samples of
// a (2^R + 1)² grid over the pixel, corners given; a square whose corners differ by the
// threshold (any of the 6 pairs) gets its 4 edge midpoints and centre traced and is split in four,
// down to R-1 levels; the result averages the four corners (or the four parts). Colours are kept
// in single precision as in POV-Ray.
struct Subdivider {
  const RenderScene& scene;
  const RenderOptions& options;
  double jitter_scale;  // jitter / (2^R + 1)
  TraceContext& ctx;
  int size;  // 2^R + 1
  std::vector<glm::vec3> colors;
  std::vector<uint8_t> sampled;
  int64_t samples = 0;

  void set(int bx, int by, const glm::vec3& c) {
    colors[size_t(by) * size + bx] = c;
    sampled[size_t(by) * size + bx] = 1;
  }
  // The sample at buffer (bx, by), image position (px, py), traced on first use.
  const glm::vec3& at(int bx, int by, double px, double py) {
    const size_t i = size_t(by) * size + bx;
    if (!sampled[i]) {
      set(bx, by, glm::vec3(aa_sample(scene, px, py, jitter_scale, options.width, options.height, ctx)));
      samples++;
    }
    return colors[i];
  }
  // (cx, cy): image position of the square's centre, d its half size; (bx, by) its corner in the
  // buffer and bstep its size there.
  glm::vec3 subdivide(double cx, double cy, double d, int bx, int by, int bstep, int level) {
    const glm::vec3 c00 = colors[size_t(by) * size + bx], c02 = colors[size_t(by + bstep) * size + bx];
    const glm::vec3 c20 = colors[size_t(by) * size + bx + bstep], c22 = colors[size_t(by + bstep) * size + bx + bstep];
    const double t = options.aa_threshold;
    if (level > 0 && (aa_distance(c00, c02) >= t || aa_distance(c00, c20) >= t || aa_distance(c00, c22) >= t ||
                      aa_distance(c02, c20) >= t || aa_distance(c02, c22) >= t || aa_distance(c20, c22) >= t)) {
      const int h = bstep / 2;
      // POV-Ray's order: left, top, right, bottom midpoints, then the centre.
      at(bx, by + h, cx - d, cy);
      at(bx + h, by, cx, cy - d);
      at(bx + bstep, by + h, cx + d, cy);
      at(bx + h, by + bstep, cx, cy + d);
      at(bx + h, by + h, cx, cy);
      const double d2 = d * 0.5;
      const glm::vec3 r00 = subdivide(cx - d2, cy - d2, d2, bx, by, h, level - 1);
      const glm::vec3 r01 = subdivide(cx - d2, cy + d2, d2, bx, by + h, h, level - 1);
      const glm::vec3 r10 = subdivide(cx + d2, cy - d2, d2, bx + h, by, h, level - 1);
      const glm::vec3 r11 = subdivide(cx + d2, cy + d2, d2, bx + h, by + h, h, level - 1);
      return (r00 + r01 + r10 + r11) / 4.0f;
    }
    return (c00 + c02 + c20 + c22) / 4.0f;
  }
};

// Method 2 over the whole image: every pixel corner traced once (corners are shared, and no
// decision reads anything but the pixel's own corners), then each pixel subdivided on its own.
Image render_method2(const RenderScene& scene, const RenderOptions& options, int threads, RenderStats& stats,
                     const ProgressFn& progress) {
  const int width = options.width, height = options.height;
  const int cw = width + 1, ch = height + 1;
  std::vector<glm::vec3> corners(size_t(cw) * ch);
  ProgressFn pass1 = progress ? ProgressFn([&](double f) { progress(f * 0.5); }) : ProgressFn();
  for_each_tile(make_tiles(cw, ch), threads, options.max_trace_level, stats.trace, pass1,
                [&](const Tile& tile, TraceContext& ctx) {
                  for (int y = tile.y0; y < tile.y1; y++)
                    for (int x = tile.x0; x < tile.x1; x++)
                      corners[size_t(y) * cw + x] = glm::vec3(sample_pixel(scene, x, y, width, height, ctx));
                });
  stats.samples = int64_t(cw) * ch;
  const int r = std::max(1, options.aa_depth);
  const int sub = 1 << r;
  const double jitter_scale = options.jitter / double(sub + 1);
  Image image = make_image(width, height);
  std::atomic<int64_t> extra{0};
  ProgressFn pass2 = progress ? ProgressFn([&](double f) { progress(0.5 + 0.5 * f); }) : ProgressFn();
  for_each_tile(make_tiles(width, height), threads, options.max_trace_level, stats.trace, pass2,
                [&](const Tile& tile, TraceContext& ctx) {
                  Subdivider s{scene, options, jitter_scale, ctx, sub + 1, {}, {}, 0};
                  s.colors.resize(size_t(s.size) * s.size);
                  for (int y = tile.y0; y < tile.y1; y++)
                    for (int x = tile.x0; x < tile.x1; x++) {
                      s.sampled.assign(size_t(s.size) * s.size, 0);
                      s.set(0, 0, corners[size_t(y) * cw + x]);
                      s.set(0, sub, corners[size_t(y + 1) * cw + x]);
                      s.set(sub, 0, corners[size_t(y) * cw + x + 1]);
                      s.set(sub, sub, corners[size_t(y + 1) * cw + x + 1]);
                      pixel(image, x, y) = s.subdivide(x + 0.5, y + 0.5, 0.5, 0, 0, sub, r - 1);
                    }
                  extra += s.samples;
                });
  stats.samples += extra.load();
  return image;
}

// Stratified supersampling: an nx × ny grid of cells covering the pixel (nx·ny ≥ spp), one
// jittered sample in each; the jitter depends only on the pixel and the cell.
Vec3 stratified_pixel(const RenderScene& scene, int x, int y, int width, int height, int spp, TraceContext& ctx) {
  const int nx = int(std::ceil(std::sqrt(double(spp))));
  const int ny = (spp + nx - 1) / nx;
  Vec3 sum(0.0);
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) {
      const uint32_t h = hash32(uint32_t(x) * 73856093u ^ uint32_t(y) * 19349663u ^ uint32_t(j * nx + i) * 83492791u);
      const double jx = unit_from_hash(h), jy = unit_from_hash(hash32(h));
      sum += sample_pixel(scene, x + (i + jx) / nx, y + (j + jy) / ny, width, height, ctx);
    }
  return sum / double(nx * ny);
}

}  // namespace

Image render_image(const RenderScene& scene, const RenderOptions& options, RenderStats& stats,
                   const ProgressFn& progress) {
  const int width = options.width, height = options.height;
  const int threads = options.threads > 0 ? options.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  const int max_level = options.max_trace_level;
  stats = RenderStats{};
  stats.threads = threads;
  stats.pixels = int64_t(width) * height;

  Image image = make_image(width, height);
  const std::vector<Tile> tiles = make_tiles(width, height);
  if (options.spp > 0) {
    for_each_tile(tiles, threads, max_level, stats.trace, progress, [&](const Tile& tile, TraceContext& ctx) {
      for (int y = tile.y0; y < tile.y1; y++)
        for (int x = tile.x0; x < tile.x1; x++)
          pixel(image, x, y) = glm::vec3(stratified_pixel(scene, x, y, width, height, options.spp, ctx));
    });
    const int nx = int(std::ceil(std::sqrt(double(options.spp))));
    stats.samples = stats.pixels * nx * ((options.spp + nx - 1) / nx);
    return image;
  }
  if (options.antialias && options.aa_method == 2) return render_method2(scene, options, threads, stats, progress);
  // Pass 1: one ray through every pixel centre. Progress covers this pass alone without AA,
  // and the first half with it.
  const double pass_share = options.antialias ? 0.5 : 1.0;
  ProgressFn pass1 = progress ? ProgressFn([&](double f) { progress(f * pass_share); }) : ProgressFn();
  for_each_tile(tiles, threads, max_level, stats.trace, pass1, [&](const Tile& tile, TraceContext& ctx) {
    for (int y = tile.y0; y < tile.y1; y++)
      for (int x = tile.x0; x < tile.x1; x++) {
        pixel(image, x, y) = glm::vec3(sample_pixel(scene, x + 0.5, y + 0.5, width, height, ctx));
      }
  });
  stats.samples = stats.pixels;
  if (!options.antialias) return image;

  // Pass 2 (POV-Ray's method 1): a pixel that differs from its left or top neighbour by the
  // threshold is supersampled on an R×R grid (each sample jittered by up to jitter/R), and so is
  // that neighbour; the grid samples are averaged with the centre sample. Decisions read only
  // pass-1 values, so tiles stay independent.
  std::vector<uint8_t> refine(size_t(width) * height, 0);
  for (int y = 0; y < height; y++)
    for (int x = 0; x < width; x++) {
      const glm::vec3& c = pixel(image, x, y);
      if (x > 0 && aa_distance(c, pixel(image, x - 1, y)) >= options.aa_threshold)
        refine[size_t(y) * width + x] = refine[size_t(y) * width + x - 1] = 1;
      if (y > 0 && aa_distance(c, pixel(image, x, y - 1)) >= options.aa_threshold)
        refine[size_t(y) * width + x] = refine[size_t(y - 1) * width + x] = 1;
    }
  const int r = std::max(1, options.aa_depth);
  std::atomic<int64_t> extra{0};
  const Image centres = image;
  ProgressFn pass2 = progress ? ProgressFn([&](double f) { progress(0.5 + 0.5 * f); }) : ProgressFn();
  for_each_tile(tiles, threads, max_level, stats.trace, pass2, [&](const Tile& tile, TraceContext& ctx) {
    int64_t count = 0;
    for (int y = tile.y0; y < tile.y1; y++)
      for (int x = tile.x0; x < tile.x1; x++) {
        if (!refine[size_t(y) * width + x]) continue;
        Vec3 sum(pixel(centres, x, y));
        for (int j = 0; j < r; j++)
          for (int i = 0; i < r; i++) {
            const double px = x + (i + 0.5) / r, py = y + (j + 0.5) / r;
            sum += aa_sample(scene, px, py, options.jitter / r, width, height, ctx);
          }
        count += r * r;
        pixel(image, x, y) = glm::vec3(sum / double(r * r + 1));
      }
    extra += count;
  });
  stats.samples += extra.load();
  return image;
}

}  // namespace solidray
