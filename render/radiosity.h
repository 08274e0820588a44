// Radiosity as POV-Ray 3.7 computes it: an irradiance cache (Ward's method) filled by pretrace
// passes of coarse camera rays, then read by the final render.
//
// Deterministic for any thread count, tile order or region: each pretrace pass runs over a
// fixed layout of tiles; a tile sees the samples of earlier passes and its own, never those of
// other tiles of the same pass (POV-Ray's rule in its high-reproducibility mode), and the
// tiles' samples join the cache in tile order when the pass ends. The final render reads the
// cache only: a camera ray that finds too few samples gathers its own, which only that camera
// ray's later queries see.
#pragma once

#include "geometry/math.h"
#include "lang/scene.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace solidray {

struct RenderScene;
struct TraceStats;

// Deepest radiosity recursion POV-Ray allows (recursion_limit 1 to 20).
constexpr int kMaxRadiosityDepth = 20;

// One cached irradiance sample (POV-Ray's octree block, without the gradient it leaves off).
struct RadiositySample {
  Vec3 point{0.0};
  Vec3 normal{0.0};      // the normal the gather was about
  Vec3 to_nearest{0.0};  // unit direction of the nearest surface a sample ray hit
  Vec3 illuminance{0.0};
  double harmonic_mean = 0.0;  // harmonic mean hit distance, clamped to the reuse limits
  double nearest = 0.0;        // nearest hit distance
  double quality = 1.0;
  int depth = 0;  // bounce depth the sample was taken at
};

// The samples of finished passes, per bounce depth, in a tree over their points and normals for
// point queries. Read-only while a pass runs; `add` between passes.
class RadiosityCache {
 public:
  // Appends a pass's samples (in tile order) and rebuilds the index; `reach` scales a sample's
  // harmonic mean distance to the farthest query it can serve at bounce depth 0.
  void add(const std::vector<RadiositySample>& samples, double reach);
  // Calls f(sample) for every sample of `depth` whose reach holds p and whose normal may make a
  // dot product above `min_dot` with n (a bound below -1 takes every normal); others may be
  // called too, never fewer.
  template <class F>
  void for_each_near(const Vec3& p, const Vec3& n, double min_dot, int depth, F&& f) const;
  // Puts in `out` (ascending) the tree positions of the samples of `depth` whose sphere of
  // radius harmonic mean × `bound` (at most the reach) meets the box `cell`: for_each_near of a
  // point in the cell calls f on all of these in this order, and on others only farther away.
  void collect(const Aabb& cell, int depth, double bound, std::vector<int>& out) const;
  // The sample at tree position i of `depth`.
  const RadiositySample& at(int depth, int i) const { return tree_[depth][i]; }
  // The edge of the memo cells for queries of `depth` (0: no samples there).
  double cell_size(int depth) const { return cell_[depth]; }
  // Changes with every `add`, so memos of an older cache are seen as stale.
  uint64_t generation() const { return generation_; }
  size_t size() const { return samples_.size(); }
  // Every sample, in the order they were added.
  const std::vector<RadiositySample>& samples() const { return samples_; }

 private:
  // A node holds its samples' spheres of reach in `box` and their normals in `normals`.
  struct Node {
    Aabb box;
    Aabb normals;
    int first = 0;  // leaves: index into tree_[depth]; inner nodes: the right child (left is next)
    int count = 0;  // > 0: a leaf
  };
  std::vector<RadiositySample> samples_;
  std::vector<RadiositySample> tree_[kMaxRadiosityDepth];  // copies per depth, in tree order
  std::vector<Node> nodes_[kMaxRadiosityDepth];
  double cell_[kMaxRadiosityDepth] = {};
  double reach_ = 0.0;
  uint64_t generation_ = 0;
  int build(int depth, int lo, int hi);
};

// A cache query cell of bounce depth 0 and the samples that may serve points in it: neighbouring
// pixels mostly query a cell queried just before, and then skip the tree.
struct RadiosityMemo {
  uint64_t generation = 0;  // the cache generation it was made for (0: never made)
  int64_t cell[3] = {};
  double bound = 0.0;  // the error bound of the queries it serves
  std::vector<int> candidates;  // tree positions, as RadiosityCache::collect gives them
};

// Per-thread radiosity state: where the render is (pass, tile), the samples only this tile or
// camera ray may use, and POV-Ray's per-ray ticket values.
struct RadiosityThread {
  const RadiosityCache* cache = nullptr;             // null: radiosity is off
  bool final = false;                                // the final render (else a pretrace pass)
  std::vector<RadiositySample> local;                // this tile's (pretrace) or camera ray's (final) samples
  uint32_t next_direction[kMaxRadiosityDepth] = {};  // position in the direction sequence per depth
  int depth = 0;                                     // radiosity bounce depth of the ray being traced
  double quality = 1.0;                              // POV-Ray's radiosityQuality of the ray being traced
  bool pretrace_eye = false;  // tracing a pretrace camera path: its direct light is not needed
  int64_t top_queries = 0;    // top-level queries and reused weight in this tile (adaptive pretrace)
  double top_reuse = 0.0;
  // Recent depth-0 query cells, by a hash of the cell (deeper bounces query scattered points:
  // they ask the tree).
  static constexpr int kMemoSlots = 64;
  RadiosityMemo memo[kMemoSlots];
};

// Traces the rays a gather sends; the tracer implements it.
class SampleTracer {
 public:
  // Colour seen along a radiosity sample ray started at trace level `level`, with the given
  // level limit, ray weight and bailout; `distance` receives the hit distance (infinite on a miss).
  virtual Vec3 trace_sample(const Ray& ray, int level, int max_level, double weight, double adc_bailout,
                            double& distance) = 0;

 protected:
  ~SampleTracer() = default;
};

// POV-Ray's ComputeAmbient: the diffuse light arriving at p (world) about the raw and the layer
// normal, reused from the cache or gathered, already scaled by brightness and gray_threshold.
// `weight` is the share of the pixel it can make, `to_eye` the distance to the camera.
Vec3 radiosity_ambient(const RadiositySettings& settings, RadiosityThread& rt, SampleTracer& tracer,
                       const Vec3& p, const Vec3& raw_normal, const Vec3& layer_normal, double weight,
                       double to_eye, int max_trace_level);

// Runs the pretrace passes over the whole picture of width × height with `threads` threads and
// returns the filled cache; the trace statistics of its rays are added to `stats`.
RadiosityCache radiosity_pretrace(const RenderScene& scene, int width, int height, int threads,
                                  int max_trace_level, TraceStats& stats);

// Starts a final-render camera ray: forgets the previous ray's own samples and starts the
// direction sequences at a position hashed from the ray, so neighbouring pixels differ.
void begin_final_camera_ray(RadiosityThread& rt, const Ray& ray, int direction_pool);

template <class F>
void RadiosityCache::for_each_near(const Vec3& p, const Vec3& n, double min_dot, int depth, F&& f) const {
  const std::vector<Node>& nodes = nodes_[depth];
  if (nodes.empty()) return;
  const RadiositySample* samples = tree_[depth].data();
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes[stack[--top]];
    const Aabb& b = node.box;
    if (p.x < b.lo.x || p.y < b.lo.y || p.z < b.lo.z || p.x > b.hi.x || p.y > b.hi.y || p.z > b.hi.z) continue;
    // The largest dot product of n with a normal in the node's normal box.
    const Aabb& nb = node.normals;
    const double most = std::max(n.x * nb.lo.x, n.x * nb.hi.x) + std::max(n.y * nb.lo.y, n.y * nb.hi.y) +
                        std::max(n.z * nb.lo.z, n.z * nb.hi.z);
    if (most <= min_dot) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; i++) f(samples[i]);
      continue;
    }
    if (top + 2 > 64) continue;  // cannot happen: the tree is balanced
    stack[top++] = node.first;
    stack[top++] = int(&node - nodes.data()) + 1;
  }
}

}  // namespace solidray
