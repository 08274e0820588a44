#include "render/renderer.h"

#include "render/progress.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

namespace solidray {
namespace {

constexpr int kTileSize = 32;

using Tile = PixelRect;

// The rectangle cut into kTileSize squares (smaller at its right and bottom edges), in picture
// coordinates.
std::vector<Tile> make_tiles(const PixelRect& area) {
  std::vector<Tile> tiles;
  for (int y = area.y0; y < area.y1; y += kTileSize)
    for (int x = area.x0; x < area.x1; x += kTileSize)
      tiles.push_back({x, y, std::min(x + kTileSize, area.x1), std::min(y + kTileSize, area.y1)});
  return tiles;
}

// The pixel at picture position (x, y) of an image that holds the rectangle `area`.
inline glm::vec3& at(Image& image, const PixelRect& area, int x, int y) { return pixel(image, x - area.x0, y - area.y0); }
inline const glm::vec3& at(const Image& image, const PixelRect& area, int x, int y) {
  return pixel(image, x - area.x0, y - area.y0);
}

// What a tile did, for the progress accounting (WorkMeter).
struct TileWork {
  int64_t samples = 0;  // samples traced
  int64_t decided = 0;  // pass 1: pixels whose AA decision the tile alone could make; AA pass: pixels finished
  int64_t refined = 0;  // of those, the pixels that need the AA pass (pass 1) or got it (AA pass)
};

// Called under a lock with what each tile did; may be empty.
using TileReport = std::function<void(const TileWork&)>;

// Runs work(tile, ctx) -> TileWork for every tile on `threads` workers pulling from an atomic
// counter, and reports each tile's work. Each worker has its own TraceContext; their statistics
// are summed into `stats`.
template <typename Work>
void for_each_tile(const std::vector<Tile>& tiles, int threads, int max_level, bool alpha,
                   const RadiosityCache* radiosity, TraceStats& stats, const TileReport& report, Work work) {
  std::atomic<size_t> next{0};
  std::mutex mutex;
  auto worker = [&] {
    TraceContext ctx;
    ctx.max_trace_level = max_level;
    ctx.alpha = alpha;
    ctx.radiosity.cache = radiosity;
    ctx.radiosity.final = true;
    for (size_t i; (i = next.fetch_add(1)) < tiles.size();) {
      const TileWork done = work(tiles[i], ctx);
      if (report) {
        std::lock_guard<std::mutex> lock(mutex);
        report(done);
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

// The reports of pass 1 (or of a render with one pass) and of the AA pass into the meter, each
// followed by the fraction done; empty without a progress function.
TileReport pass1_report(const ProgressFn& progress, WorkMeter& meter) {
  if (!progress) return {};
  return [&progress, &meter](const TileWork& w) {
    meter.add_pass1(w.samples, w.decided, w.refined);
    progress(meter.fraction());
  };
}
TileReport pass2_report(const ProgressFn& progress, WorkMeter& meter) {
  if (!progress) return {};
  return [&progress, &meter](const TileWork& w) {
    meter.add_pass2(w.decided, w.refined, w.samples);
    progress(meter.fraction());
  };
}

int64_t tile_area(const Tile& t) { return int64_t(t.x1 - t.x0) * (t.y1 - t.y0); }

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

// A hash of an image position quantised finely (1/1021 and 1/1019 of a pixel): the same position
// hashes the same in every tile, thread and run.
uint32_t position_hash(double px, double py) {
  const uint32_t ix = uint32_t(int64_t(std::floor(px * 1021.0)));
  const uint32_t iy = uint32_t(int64_t(std::floor(py * 1019.0)));
  return hash32(ix * 73856093u ^ hash32(iy * 19349663u + 0x9e3779b9u));
}

// POV-Ray's TraceRayWithFocalBlur for the sample at image position (px, py): rays from points of
// the lens grid (each jittered), each through a point of the pixel's area, traced in rounds; after
// each round the samples stop once there are blur_samples_min of them and the variance of their
// mean is below the threshold in every channel, or at blur_samples. Sub-pixel positions and lens
// jitter are hashes of the position and the sample number (POV-Ray uses hash tables of its own),
// so a render is reproducible.
Vec3 focal_blur_sample(const RenderScene& scene, double px, double py, int width, int height, TraceContext& ctx) {
  const FocalBlur& b = *scene.camera.blur;
  const uint32_t seed = position_hash(px, py);
  glm::dvec4 s1(0.0), s2(0.0);  // sums of colour and transmittance, and of their squares
  int nr = 0;
  size_t level = 0;
  do {
    const int round = level < b.rounds.size() ? b.rounds[level++] : 4;
    for (int i = 0; i < round && nr < b.samples_max; i++, nr++) {
      const uint32_t h = hash32(seed ^ hash32(uint32_t(nr) * 0x9e3779b9u + 0x632be5abu));
      const double dx = unit_from_hash(h) - 0.5, dy = unit_from_hash(hash32(h ^ 0x85ebca6bu)) - 0.5;
      const double jx = unit_from_hash(hash32(h ^ 0xc2b2ae35u)) - 0.5, jy = unit_from_hash(hash32(h ^ 0x27d4eb2fu)) - 0.5;
      const glm::dvec2 lens = b.grid[size_t(nr)] + 2.0 * b.max_jitter * glm::dvec2(jx, jy);
      Ray ray;
      glm::dvec4 c(0.0);
      if (camera_ray(scene.camera, px + dx, py + dy, width, height, ray, &lens))
        c = glm::dvec4(trace_camera_ray(scene, ray, ctx), ctx.transmittance);
      s1 += c;
      s2 += c * c;
    }
    const double n = nr;
    const glm::dvec4 variance = (s2 / n - (s1 / n) * (s1 / n)) / n;
    const double bound = b.threshold[size_t(nr - 1)];
    if (nr >= b.samples_min && variance.x < bound && variance.y < bound && variance.z < bound && variance.w < bound)
      break;
  } while (nr < b.samples_max);
  ctx.transmittance = s1.w / nr;
  return Vec3(s1) / double(nr);
}

// A mesh_camera's sample (POV-Ray's TracePixel): the mean of the rays its faces give; with none,
// black and fully transparent.
Vec3 mesh_camera_sample(const RenderScene& scene, double px, double py, int width, int height, TraceContext& ctx) {
  Vec3 sum(0.0);
  double transmittance = 0.0;
  int traced = 0;
  for (int n = 0; n < scene.camera.mesh->rays_per_pixel; n++) {
    Ray ray;
    if (!mesh_camera_ray(scene.camera, px, py, width, height, n, ray)) continue;
    sum += trace_camera_ray(scene, ray, ctx);
    transmittance += ctx.transmittance;
    traced++;
  }
  ctx.transmittance = traced > 0 ? transmittance / traced : 1.0;
  return traced > 0 ? sum / double(traced) : Vec3(0.0);
}

// Radiance through image position (px, py); black where the projection has no ray.
Vec3 sample_pixel(const RenderScene& scene, double px, double py, int width, int height, TraceContext& ctx) {
  if (scene.camera.mesh) return mesh_camera_sample(scene, px, py, width, height, ctx);
  if (scene.camera.blur) return focal_blur_sample(scene, px, py, width, height, ctx);
  Ray ray;
  if (!camera_ray(scene.camera, px, py, width, height, ray)) {
    ctx.transmittance = 0.0;
    return Vec3(0.0);
  }
  return trace_camera_ray(scene, ray, ctx);
}

// A sample's colour and alpha (1 - the transmittance its ray left in ctx), in single precision.
glm::vec4 with_alpha(const Vec3& c, const TraceContext& ctx) { return glm::vec4(glm::vec3(c), float(1.0 - ctx.transmittance)); }

// Stores a colour and alpha at picture position (x, y) of an image holding `area`; the alpha only
// when the image keeps one.
void store(Image& image, const PixelRect& area, int x, int y, const glm::vec4& c) {
  at(image, area, x, y) = glm::vec3(c);
  if (!image.alpha.empty()) image.alpha[size_t(y - area.y0) * image.width + (x - area.x0)] = c.w;
}
glm::vec4 load(const Image& image, const PixelRect& area, int x, int y) {
  const float a = image.alpha.empty() ? 1.0f : image.alpha[size_t(y - area.y0) * image.width + (x - area.x0)];
  return glm::vec4(at(image, area, x, y), a);
}

// An image of the given size, with an alpha channel when the options ask for one.
Image make_output_image(int width, int height, const RenderOptions& options) {
  Image image = make_image(width, height);
  if (options.alpha) image.alpha.assign(size_t(width) * height, 1.0f);
  return image;
}

// AA jitter for an image position, in [-0.5, 0.5)² (POV-Ray's Jitter2d idea with a hash of our
// own): a pure function of the quantised position, so the same sample jitters the same way in
// every tile, thread and run.
glm::dvec2 jitter2d(double px, double py) {
  const uint32_t h = position_hash(px, py);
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

// Method 2's test of a square: any two of its corners differ by the threshold (6 pairs).
bool corners_differ(const glm::vec3& c00, const glm::vec3& c02, const glm::vec3& c20, const glm::vec3& c22, double t) {
  return aa_distance(c00, c02) >= t || aa_distance(c00, c20) >= t || aa_distance(c00, c22) >= t ||
         aa_distance(c02, c20) >= t || aa_distance(c02, c22) >= t || aa_distance(c20, c22) >= t;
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
  std::vector<glm::vec4> colors;  // colour and alpha
  std::vector<uint8_t> sampled;
  int64_t samples = 0;

  void set(int bx, int by, const glm::vec4& c) {
    colors[size_t(by) * size + bx] = c;
    sampled[size_t(by) * size + bx] = 1;
  }
  // The sample at buffer (bx, by), image position (px, py), traced on first use.
  const glm::vec4& at(int bx, int by, double px, double py) {
    const size_t i = size_t(by) * size + bx;
    if (!sampled[i]) {
      const Vec3 c = aa_sample(scene, px, py, jitter_scale, options.width, options.height, ctx);
      set(bx, by, with_alpha(c, ctx));
      samples++;
    }
    return colors[i];
  }
  // (cx, cy): image position of the square's centre, d its half size; (bx, by) its corner in the
  // buffer and bstep its size there.
  glm::vec4 subdivide(double cx, double cy, double d, int bx, int by, int bstep, int level) {
    const glm::vec3 c00 = colors[size_t(by) * size + bx], c02 = colors[size_t(by + bstep) * size + bx];
    const glm::vec3 c20 = colors[size_t(by) * size + bx + bstep], c22 = colors[size_t(by + bstep) * size + bx + bstep];
    if (level > 0 && corners_differ(c00, c02, c20, c22, options.aa_threshold)) {
      const int h = bstep / 2;
      // POV-Ray's order: left, top, right, bottom midpoints, then the centre.
      at(bx, by + h, cx - d, cy);
      at(bx + h, by, cx, cy - d);
      at(bx + bstep, by + h, cx + d, cy);
      at(bx + h, by + bstep, cx, cy + d);
      at(bx + h, by + h, cx, cy);
      const double d2 = d * 0.5;
      const glm::vec4 r00 = subdivide(cx - d2, cy - d2, d2, bx, by, h, level - 1);
      const glm::vec4 r01 = subdivide(cx - d2, cy + d2, d2, bx, by + h, h, level - 1);
      const glm::vec4 r10 = subdivide(cx + d2, cy - d2, d2, bx + h, by, h, level - 1);
      const glm::vec4 r11 = subdivide(cx + d2, cy + d2, d2, bx + h, by + h, h, level - 1);
      return (r00 + r01 + r10 + r11) / 4.0f;
    }
    const size_t i00 = size_t(by) * size + bx, i02 = size_t(by + bstep) * size + bx;
    return (colors[i00] + colors[i02] + colors[i00 + bstep] + colors[i02 + bstep]) / 4.0f;
  }
};

// Method 2's pixels in `pixels` (picture coordinates) whose corners differ: the pixels it refines.
int64_t method2_refined(const PixelRect& pixels, double t, const std::function<glm::vec4&(int, int)>& corner) {
  int64_t refined = 0;
  for (int y = pixels.y0; y < pixels.y1; y++)
    for (int x = pixels.x0; x < pixels.x1; x++)
      refined += corners_differ(corner(x, y), corner(x, y + 1), corner(x + 1, y), corner(x + 1, y + 1), t);
  return refined;
}

// Method 2 over the area: every pixel corner traced once (corners are shared, and no decision
// reads anything but the pixel's own corners, so a region needs only its own corners), then each
// pixel subdivided on its own. Progress counts samples: a pixel refined costs what the refined
// ones so far cost (before any, 5 per level of subdivision).
Image render_method2(const RenderScene& scene, const RenderOptions& options, const PixelRect& area, int threads,
                     const RadiosityCache* radiosity, RenderStats& stats, const ProgressFn& progress) {
  const int width = options.width, height = options.height;
  const int cw = area.x1 - area.x0 + 1, ch = area.y1 - area.y0 + 1;
  const int r = std::max(1, options.aa_depth);
  const double t = options.aa_threshold;
  std::vector<glm::vec4> corners(size_t(cw) * ch);
  const std::function<glm::vec4&(int, int)> corner = [&](int x, int y) -> glm::vec4& {
    return corners[size_t(y - area.y0) * cw + (x - area.x0)];
  };
  WorkMeter meter(int64_t(cw) * ch, r > 1 ? rect_area(area) : 0, 5.0 * (r - 1));
  for_each_tile(make_tiles({area.x0, area.y0, area.x1 + 1, area.y1 + 1}), threads, options.max_trace_level,
                options.alpha, radiosity, stats.trace, pass1_report(progress, meter),
                [&](const Tile& tile, TraceContext& ctx) {
                  for (int y = tile.y0; y < tile.y1; y++)
                    for (int x = tile.x0; x < tile.x1; x++) {
                      const Vec3 c = sample_pixel(scene, x, y, width, height, ctx);
                      corner(x, y) = with_alpha(c, ctx);
                    }
                  TileWork done{tile_area(tile), 0, 0};
                  // The pixels whose four corners this tile traced, for the estimate.
                  const PixelRect inner{tile.x0, tile.y0, std::min(tile.x1, area.x1) - 1, std::min(tile.y1, area.y1) - 1};
                  if (progress && r > 1) done.decided = rect_area(inner), done.refined = method2_refined(inner, t, corner);
                  return done;
                });
  stats.samples = int64_t(cw) * ch;
  if (progress) {
    meter.start_pass2(r > 1 ? method2_refined(area, t, corner) : 0);
    progress(meter.fraction());
  }
  const int sub = 1 << r;
  const double jitter_scale = options.jitter / double(sub + 1);
  Image image = make_output_image(area.x1 - area.x0, area.y1 - area.y0, options);
  std::atomic<int64_t> extra{0};
  for_each_tile(make_tiles(area), threads, options.max_trace_level, options.alpha, radiosity, stats.trace,
                pass2_report(progress, meter), [&](const Tile& tile, TraceContext& ctx) {
                  Subdivider s{scene, options, jitter_scale, ctx, sub + 1, {}, {}, 0};
                  s.colors.resize(size_t(s.size) * s.size);
                  TileWork done{0, tile_area(tile), 0};
                  for (int y = tile.y0; y < tile.y1; y++)
                    for (int x = tile.x0; x < tile.x1; x++) {
                      s.sampled.assign(size_t(s.size) * s.size, 0);
                      s.set(0, 0, corner(x, y));
                      s.set(0, sub, corner(x, y + 1));
                      s.set(sub, 0, corner(x + 1, y));
                      s.set(sub, sub, corner(x + 1, y + 1));
                      const int64_t before = s.samples;
                      store(image, area, x, y, s.subdivide(x + 0.5, y + 0.5, 0.5, 0, 0, sub, r - 1));
                      done.refined += s.samples > before;
                    }
                  done.samples = s.samples;
                  extra += s.samples;
                  return done;
                });
  stats.samples += extra.load();
  return image;
}

// Stratified supersampling: an nx × ny grid of cells covering the pixel (nx·ny ≥ spp), one
// jittered sample in each; the jitter depends only on the pixel and the cell.
glm::vec4 stratified_pixel(const RenderScene& scene, int x, int y, int width, int height, int spp, TraceContext& ctx) {
  const int nx = int(std::ceil(std::sqrt(double(spp))));
  const int ny = (spp + nx - 1) / nx;
  glm::dvec4 sum(0.0);
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) {
      const uint32_t h = hash32(uint32_t(x) * 73856093u ^ uint32_t(y) * 19349663u ^ uint32_t(j * nx + i) * 83492791u);
      const double jx = unit_from_hash(h), jy = unit_from_hash(hash32(h));
      const Vec3 c = sample_pixel(scene, x + (i + jx) / nx, y + (j + jy) / ny, width, height, ctx);
      sum += glm::dvec4(c, 1.0 - ctx.transmittance);
    }
  return glm::vec4(sum / double(nx * ny));
}

// POV-Ray's method 1 decision for pixel (x, y): it differs by the threshold from its left or top
// neighbour, or its right or bottom neighbour differs from it (that neighbour then refines both).
// It reads only pass-1 centres, of the pixel and its four neighbours: a region needs a one-pixel
// apron, and then decides exactly as the whole picture does.
bool needs_refining(const Image& centres, const PixelRect& apron, int x, int y, int width, int height, double t) {
  const glm::vec3& c = at(centres, apron, x, y);
  return (x > 0 && aa_distance(c, at(centres, apron, x - 1, y)) >= t) ||
         (y > 0 && aa_distance(c, at(centres, apron, x, y - 1)) >= t) ||
         (x + 1 < width && aa_distance(at(centres, apron, x + 1, y), c) >= t) ||
         (y + 1 < height && aa_distance(at(centres, apron, x, y + 1), c) >= t);
}

// Colours kept premultiplied by alpha while rendering (as POV-Ray does), divided by it for the file,
// which stores them straight as PNG asks.
Image unpremultiplied(Image image) {
  for (size_t i = 0; i < image.alpha.size(); i++)
    if (image.alpha[i] > 0.0f) image.pixels[i] /= image.alpha[i];
  return image;
}

// Pass 1: one ray through every pixel centre of the area, and with AA of a one-pixel apron around
// it (clipped to the picture) that method 1's decisions read. Then, with AA, POV-Ray's method 1: a
// pixel that differs from a neighbour by the threshold is supersampled on an R×R grid (each sample
// jittered by up to jitter/R); the grid samples are averaged with the centre sample. Decisions
// read only pass-1 values, so tiles stay independent. Progress counts samples: during pass 1 the
// AA pass is estimated from the decisions tiles can make alone, then counted exactly.
Image render_method1(const RenderScene& scene, const RenderOptions& options, const PixelRect& area, int threads,
                     const RadiosityCache* radiosity, RenderStats& stats, const ProgressFn& progress) {
  const int width = options.width, height = options.height, max_level = options.max_trace_level;
  const int r = std::max(1, options.aa_depth);
  const double t = options.aa_threshold;
  const PixelRect apron = options.antialias ? PixelRect{std::max(0, area.x0 - 1), std::max(0, area.y0 - 1),
                                                        std::min(width, area.x1 + 1), std::min(height, area.y1 + 1)}
                                            : area;
  Image centres = make_output_image(apron.x1 - apron.x0, apron.y1 - apron.y0, options);
  WorkMeter meter(rect_area(apron), options.antialias ? rect_area(area) : 0, double(r * r));
  for_each_tile(make_tiles(apron), threads, max_level, options.alpha, radiosity, stats.trace,
                pass1_report(progress, meter), [&](const Tile& tile, TraceContext& ctx) {
                  for (int y = tile.y0; y < tile.y1; y++)
                    for (int x = tile.x0; x < tile.x1; x++) {
                      const Vec3 c = sample_pixel(scene, x + 0.5, y + 0.5, width, height, ctx);
                      store(centres, apron, x, y, with_alpha(c, ctx));
                    }
                  TileWork done{tile_area(tile), 0, 0};
                  if (progress && options.antialias)  // the pixels whose four neighbours are in the tile
                    for (int y = tile.y0 + 1; y < tile.y1 - 1; y++)
                      for (int x = tile.x0 + 1; x < tile.x1 - 1; x++) {
                        done.decided++;
                        done.refined += needs_refining(centres, apron, x, y, width, height, t);
                      }
                  return done;
                });
  stats.samples = rect_area(apron);
  if (!options.antialias) return centres;

  // The decisions first (in tiles, as the passes), so that the AA pass's work is known.
  std::vector<uint8_t> refine(size_t(rect_area(area)));
  std::atomic<int64_t> refined{0};
  for_each_tile(make_tiles(area), threads, max_level, options.alpha, radiosity, stats.trace, {},
                [&](const Tile& tile, TraceContext&) {
                  int64_t count = 0;
                  for (int y = tile.y0; y < tile.y1; y++)
                    for (int x = tile.x0; x < tile.x1; x++) {
                      const bool need = needs_refining(centres, apron, x, y, width, height, t);
                      refine[size_t(y - area.y0) * (area.x1 - area.x0) + (x - area.x0)] = need;
                      count += need;
                    }
                  refined += count;
                  return TileWork{};
                });
  if (progress) {
    meter.start_pass2(refined.load());
    progress(meter.fraction());
  }
  Image image = make_output_image(area.x1 - area.x0, area.y1 - area.y0, options);
  for_each_tile(make_tiles(area), threads, max_level, options.alpha, radiosity, stats.trace,
                pass2_report(progress, meter), [&](const Tile& tile, TraceContext& ctx) {
                  TileWork done{0, tile_area(tile), 0};
                  for (int y = tile.y0; y < tile.y1; y++)
                    for (int x = tile.x0; x < tile.x1; x++) {
                      const glm::vec4 centre = load(centres, apron, x, y);
                      if (!refine[size_t(y - area.y0) * (area.x1 - area.x0) + (x - area.x0)]) {
                        store(image, area, x, y, centre);
                        continue;
                      }
                      glm::dvec4 sum(centre);
                      for (int j = 0; j < r; j++)
                        for (int i = 0; i < r; i++) {
                          const double px = x + (i + 0.5) / r, py = y + (j + 0.5) / r;
                          const Vec3 c = aa_sample(scene, px, py, options.jitter / r, width, height, ctx);
                          sum += glm::dvec4(c, 1.0 - ctx.transmittance);
                        }
                      done.refined++;
                      done.samples += r * r;
                      store(image, area, x, y, glm::vec4(sum / double(r * r + 1)));
                    }
                  return done;
                });
  stats.samples += r * r * refined.load();
  return image;
}

}  // namespace

PixelRect render_area(const RenderOptions& options) {
  return rect_area(options.region) > 0 ? options.region : PixelRect{0, 0, options.width, options.height};
}

uint64_t render_memory(const RenderOptions& options) {
  const PixelRect area = render_area(options);
  const uint64_t w = uint64_t(area.x1 - area.x0), h = uint64_t(area.y1 - area.y0);
  constexpr uint64_t kPixel = sizeof(glm::vec3);
  // The image itself and the writer's copy (at most float RGB); AA adds the centres (an apron
  // larger) or the corners (one row and column more).
  uint64_t bytes = 2 * w * h * kPixel;
  if (options.antialias && options.spp == 0) bytes += (w + 2) * (h + 2) * kPixel;
  return bytes;
}

Image render_image(const RenderScene& scene, const RenderOptions& options, RenderStats& stats,
                   const ProgressFn& progress) {
  const int width = options.width, height = options.height;
  const int threads = options.threads > 0 ? options.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  const int max_level = options.max_trace_level;
  const PixelRect area = render_area(options);
  stats = RenderStats{};
  stats.threads = threads;
  stats.pixels = rect_area(area);
  // Radiosity's pretrace runs over the whole picture, whatever the region, so that every piece
  // of a picture reads the same cache.
  std::optional<RadiosityCache> cache;
  if (scene.desc.settings.radiosity.enabled)
    cache = radiosity_pretrace(scene, width, height, threads, max_level, stats.trace);
  const RadiosityCache* radiosity = cache ? &*cache : nullptr;


  if (options.spp > 0) {
    Image image = make_output_image(area.x1 - area.x0, area.y1 - area.y0, options);
    const int nx = int(std::ceil(std::sqrt(double(options.spp))));
    const int per_pixel = nx * ((options.spp + nx - 1) / nx);
    WorkMeter meter(stats.pixels * per_pixel, 0, 0.0);
    for_each_tile(make_tiles(area), threads, max_level, options.alpha, radiosity, stats.trace,
                  pass1_report(progress, meter), [&](const Tile& tile, TraceContext& ctx) {
                    for (int y = tile.y0; y < tile.y1; y++)
                      for (int x = tile.x0; x < tile.x1; x++)
                        store(image, area, x, y, stratified_pixel(scene, x, y, width, height, options.spp, ctx));
                    return TileWork{tile_area(tile) * per_pixel, 0, 0};
                  });
    stats.samples = stats.pixels * per_pixel;
    return unpremultiplied(std::move(image));
  }
  if (options.antialias && options.aa_method == 2)
    return unpremultiplied(render_method2(scene, options, area, threads, radiosity, stats, progress));
  return unpremultiplied(render_method1(scene, options, area, threads, radiosity, stats, progress));
}

}  // namespace solidray
