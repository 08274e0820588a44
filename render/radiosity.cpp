#include "render/radiosity.h"

#include "render/camera.h"
#include "render/trace.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>

namespace solidray {
namespace {

// POV-Ray's radiosity constants (radiosity.cpp): points closer than this are the same point, a
// direction within this of +y or -y uses the direction table as it is, and old samples this far
// in front of the new point (as a cosine) still count, with a falling weight.
constexpr double kSamePoint = 1e-6;
constexpr double kRadEpsilon = 1e-3;
constexpr double kInFrontLimit = -0.05;
// Queries with a small pixel weight accept more error: error_bound + (kWeightOffset - weight).
constexpr double kWeightOffset = 0.25;
constexpr int kLeafSize = 4;
// Pretrace tiles: the size of POV-Ray's render blocks.
constexpr int kPretraceTile = 32;

// The k-th point of the radical-inverse (Halton) sequence in base b, k counted from 1.
double radical_inverse(uint32_t k, uint32_t b) {
  double h = 0.0, q = 1.0 / b;
  for (; k > 0; k /= b, q /= b) h += (k % b) * q;
  return h;
}

// Direction i of the cosine-weighted sequence about +y: POV-Ray 3.7 uses a 2-D Halton sequence in
// bases 2 and 3, radius sqrt(h2) and angle 2π·h3 on the unit disc, lifted to the hemisphere
// (randomsequences.cpp, used whenever the pool is 1600 or larger, as by default). For smaller
// pools POV-Ray reads an old table instead; solidray uses the same Halton sequence for those.
Vec3 cosine_direction(uint32_t i) {
  const double r = std::sqrt(radical_inverse(i + 1, 2));
  const double theta = 2.0 * kPi * radical_inverse(i + 1, 3);
  const double x = r * std::cos(theta), z = r * std::sin(theta);
  return {x, std::sqrt(std::max(0.0, 1.0 - x * x - z * z)), z};
}

// The directions a gather sends, about a normal frame, skipping those below the raw normal
// (POV-Ray's SampleDirectionGenerator).
struct DirectionSequence {
  uint32_t& next;  // position in the cyclic sequence, shared by all gathers of a depth
  uint32_t pool;   // the sequence's length
  size_t remaining = 0;
  bool raw_mode = false;
  Vec3 raw{0.0}, fx{0.0}, fy{0.0}, fz{0.0};

  void start(int count, const Vec3& raw_normal, const Vec3& layer_normal, bool use_raw) {
    remaining = use_raw ? pool : std::min<size_t>(size_t(count) * 5, pool);
    raw_mode = use_raw;
    raw = raw_normal;
    fy = use_raw ? raw_normal : layer_normal;
    const Vec3 off = std::abs(fy.z) > 0.9 ? Vec3(0, 1, 0) : Vec3(0, 0, 1);
    fx = glm::normalize(glm::cross(fy, off));
    fz = glm::normalize(glm::cross(fx, fy));
  }
  bool get(Vec3& dir) {
    double ok = -1.0;
    while (remaining > 0 && ok <= 0.0) {
      const Vec3 v = cosine_direction(next % pool);
      next = (next + 1) % pool;
      if (fy.y > 1.0 - kRadEpsilon)
        dir = v;
      else if (fy.y < -1.0 + kRadEpsilon)
        dir = -v;
      else
        dir = fx * v.x + fy * v.y + fz * v.z;
      ok = raw_mode ? 1.0 : glm::dot(dir, raw);
      remaining--;
    }
    return ok > 0.0;
  }
};

double greyscale(const Vec3& c) { return 0.297 * c.r + 0.589 * c.g + 0.114 * c.b; }

// What the bounce depth changes (POV-Ray's GetRecursionSettings): fewer rays and a looser
// error bound and reuse range the deeper the bounce.
struct DepthSettings {
  int rays = 0;
  int reuse_count = 0;
  double error_factor = 1.0;
  double min_reuse = 0.0, max_reuse = 0.0;
  int trace_level = 0;
};

DepthSettings depth_settings(const RadiositySettings& s, int depth) {
  DepthSettings d;
  const double scale = std::ldexp(1.0, depth);  // exact powers of two, without pow per query
  d.rays = std::max(5, int(s.count * std::ldexp(1.0, -depth)));
  d.reuse_count = depth == 0 ? s.nearest_count : depth == 1 ? std::min(2, s.nearest_count) : 1;
  d.error_factor = scale;
  d.min_reuse = s.minimum_reuse * scale;
  d.max_reuse = s.maximum_reuse * scale;
  d.trace_level = int(1.5 * (depth + 1));
  return d;
}

// Sums of the reusable samples near a point (POV-Ray's AverageNearBlock over its octree).
struct Gathered {
  Vec3 weighted{0.0};
  double weights = 0.0;
};

[[gnu::always_inline]] inline void weigh_sample(const RadiositySample& b, const Vec3& p, const Vec3& n, double bound, bool smooth,
                  Gathered& g) {
  const Vec3 delta = p - b.point;
  const double square = glm::dot(delta, delta);
  const double quick = b.harmonic_mean * bound;
  if (square >= quick * quick) return;
  const double dist = std::sqrt(square);
  double ri = b.harmonic_mean;
  Vec3 unit(0.0);
  const bool apart = dist > kSamePoint;
  if (apart) {
    unit = delta / dist;
    // Towards the nearest surface the sample saw, its reach shrinks to that distance.
    const double c = glm::dot(b.to_nearest, unit);
    if (c > 0.0) ri = c * b.nearest + (1.0 - c) * ri;
  }
  if (dist >= ri * bound) return;
  const double error = dist / ri + 2.0 * std::sqrt(std::abs(1.0 - glm::dot(n, b.normal)));
  if (error >= bound) return;
  // How far the sample lies in front of p (a cosine); only its sign matters when not behind.
  double in_front = 1.0;
  if (apart) {
    const Vec3 half = n + b.normal;
    in_front = glm::dot(unit, half);
    if (in_front < 0.0) in_front /= glm::length(half);
  }
  if (in_front <= kInFrontLimit) return;
  double w = error / bound;
  if (!smooth)
    w = 1.0 - w;
  else
    w = w < 0.5 ? 1.0 - (w * 2.0) * (w * 2.0) / 2.0 : ((1.0 - w) * 2.0) * ((1.0 - w) * 2.0) / 2.0;
  if (in_front < 0.0) w *= 1.0 - in_front / kInFrontLimit;
  if (w <= kRadEpsilon) return;
  w *= b.quality;
  g.weighted += b.illuminance * w;
  g.weights += w;
}

// The memo of the depth-0 cell holding p, made anew when its slot held another cell or an older
// cache; null for deeper bounces and where p is too far out for cell numbers (then the tree is
// asked directly).
const RadiosityMemo* memo_for(RadiosityThread& rt, const Vec3& p, int depth, double bound) {
  const RadiosityCache& cache = *rt.cache;
  const double h = cache.cell_size(depth);
  if (depth != 0 || !(h > 0.0)) return nullptr;
  int64_t cell[3];
  for (int a = 0; a < 3; a++) {
    const double c = std::floor(p[a] / h);
    if (!(std::abs(c) < 1e15)) return nullptr;
    cell[a] = int64_t(c);
  }
  const uint64_t hash = (uint64_t(cell[0]) * 73856093u) ^ (uint64_t(cell[1]) * 19349663u) ^ (uint64_t(cell[2]) * 83492791u);
  uint64_t bound_bits;
  std::memcpy(&bound_bits, &bound, sizeof bound_bits);
  RadiosityMemo& m = rt.memo[(hash ^ (bound_bits >> 20)) % RadiosityThread::kMemoSlots];
  if (m.generation == cache.generation() && std::equal(cell, cell + 3, m.cell) && m.bound == bound) return &m;
  m.generation = cache.generation();
  m.bound = bound;
  std::copy(cell, cell + 3, m.cell);
  // The cell's box, padded against the rounding of p / h.
  const Vec3 lo(double(cell[0]) * h, double(cell[1]) * h, double(cell[2]) * h);
  const double pad = 1e-6 * h;
  cache.collect(Aabb{lo - Vec3(pad), lo + Vec3(h + pad)}, depth, bound, m.candidates);
  return &m;
}

// POV-Ray's FindReusableBlock: the weighted mean of the usable samples (cache and own).
Gathered find_reusable(RadiosityThread& rt, const Vec3& p, const Vec3& n, double bound, int depth) {
  Gathered g;
  const bool smooth = rt.final && depth == 0;  // the final render's top level blends smoothly
  // A sample counts only while 2·sqrt(1 - n·normal) < bound: others are skipped before weighing.
  const double min_dot = 1.0 - bound * bound / 4.0 - 1e-9;
  if (const RadiosityMemo* m = memo_for(rt, p, depth, bound)) {
    for (int i : m->candidates) {
      const RadiositySample& b = rt.cache->at(depth, i);
      const Vec3 delta = p - b.point;
      const double quick = b.harmonic_mean * bound;
      if (glm::dot(delta, delta) >= quick * quick || glm::dot(n, b.normal) <= min_dot) continue;
      weigh_sample(b, p, n, bound, smooth, g);
    }
  } else {
    rt.cache->for_each_near(p, n, min_dot, depth,
                            [&](const RadiositySample& b) { weigh_sample(b, p, n, bound, smooth, g); });
  }
  for (const RadiositySample& b : rt.local)
    if (b.depth == depth) weigh_sample(b, p, n, bound, smooth, g);
  return g;
}

// POV-Ray's GatherLight: rays over the hemisphere, their mean colour, and a new cache sample
// when the hits are not suspiciously close. Returns the gather's quality.
double gather_light(const RadiositySettings& s, RadiosityThread& rt, SampleTracer& tracer, const Vec3& p,
                    const Vec3& raw_normal, const Vec3& layer_normal, double to_eye, int max_trace_level,
                    Vec3& illuminance) {
  const int depth = rt.depth;
  const DepthSettings d = depth_settings(s, depth);
  const double reuse_min = to_eye * d.min_reuse;
  const double reuse_max = to_eye * d.max_reuse;
  const int max_level = std::max(max_trace_level, d.trace_level + 1);
  const double weight = std::max(s.adc_bailout + 1e-10, std::pow(0.5 * s.brightness, depth + 1));
  const double saved_quality = rt.quality;

  const uint32_t pool = uint32_t(std::max(1, s.direction_pool));
  int count = std::min<int>(d.rays, int(pool));
  bool use_raw = glm::length(raw_normal - layer_normal) < 1e-10;
  DirectionSequence seq{rt.next_direction[depth], pool};
  seq.start(count, raw_normal, layer_normal, use_raw);
  Vec3 sum(0.0), nearest_dir(0.0);
  double quality_sum = 0.0, inverse_sum = 0.0, nearest = kInfinity;
  int ok = 0, ok_raw = 0;
  for (int i = 0; i < count; i++) {
    Vec3 dir;
    bool got = seq.get(dir);
    if (!got && !use_raw) {
      use_raw = true;  // out of directions above the raw normal: go on about it
      seq.start(count, raw_normal, layer_normal, true);
      got = seq.get(dir);
    }
    if (!got) break;
    ok++;
    if (use_raw) ok_raw++;
    rt.quality = 1.0;
    rt.depth = depth + 1;
    double distance;
    Vec3 c = tracer.trace_sample(Ray{p, dir}, d.trace_level, max_level, weight, s.adc_bailout, distance);
    rt.depth = depth;
    const double quality = rt.quality;
    // Each sample's brightness is limited by max_sample, against splotches from bright objects.
    const double brightest = std::max({c.r, c.g, c.b});
    if (s.max_sample > 0.0 && brightest > s.max_sample) c *= s.max_sample / brightest;
    quality_sum += quality;
    sum += c * quality;
    if (distance < nearest) {
      nearest = distance;
      nearest_dir = dir;
    }
    inverse_sum += 1.0 / distance;
  }
  illuminance = quality_sum == 0.0 ? sum : sum / quality_sum;
  const double gather_quality = ok > 0 ? quality_sum / ok : 0.0;
  double mean = inverse_sum > 0.0 ? ok / inverse_sum : kInfinity;
  // Keep it unless the nearest hit was so close that the rays may have met two surfaces at once.
  if (ok > 0 && nearest > reuse_max * 1e-4) {
    mean = std::clamp(mean, reuse_min, reuse_max);
    RadiositySample b;
    b.point = p;
    b.normal = ok_raw > ok - ok_raw ? raw_normal : layer_normal;
    b.to_nearest = nearest_dir;
    b.illuminance = illuminance;
    b.harmonic_mean = float(mean);  // POV-Ray stores these in single precision
    b.nearest = float(std::isfinite(nearest) ? nearest : 1e30);
    b.quality = float(gather_quality);
    b.depth = depth;
    rt.local.push_back(b);
  }
  rt.quality = std::max(saved_quality, gather_quality);
  return gather_quality;
}

// The error bound a pass works with: error_bound, lowered by low_error_factor in the pretrace.
double pass_error_bound(const RadiositySettings& s, bool final) {
  return final ? s.error_bound : s.error_bound * s.low_error_factor;
}

}  // namespace

void RadiosityCache::add(const std::vector<RadiositySample>& samples, double reach) {
  samples_.insert(samples_.end(), samples.begin(), samples.end());
  reach_ = reach;
  generation_++;
  for (int depth = 0; depth < kMaxRadiosityDepth; depth++) {
    tree_[depth].clear();
    nodes_[depth].clear();
  }
  for (const RadiositySample& sample : samples_) tree_[sample.depth].push_back(sample);
  for (int depth = 0; depth < kMaxRadiosityDepth; depth++) {
    cell_[depth] = 0.0;
    if (tree_[depth].empty()) continue;
    build(depth, 0, int(tree_[depth].size()));
    // Memo cells a quarter of the median reach: a cell's candidates are then not many more than
    // the samples a point in it can use.
    std::vector<double> radii;
    for (const RadiositySample& sample : tree_[depth]) radii.push_back(sample.harmonic_mean);
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    cell_[depth] = radii[radii.size() / 2] * reach_ * std::ldexp(1.0, depth) / 4.0;
  }
}

// Builds the node over tree_[depth][lo, hi) and returns its index. A node's box holds its
// samples' spheres of reach, its normal box their normals. The split is at the median: of the
// normals' widest component while they spread more than kNormalSpread (so a room's walls part
// first, and a query skips the walls that face elsewhere), else of the points' longest axis.
int RadiosityCache::build(int depth, int lo, int hi) {
  constexpr double kNormalSpread = 0.5;
  std::vector<Node>& nodes = nodes_[depth];
  std::vector<RadiositySample>& tree = tree_[depth];
  const int index = int(nodes.size());
  nodes.push_back({});
  Aabb box, centres, normals;
  const double scale = reach_ * std::ldexp(1.0, depth);
  for (int i = lo; i < hi; i++) {
    const RadiositySample& s = tree[i];
    const double r = s.harmonic_mean * scale;
    box = merge(box, Aabb{s.point - Vec3(r), s.point + Vec3(r)});
    centres = merge(centres, s.point);
    normals = merge(normals, s.normal);
  }
  nodes[index].box = box;
  nodes[index].normals = normals;
  if (hi - lo <= kLeafSize) {
    nodes[index].first = lo;
    nodes[index].count = hi - lo;
    return index;
  }
  auto widest = [](const Vec3& e) { return e.x >= e.y && e.x >= e.z ? 0 : e.y >= e.z ? 1 : 2; };
  const Vec3 spread = normals.hi - normals.lo;
  const int normal_axis = widest(spread);
  const bool by_normal = spread[normal_axis] > kNormalSpread;
  const int axis = by_normal ? normal_axis : widest(centres.hi - centres.lo);
  const int mid = (lo + hi) / 2;
  // Ties keep the order the samples were added (stable_sort), so the tree does not depend on
  // the standard library's selection.
  auto key = [&](const RadiositySample& s) { return by_normal ? s.normal[axis] : s.point[axis]; };
  std::stable_sort(tree.begin() + lo, tree.begin() + hi, [&](const RadiositySample& a, const RadiositySample& b) {
    return key(a) < key(b);
  });
  build(depth, lo, mid);
  const int right = build(depth, mid, hi);
  nodes[index].first = right;
  return index;
}

void RadiosityCache::collect(const Aabb& cell, int depth, double bound, std::vector<int>& out) const {
  out.clear();
  const std::vector<Node>& nodes = nodes_[depth];
  if (nodes.empty()) return;
  const double scale = bound;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes[stack[--top]];
    const Aabb& b = node.box;
    if (cell.hi.x < b.lo.x || cell.hi.y < b.lo.y || cell.hi.z < b.lo.z || cell.lo.x > b.hi.x ||
        cell.lo.y > b.hi.y || cell.lo.z > b.hi.z)
      continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; i++) {
        const RadiositySample& s = tree_[depth][i];
        const Vec3 gap = glm::max(glm::max(cell.lo - s.point, s.point - cell.hi), Vec3(0.0));
        const double r = s.harmonic_mean * scale;
        if (glm::dot(gap, gap) <= r * r) out.push_back(i);
      }
      continue;
    }
    if (top + 2 > 64) continue;  // cannot happen: the tree is balanced
    // Right child first on the stack, so leaves come out in tree order as for_each_near visits them.
    stack[top++] = node.first;
    stack[top++] = int(&node - nodes.data()) + 1;
  }
}

Vec3 radiosity_ambient(const RadiositySettings& s, RadiosityThread& rt, SampleTracer& tracer, const Vec3& p,
                       const Vec3& raw_normal, const Vec3& layer_normal, double weight, double to_eye,
                       int max_trace_level) {
  const int depth = rt.depth;
  const DepthSettings d = depth_settings(s, depth);
  const Vec3 normal = s.normal ? layer_normal : raw_normal;
  double bound = pass_error_bound(s, rt.final);
  if (weight < kWeightOffset) bound += kWeightOffset - weight;
  const Gathered g = find_reusable(rt, p, normal, bound * d.error_factor, depth);
  double reuse = g.weights;
  Vec3 ambient = reuse > 0.0 ? g.weighted / reuse : Vec3(0.0);
  if (depth == 0) {
    rt.top_queries++;
    rt.top_reuse += reuse * 4.0;
  }
  // The final render takes new samples only where none can be reused, unless always_sample.
  const bool enough = reuse * 4.0 >= d.reuse_count || (rt.final && !s.always_sample && reuse > 0.0);
  if (!enough) {
    Vec3 fresh;
    const double quality = gather_light(s, rt, tracer, p, raw_normal, normal, to_eye, max_trace_level, fresh);
    ambient = reuse > 0.0 ? (ambient * reuse + fresh * quality) / (reuse + quality) : fresh;
    reuse += quality;
  }
  rt.quality = std::min(4.0 * reuse / d.reuse_count, rt.quality);
  ambient = ambient * (1.0 - s.gray_threshold) + Vec3(s.gray_threshold * greyscale(ambient));
  return ambient * s.brightness;
}

void begin_final_camera_ray(RadiosityThread& rt, const Ray& ray, int direction_pool) {
  rt.local.clear();
  uint64_t h = 0x9e3779b97f4a7c15ULL;
  for (double c : {ray.origin.x, ray.origin.y, ray.origin.z, ray.dir.x, ray.dir.y, ray.dir.z}) {
    uint64_t bits;
    std::memcpy(&bits, &c, sizeof bits);
    h ^= bits;
    h *= 0xbf58476d1ce4e5b9ULL;
    h ^= h >> 31;
  }
  for (int depth = 0; depth < kMaxRadiosityDepth; depth++)
    rt.next_direction[depth] =
        uint32_t((h >> 16) + uint64_t(depth) * 7919u) % uint32_t(std::max(1, direction_pool));
}

RadiosityCache radiosity_pretrace(const RenderScene& scene, int width, int height, int threads,
                                  int max_trace_level, TraceStats& stats) {
  const RadiositySettings& s = scene.desc.settings.radiosity;
  RadiosityCache cache;
  // A sample's reach: the widest error bound any query of a pass may use (plus the weight offset).
  const double reach = std::max(pass_error_bound(s, true), pass_error_bound(s, false)) + kWeightOffset;
  // The pretrace steps (POV-Ray's view.cpp): from pretrace_start down to pretrace_end of the
  // larger picture side, halving, never below one pixel.
  const double side = std::max(width, height);
  const double start = side * s.pretrace_start;
  const double end = std::max(1.0, side * s.pretrace_end);
  int steps = int(std::floor(std::log(start / end) / std::log(2.0) + (1.0 - 1e-10))) + 1;
  steps = std::clamp(steps, 1, 120);

  struct Tile {
    int x0, y0, x1, y1;
  };
  std::vector<Tile> tiles;
  for (int y = 0; y < height; y += kPretraceTile)
    for (int x = 0; x < width; x += kPretraceTile)
      tiles.push_back({x, y, std::min(width, x + kPretraceTile), std::min(height, y + kPretraceTile)});
  std::vector<uint8_t> active(tiles.size(), 1);
  // Step k splits the tiles into 2^k groups (tile i in group i mod 2^k), as POV-Ray's
  // high-reproducibility mode does: one thread takes a group's tiles in order and they share
  // their samples, so the first steps, which take the most (deeper bounces everywhere), do not
  // take them again in every tile; later steps spread over more threads.
  std::vector<std::vector<RadiositySample>> found;

  for (int step = 0; step < steps; step++) {
    const double size = std::max(start * std::pow(0.5, step), end);
    const double jitter = std::min(1.0, size / 2.0);
    const double offset = (size - 1.0) / 2.0;
    const size_t groups = std::min<size_t>(tiles.size(), size_t(1) << std::min(step, 30));
    found.assign(groups, {});
    std::atomic<size_t> next{0};
    std::mutex mutex;
    auto trace_tile = [&](const Tile& tile, TraceContext& ctx) {
      RadiosityThread& rt = ctx.radiosity;
      int pixels = 0;
      for (double y = std::ceil(tile.y0 / size) * size; y < tile.y1; y += size)
        for (double x = std::ceil(tile.x0 / size) * size; x < tile.x1; x += size) {
          // Jitter by a hash of pass and position, reproducible and different in every pass.
          const uint64_t h = (uint64_t(step) * 0x9e3779b97f4a7c15ULL) ^ (uint64_t(uint32_t(x * 64.0)) << 32) ^
                             uint64_t(uint32_t(y * 64.0));
          uint64_t m = h * 0xbf58476d1ce4e5b9ULL;
          m ^= m >> 29;
          m *= 0x94d049bb133111ebULL;
          m ^= m >> 32;
          const double jx = double(m & 0xffff) / 32768.0 - 1.0, jy = double((m >> 16) & 0xffff) / 32768.0 - 1.0;
          Ray ray;
          const double px = x + offset + 0.5 + jitter * jx, py = y + offset + 0.5 + jitter * jy;
          const bool made = scene.camera.mesh ? mesh_camera_ray(scene.camera, px, py, width, height, 0, ray)
                                              : camera_ray(scene.camera, px, py, width, height, ray);
          if (!made) continue;
          rt.pretrace_eye = true;
          trace_camera_ray(scene, ray, ctx);
          rt.pretrace_eye = false;
          pixels++;
        }
      return pixels;
    };
    auto worker = [&] {
      TraceContext ctx;
      ctx.max_trace_level = max_trace_level;
      ctx.radiosity.cache = &cache;
      ctx.radiosity.final = false;
      RadiosityThread& rt = ctx.radiosity;
      for (size_t g; (g = next.fetch_add(1)) < groups;) {
        rt.local.clear();
        std::fill(std::begin(rt.next_direction), std::end(rt.next_direction), 0u);
        for (size_t t = g; t < tiles.size(); t += groups) {
          if (!active[t]) continue;
          rt.top_queries = 0;
          rt.top_reuse = 0.0;
          const int pixels = trace_tile(tiles[t], ctx);
          // The adaptive pretrace (nearest_count's second value): a tile whose top-level queries
          // already find that much weight on average takes no further steps. A tile without
          // top-level queries has nothing to sample either (POV-Ray's RadiosityTask).
          const int coverage = s.nearest_count_pretrace;
          if (pixels >= 9 && (rt.top_queries == 0 || (coverage != 0 && rt.top_reuse / rt.top_queries >= coverage)))
            active[t] = 0;
        }
        found[g] = std::move(rt.local);
        rt.local = {};
      }
      ctx.stats.box_tests = ctx.scratch.box_tests;
      ctx.stats.object_tests = ctx.scratch.object_tests;
      std::lock_guard<std::mutex> lock(mutex);
      add_stats(stats, ctx.stats);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::min<int>(threads, int(groups)); t++) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    std::vector<RadiositySample> pass;
    for (const std::vector<RadiositySample>& f : found) pass.insert(pass.end(), f.begin(), f.end());
    cache.add(pass, reach);
  }
  return cache;
}

}  // namespace solidray
