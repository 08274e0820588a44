// Test helpers: POV-Ray's CSG algorithm run literally on a compiled program (gather every leaf
// crossing, keep those that pass the point-inside filters of the siblings at each level), and a
// check of evaluated spans against point inside tests along a ray.
#pragma once

#include "geometry/csg.h"
#include "geometry/primitives.h"

#include <utility>
#include <vector>

namespace solidray::test {

// Every visible leaf crossing of node `id` along the ray that survives POV-Ray's filters (union:
// none; merge: not inside any other operand; intersection: inside all others; clip objects), as
// (t, leaf node).
inline void pov_candidates(const CsgProgram& prog, int id, const Ray& ray, std::vector<std::pair<double, int>>& out) {
  const CsgNode& n = prog.nodes[id];
  std::vector<std::pair<double, int>> mine;
  if (n.is_leaf) {
    const CsgRay cr = make_csg_ray(ray);
    CsgScratch sc;
    // The leaf's own crossings over the whole line (events double as crossings here); clipping
    // was already applied by evaluate.
    const CsgSpans s = evaluate(prog, id, cr, -kInfinity, kInfinity, 0, sc);
    for (int i = s.begin; i < s.end; i++)
      if (sc.events[i].leaf_node != kNoNode) mine.push_back({sc.events[i].t, id});
  } else {
    for (int k = 0; k < n.count; k++) {
      const int child = prog.links[n.first + k];
      std::vector<std::pair<double, int>> sub;
      pov_candidates(prog, child, ray, sub);
      for (auto& c : sub) {
        const Vec3 p = ray_at(ray, c.first);
        bool keep = true;
        for (int j = 0; j < n.count && keep; j++) {
          if (j == k) continue;
          const bool in = inside(prog, prog.links[n.first + j], p);
          if (n.op == CsgOp::merge_op && in) keep = false;
          if (n.op == CsgOp::intersection_op && !in) keep = false;
        }
        if (keep) mine.push_back(c);
      }
    }
    for (auto& c : mine) {
      const Vec3 p = ray_at(ray, c.first);
      for (int j = 0; j < n.clip_count; j++)
        if (!inside(prog, prog.links[n.clip_first + j], p)) c.second = kNoNode;
    }
  }
  for (auto& c : mine)
    if (c.second != kNoNode) out.push_back(c);
}

// The number of places along the ray where the evaluated spans of node `id` disagree with the
// point inside test: sampled between consecutive events (gaps above `min_gap`) and beyond the
// last one; `checked` counts the samples.
inline int span_mismatches(const CsgProgram& prog, int id, const Ray& ray, double min_gap, int& checked) {
  CsgScratch sc;
  const CsgSpans s = evaluate(prog, id, make_csg_ray(ray), -kInfinity, kInfinity, 0, sc);
  std::vector<CsgEvent> ev(sc.events.begin() + s.begin, sc.events.begin() + s.end);
  int bad = 0;
  bool state = s.starts_inside;
  double prev = ev.empty() ? 0.0 : ev.front().t - 3.0;
  for (size_t i = 0; i <= ev.size(); i++) {
    const double next = i < ev.size() ? ev[i].t : prev + 3.0;
    if (next - prev > min_gap) {
      checked++;
      if (inside(prog, id, ray_at(ray, 0.5 * (prev + next))) != state) bad++;
    }
    if (i < ev.size()) {
      state = ev[i].inside_after;
      prev = ev[i].t;
    }
  }
  return bad;
}

}  // namespace solidray::test
