#include "geometry/csg.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// ---------------------------------------------------------------------------------------------
// Compilation

// How far beyond the covers of its clip objects a clipped node is still evaluated, relative to
// the ray's scale (see eval_clipped): a thousand coincidence tolerances.
constexpr double kClipMarginRel = 1000.0 * kCoincidentRel;

Aabb everything() { return {Vec3(-kInfinity), Vec3(kInfinity)}; }

// True when box `outer` holds box `inner`: a ray that meets inner within a window meets outer
// there too (hit_box's slabs and padding grow with the box).
bool holds(const Aabb& outer, const Aabb& inner) {
  return glm::all(glm::lessThanEqual(outer.lo, inner.lo)) && glm::all(glm::greaterThanEqual(outer.hi, inner.hi));
}


// Box and outer state of an AND of operands (intersection, clipping): outside the box of any
// operand that is outside there, the AND is outside too.
void and_bounds(const CsgProgram& prog, const int* ops, int n, Aabb& box, bool& outer) {
  bool any_false = false;
  Aabb meet = everything(), all;
  for (int i = 0; i < n; i++) {
    const CsgNode& c = prog.nodes[ops[i]];
    all = merge(all, c.box);
    if (!c.outer) {
      any_false = true;
      meet = intersect_bounds(meet, c.box);
    }
  }
  outer = !any_false;
  box = any_false ? meet : all;
  if (n == 0) box = Aabb{}, outer = false;
}

// Box and outer state of an OR of operands (union, merge).
void or_bounds(const CsgProgram& prog, const int* ops, int n, Aabb& box, bool& outer, Aabb& surfaces) {
  bool any_true = false;
  Aabb all, meet_true = everything();
  surfaces = Aabb{};
  for (int i = 0; i < n; i++) {
    const CsgNode& c = prog.nodes[ops[i]];
    all = merge(all, c.box);
    surfaces = merge(surfaces, c.surface_box);
    if (c.outer) {
      any_true = true;
      meet_true = intersect_bounds(meet_true, c.box);
    }
  }
  outer = any_true;
  // With an operand inside everywhere outside its box, the union can only be outside within the
  // common part of those boxes; surfaces may lie anywhere their own boxes allow.
  box = any_true ? merge(meet_true, surfaces) : all;
}

OperandIndex make_operand_index(const CsgProgram& prog, const std::vector<int>& ops) {
  OperandIndex index;
  std::vector<Aabb> boxes;
  std::vector<int> positions;
  for (int p = 0; p < int(ops.size()); p++) {
    const Aabb& b = prog.nodes[ops[p]].box;
    if (is_empty(b)) continue;  // never active: its inside is constant
    if (is_unbounded(b)) {
      index.unbounded.push_back(p);
    } else {
      boxes.push_back(b);
      positions.push_back(p);
    }
  }
  BvhSettings settings;
  settings.item_cost = 2.0;  // an operand costs a few node tests (leaves of one operand)
  index.bvh = make_bvh(boxes, settings);
  for (int& item : index.bvh.items) item = positions[item];
  return index;
}

std::vector<int> compile_list(const ShapeSet& set, const std::vector<int>& shapes, const Transform& world,
                              CsgProgram& prog) {
  std::vector<int> nodes;
  for (int s : shapes) nodes.push_back(compile_shape(set, s, CompileParent{world}, false, prog));
  return nodes;
}

// ---------------------------------------------------------------------------------------------
// Evaluation

CsgSpans evaluate_in_box(const CsgProgram& prog, int id, const CsgNode& n, const CsgRay& cr, double lo, double hi,
                         uint32_t skip, CsgScratch& sc, bool first_surface = false);

// Where a sweep may stop: after the first visible surface it gives in (lo, hi), when `on` (all a
// nearest_surface of the node needs; the events after it are left out).
struct StopAt {
  bool on = false;
  double lo = 0.0, hi = 0.0;
};

// Leaf spans: the primitive's line crossings clipped to the window.
CsgSpans eval_leaf(const CsgProgram& prog, int id, const CsgNode& n, const CsgRay& cr, double lo, double hi,
                   uint32_t skip, CsgScratch& sc) {
  const CsgLeaf& leaf = prog.leaves[n.leaf];
  const Transform* w = leaf_transform(prog, leaf);
  const Ray local = !w ? cr.ray : Ray{apply_point(w->inv, cr.ray.origin), apply_vector(w->inv, cr.ray.dir)};
  const bool show = (n.flags & skip) == 0;
  CsgSpans out;
  out.begin = out.end = int(sc.events.size());
  bool state = false;
  auto add = [&](const Crossing& c) {
    if (c.t <= lo) {
      if (c.toggles) state = !state;
      return;
    }
    const bool visible = c.visible && show;
    if (!visible && !c.toggles) return;
    if (out.end == out.begin) out.starts_inside = state != n.complement;
    if (c.toggles) state = !state;
    sc.events.push_back(
        CsgEvent{c.t, c.normal, visible ? id : kNoNode, c.face, c.u, c.v, state != n.complement,
                 n.at_boundary != c.boundary_flip});
    out.end++;
  };
  const CrossingView lc = leaf_crossings(leaf.geom, local, lo, hi, sc.fixed, sc.crossings);
  state = lc.starts_inside;
  for (const Crossing* c = lc.begin; c != lc.end && c->t < hi; c++) add(*c);
  if (out.end == out.begin) out.starts_inside = state != n.complement;
  return out;
}

// The sweep that combines operand event lists (inputs[in_begin, in_end)) into the node's list,
// appended to scratch.events. `total` counts all operands (including inactive ones, whose state
// is constant and already in `count_in`, the number of operands inside at the window start).
// With `first_only` (clipping) only input 0 may contribute surfaces.
//
// THE COINCIDENT-SURFACE RULE. Events of all operands closer than kCoincidentRel form one
// cluster: one point of the ray. The inside state just after the cluster comes from the operands'
// states after it (spans algebra). Which surface shows there follows POV-Ray's filter (union: every
// surface; merge: not inside any other operand; intersection: inside all others), with "inside"
// taken as POV-Ray's own inside test *at that point*: an operand with an event in the cluster
// answers with its surface rule (inside_at: box, plane, torus and open cone surfaces count as
// inside; sphere, closed cone/cylinder, disc and quadric surfaces as outside; complements flip
// it, except for planes), the others with their current state. POV-Ray applies the same tests to
// computed hit points, so it shows the same answer wherever rounding does not move the point off
// the surface (axis-aligned boxes and planes); where rounding decides (spheres, tori), it speckles
// and we give its noise-free answer. If several surfaces pass, the operand written first wins.
// The outcome depends only on which crossings coincide, never on rounding noise, so every pixel
// of a coincident face gets the same answer. Examples: in difference { box{0,1}
// box{<0.5,0,0>,1} } the second box's flush faces are shown (as POV-Ray shows them); two boxes
// sharing a face merge without the inner face; a merge of two identical boxes shows nothing.
bool sweep(CsgOp op, bool complement, int total, int count_in, int in_begin, int in_end, bool first_only,
           const CsgRay& cr, CsgScratch& sc, StopAt stop = {}) {
  const bool is_and = op == CsgOp::intersection_op;
  auto result = [&](int cnt) { return is_and ? cnt == total : cnt > 0; };
  const int ob = int(sc.order.size());
  for (int i = in_begin; i < in_end; i++)
    for (int e = sc.inputs[i].begin; e < sc.inputs[i].end; e++)
      sc.order.push_back({sc.events[e].t, i - in_begin, e});
  auto before = [](const detail::OrderKey& a, const detail::OrderKey& b) {
    return a.t < b.t || (a.t == b.t && a.input < b.input);
  };
  const int m = int(sc.order.size());
  if (m - ob <= 24) {
    // The usual handful of events: insertion sort beats std::sort's dispatch.
    for (int i = ob + 1; i < m; i++) {
      const detail::OrderKey key = sc.order[i];
      int j = i;
      for (; j > ob && before(key, sc.order[j - 1]); j--) sc.order[j] = sc.order[j - 1];
      sc.order[j] = key;
    }
  } else {
    std::sort(sc.order.begin() + ob, sc.order.end(), before);
  }
  const double eps_scale = length_scale(cr);
  int cnt = count_in;
  const bool start = result(cnt) != complement;
  for (int i = ob; i < m;) {
    const double t0 = sc.order[i].t;
    const double eps = kCoincidentRel * (eps_scale + std::abs(t0));
    const int stamp = ++sc.stamp;
    const int cnt_before = cnt;
    int cnt_at = cnt;  // operands inside at the cluster's point, by POV-Ray's tests there
    int j = i;
    for (; j < m && sc.order[j].t - t0 <= eps; j++) {
      detail::InputState& in = sc.inputs[in_begin + sc.order[j].input];
      const CsgEvent& e = sc.events[sc.order[j].event];
      if (in.stamp != stamp) {
        in.stamp = stamp;
        in.at = e.inside_at;
        cnt_at += int(in.at) - int(in.state);
      }
      if (e.inside_after != in.state) cnt += e.inside_after ? 1 : -1;
      in.state = e.inside_after;
    }
    const bool rb = result(cnt_before), ra = result(cnt), r_at = result(cnt_at);
    // The surviving surface of the lowest operand (then the earliest: the cluster is t-ordered).
    int best = -1, best_input = 1 << 30;
    for (int k = i; k < j; k++) {
      const int input = sc.order[k].input;
      const CsgEvent& e = sc.events[sc.order[k].event];
      if (e.leaf_node == kNoNode || (first_only && input != 0) || input >= best_input) continue;
      const int others_at = cnt_at - int(sc.inputs[in_begin + input].at);
      const bool keep = op == CsgOp::union_op ? true : is_and ? others_at == total - 1 : others_at == 0;
      if (keep) best = sc.order[k].event, best_input = input;
    }
    if (best >= 0 || rb != ra) {
      CsgEvent e;
      if (best >= 0) e = sc.events[best];
      else e.t = t0;
      e.inside_after = ra != complement;
      e.inside_at = r_at != complement;
      sc.events.push_back(e);
      if (stop.on && e.leaf_node != kNoNode && e.t > stop.lo && e.t < stop.hi) break;
    }
    i = j;
  }
  sc.order.resize(ob);
  return start;
}

// Moves the events [from, end of scratch) down to `base` and returns the spans there.
CsgSpans settle(CsgScratch& sc, int base, int from, bool start) {
  const int n = int(sc.events.size()) - from;
  if (from != base) std::copy(sc.events.begin() + from, sc.events.end(), sc.events.begin() + base);
  sc.events.resize(base + n);
  return {start, base, base + n};
}

// `in_box`: the ray is known to meet the node's box in (lo, hi), and so every operand's box that holds it.
CsgSpans eval_combine(const CsgProgram& prog, const CsgNode& n, const CsgRay& cr, double lo, double hi,
                      uint32_t skip, CsgScratch& sc, bool in_box, bool first_surface = false) {
  const int base = int(sc.events.size());
  if (n.count == 0) return {n.complement, base, base};
  // Operands whose boxes the ray misses keep their outer state: only the others are evaluated.
  const int ab = int(sc.active.size());
  if (n.operand_index >= 0) {
    const OperandIndex& index = prog.operand_indices[n.operand_index];
    double t_far = hi;
    traverse_bvh(index.bvh, cr.box_ray, lo, t_far, [&](int p, double&) {
      sc.active.push_back(p);
      return false;
    });
    sc.active.insert(sc.active.end(), index.unbounded.begin(), index.unbounded.end());
    std::sort(sc.active.begin() + ab, sc.active.end());
  } else {
    for (int p = 0; p < n.count; p++) sc.active.push_back(p);
  }
  const int ib = int(sc.inputs.size());
  int count_in = n.outer_count;
  const int na = int(sc.active.size()) - ab;
  if (na < n.count && n.op != CsgOp::union_op) {
    // An inactive operand keeps its outer state all along; one that absorbs decides the node.
    const bool absorbing = n.op == CsgOp::merge_op;
    int active_absorbing = 0;
    for (int a = 0; a < na; a++) active_absorbing += prog.nodes[prog.links[n.first + sc.active[ab + a]]].outer == absorbing;
    const int total_absorbing = absorbing ? n.outer_count : n.count - n.outer_count;
    if (active_absorbing < total_absorbing) {
      sc.active.resize(ab);
      return {absorbing != n.complement, base, base};
    }
  }
  // An operand that is constant along the window and absorbing (outside for an intersection,
  // inside for a merge, which then hides every other surface) decides the node alone.
  const bool absorbing_state = n.op == CsgOp::merge_op;
  const bool can_absorb = n.op != CsgOp::union_op;
  for (int a = 0; a < na; a++) {
    const int child = prog.links[n.first + sc.active[ab + a]];
    const CsgNode& c = prog.nodes[child];
    const CsgSpans s = in_box && c.box_holds_parent ? evaluate_in_box(prog, child, c, cr, lo, hi, skip, sc)
                                                    : evaluate(prog, child, cr, lo, hi, skip, sc);
    if (can_absorb && s.end == s.begin && s.starts_inside == absorbing_state) {
      sc.active.resize(ab);
      sc.inputs.resize(ib);
      sc.events.resize(base);
      return {absorbing_state != n.complement, base, base};
    }
    count_in += int(s.starts_inside) - int(prog.nodes[child].outer);
    if (s.end > s.begin) sc.inputs.push_back({s.begin, s.end, 0, s.starts_inside, false});
  }
  sc.active.resize(ab);
  const int ie = int(sc.inputs.size());
  bool start;
  const int from = int(sc.events.size());
  if (ie == ib) {
    const bool is_and = n.op == CsgOp::intersection_op;
    start = (is_and ? count_in == n.count : count_in > 0) != n.complement;
  } else {
    start = sweep(n.op, n.complement, n.count, count_in, ib, ie, false, cr, sc, StopAt{first_surface, lo, hi});
  }
  sc.inputs.resize(ib);
  return settle(sc, base, from, start);
}

// Where a clip object's inside may matter in (lo, hi): from its first event (lo when it starts
// inside) to its last (hi when it ends inside). Outside that cover the clip object is outside, with
// no event near, so nothing it clips can show or be inside there.
void clip_cover(const CsgScratch& sc, const CsgSpans& s, double lo, double hi, double& from, double& to) {
  from = s.starts_inside || s.end == s.begin ? lo : sc.events[s.begin].t;
  const bool ends_inside = s.end == s.begin ? s.starts_inside : sc.events[s.end - 1].inside_after;
  to = ends_inside || s.end == s.begin ? hi : sc.events[s.end - 1].t;
}

// clipped_by: the node's surfaces survive only inside all clip objects, and its inside becomes
// "inside the node and all clip objects" (POV-Ray's Inside_Object). The clip objects are evaluated
// first, each over the window the ones before it leave, and the node last: a window shrinks to the
// meet of the covers so far (see clip_cover), widened by kClipMarginRel, far beyond the
// coincidence tolerance, so that every cluster of events that can decide anything stays whole.
// What lies before a shrunk start is outside the clipped node anyway (the clip object that moved
// the start is outside there), so an operand's state at its own window start is all the sweep needs.
CsgSpans eval_clipped(const CsgProgram& prog, int id, const CsgNode& n, const CsgRay& cr, double lo, double hi,
                      uint32_t skip, CsgScratch& sc) {
  const int base = int(sc.events.size());
  const int ib = int(sc.inputs.size());
  auto nothing = [&]() -> CsgSpans {
    sc.inputs.resize(ib);
    sc.events.resize(base);
    return {false, base, base};
  };
  sc.inputs.push_back({base, base, 0, false, false});  // input 0, the node itself: filled in below
  const double scale = length_scale(cr);
  auto margin = [&](double t) { return kClipMarginRel * (scale + std::abs(t)); };
  int count_in = 0;
  double win_lo = lo, win_hi = hi;  // where the node and the remaining clip objects are evaluated
  for (int k = 0; k < n.clip_count; k++) {
    const CsgSpans s = evaluate(prog, prog.links[n.clip_first + k], cr, win_lo, win_hi, 0, sc);
    if (s.end == s.begin && !s.starts_inside) return nothing();  // outside a clip object all along
    count_in += int(s.starts_inside);
    if (s.end > s.begin) sc.inputs.push_back({s.begin, s.end, 0, s.starts_inside, false});
    double from, to;
    clip_cover(sc, s, win_lo, win_hi, from, to);
    if (from > win_lo) win_lo = std::max(win_lo, from - margin(from));
    if (to < win_hi) win_hi = std::min(win_hi, to + margin(to));
    if (!(win_lo < win_hi)) return nothing();  // no point where all clip objects may be inside
  }
  const CsgSpans x = n.is_leaf ? eval_leaf(prog, id, n, cr, win_lo, win_hi, skip, sc)
                               : eval_combine(prog, n, cr, win_lo, win_hi, skip, sc, false);
  if (x.end == x.begin && !x.starts_inside) return nothing();  // nothing to clip, outside everywhere
  sc.inputs[ib] = {x.begin, x.end, 0, x.starts_inside, false};
  count_in += int(x.starts_inside);
  const int ie = int(sc.inputs.size());
  const int from = int(sc.events.size());
  const bool start = sweep(CsgOp::intersection_op, false, 1 + n.clip_count, count_in, ib, ie, true, cr, sc);
  sc.inputs.resize(ib);
  return settle(sc, base, from, start);
}

// bounded_by: POV-Ray skips the object when the ray misses a bound object and starts outside it
// (every bound object must pass).
bool ray_in_bound(const CsgProgram& prog, const CsgNode& n, const CsgRay& cr, double lo, double hi,
                  CsgScratch& sc) {
  for (int k = 0; k < n.bound_count; k++) {
    const CsgSpans s = evaluate(prog, prog.links[n.bound_first + k], cr, lo, hi, 0, sc);
    sc.events.resize(s.begin);
    if (!s.starts_inside && s.end == s.begin) return false;
  }
  return true;
}

}  // namespace

namespace {

// An operation node: its operands compiled below it, its op after POV-Ray's rewrites, its boxes.
void compile_csg(const ShapeSet& set, const Csg& csg, const CompileParent& for_children, bool complemented,
                 CsgNode& node, CsgProgram& prog) {
  node.is_leaf = false;
  std::vector<int> ops;
  for (size_t i = 0; i < csg.children.size(); i++) {
    const bool subtract = csg.op == CsgOp::difference_op && i > 0;
    ops.push_back(compile_shape(set, csg.children[i], for_children, subtract, prog));
  }
  node.op = csg.op == CsgOp::difference_op ? CsgOp::intersection_op : csg.op;
  // POV-Ray inverts a union into an intersection of inverted children, whose filter is a
  // merge's; inverting again gives a merge, never a union back. So any complement on the way
  // from the root makes a union filter like a merge.
  if (complemented && node.op == CsgOp::union_op) node.op = CsgOp::merge_op;
  node.first = int(prog.links.size());
  node.count = int(ops.size());
  prog.links.insert(prog.links.end(), ops.begin(), ops.end());
  bool outer = false;
  if (node.op == CsgOp::intersection_op) {
    and_bounds(prog, ops.data(), node.count, node.box, outer);
    Aabb surfaces;
    for (int c : ops) surfaces = merge(surfaces, prog.nodes[c].surface_box);
    node.surface_box = intersect_bounds(node.box, surfaces);
  } else {
    or_bounds(prog, ops.data(), node.count, node.box, outer, node.surface_box);
  }
  node.outer = outer != node.complement;
  for (int c : ops) node.outer_count += prog.nodes[c].outer ? 1 : 0;
  // Later changes only shrink node.box (bounded_by) or go through eval_clipped, which does not rely on this.
  for (int c : ops) prog.nodes[c].box_holds_parent = holds(prog.nodes[c].box, node.box);
  // POV-Ray's own box: an intersection's is the meet of its non-inverted operands' boxes, a
  // union's the join (an inverted CSG gets none: all of space).
  if (node.complement) {
    node.pov_box = everything();
  } else if (node.op == CsgOp::intersection_op) {
    node.pov_box = everything();
    for (int c : ops)
      if (!prog.nodes[c].complement) node.pov_box = intersect_bounds(node.pov_box, prog.nodes[c].pov_box);
  } else {
    node.pov_box = Aabb{};
    for (int c : ops) node.pov_box = merge(node.pov_box, prog.nodes[c].pov_box);
  }
  if (node.count >= kCsgBvhMinOperands && !prog.prepare.bounds_only) {
    prog.operand_indices.push_back(make_operand_index(prog, ops));
    node.operand_index = int(prog.operand_indices.size()) - 1;
  }
}

// A leaf's boxes and POV-Ray's inside rules for it, from its prepared solid.
void set_leaf_bounds_and_rules(const CsgProgram& prog, const CompileParent& parent, CsgNode& node) {
  const CsgLeaf& leaf = prog.leaves[node.leaf];
  const Transform* w = leaf_transform(prog, leaf);
  auto to_world = [&](const Aabb& b) { return w ? transform_bounds(*w, b) : b; };
  const SolidRules rules = leaf_rules(leaf.geom);
  node.surface_box = to_world(leaf_bounds(leaf.geom));
  node.box = rules.inside_beyond_box ? everything() : node.surface_box;
  node.pov_box = to_world(leaf_culling_bounds(leaf.geom));
  // Solids that are never inside stay outside inverted or not (checked against renders), whatever
  // the complements above: make the leaf's state the constant that those turn back into "outside".
  if (!rules.has_inside) node.complement = parent.parity;
  node.outer = node.complement;
  // POV-Ray's inside test on the surface itself (checked against renders of merges of two
  // identical objects: inclusive tests make them vanish, exclusive ones keep them). Inverting
  // flips the answer, except for a plane: POV-Ray inverts it by negating its normal and distance,
  // so its surface stays inside whatever the complements above it.
  node.at_boundary = rules.inverts_as_plane ? !parent.parity : rules.surface_inside != node.complement;
}

// A primitive node: its solid prepared under the composed transform (folded in where it can be).
template <class Solid>
void compile_leaf(const Solid& solid, int index, const Transform& world, const CompileParent& parent,
                  CsgNode& node, CsgProgram& prog) {
  node.is_leaf = true;
  node.flip_normal = parent.parity != node.complement;
  prog.prepare.shape = index;
  // A uv-mapped sphere keeps its frame: a rotation folded into its centre would turn its uv.
  const bool keep_frame = std::is_same_v<Solid, Sphere> && (node.flags & kUvMapped);
  Prepared prepared = prepare(solid, keep_frame ? Transform{} : world, prog.prepare);
  if (keep_frame) prepared.folded = false;
  CsgLeaf leaf{std::move(prepared.geom)};
  if (!prepared.folded && !is_identity(world)) {
    prog.transforms.push_back(world);
    leaf.transform = int(prog.transforms.size()) - 1;
  }
  prog.leaves.push_back(std::move(leaf));
  node.leaf = int(prog.leaves.size()) - 1;
  set_leaf_bounds_and_rules(prog, parent, node);
}

// clipped_by: the node becomes an AND of itself and its clip objects for inside and bounds.
void compile_clips(const ShapeSet& set, const Shape& shape, const Transform& world, const CompileParent& parent,
                   int id, CsgNode& node, CsgProgram& prog) {
  // POV-Ray pushes an inversion from above into the object but not into its clip objects:
  // inverted, a clipped X is (not X) and C, not the complement of (X and C). With an odd
  // number of complements above, complement X before clipping and the result after, so that
  // the complements above turn it back into POV-Ray's answer.
  if (parent.parity) {
    node.complement = !node.complement;
    node.outer = !node.outer;
    node.at_boundary = !node.at_boundary;
    node.clip_flip = true;
  }
  const std::vector<int> clips = compile_list(set, shape.clipped_by, world, prog);
  node.clip_first = int(prog.links.size());
  node.clip_count = int(clips.size());
  prog.links.insert(prog.links.end(), clips.begin(), clips.end());
  prog.nodes[id] = node;
  std::vector<int> all{id};
  all.insert(all.end(), clips.begin(), clips.end());
  Aabb box;
  bool outer;
  and_bounds(prog, all.data(), int(all.size()), box, outer);
  for (int c : clips) {
    if (!prog.nodes[c].outer) node.surface_box = intersect_bounds(node.surface_box, prog.nodes[c].box);
    if (!prog.nodes[c].complement) node.pov_box = intersect_bounds(node.pov_box, prog.nodes[c].pov_box);
  }
  node.box = box;
  node.outer = outer != node.clip_flip;
}

// bounded_by: the bound objects the ray must meet, and the boxes they shrink.
void compile_bounds(const ShapeSet& set, const Shape& shape, const Transform& world, CsgNode& node,
                    CsgProgram& prog) {
  const std::vector<int> bounds_nodes = compile_list(set, shape.bounded_by, world, prog);
  node.bound_first = int(prog.links.size());
  node.bound_count = int(bounds_nodes.size());
  prog.links.insert(prog.links.end(), bounds_nodes.begin(), bounds_nodes.end());
  // POV-Ray replaces the object's box by the bound's when smaller; rays missing that box miss
  // the bound (or start inside it, and then meet the box), so this skips nothing it would show.
  for (int b : bounds_nodes) {
    const CsgNode& bn = prog.nodes[b];
    if (bn.outer) continue;
    node.surface_box = intersect_bounds(node.surface_box, bn.box);
    node.pov_box = intersect_bounds(node.pov_box, bn.box);
    if (!node.outer) node.box = intersect_bounds(node.box, bn.box);
  }
  // bounded_by { clipped_by } (the same objects, POV-Ray links the two lists): a ray that misses a
  // clip object and starts outside it gets nothing from the clipped node either, so the bound
  // test can only repeat what the clip decides.
  if (shape.bounded_by == shape.clipped_by && !node.clip_flip) node.bound_count = 0;
}

}  // namespace

int compile_shape(const ShapeSet& set, int index, const CompileParent& parent, bool complement, CsgProgram& prog) {
  const Shape& shape = set.shapes[index];
  const Transform world = then(transform_of(set, shape), parent.world);
  CsgNode node;
  node.shape = index;
  node.flags = parent.flags | shape.flags;
  node.complement = shape.inverse != complement;
  const bool parity = parent.parity != node.complement;
  const bool complemented = parent.complemented || node.complement;
  const CompileParent for_children{world, node.flags, parity, complemented};
  const int id = int(prog.nodes.size());
  prog.nodes.push_back(node);
  std::visit(
      [&](const auto& geom) {
        if constexpr (std::is_same_v<std::decay_t<decltype(geom)>, Csg>)
          compile_csg(set, geom, for_children, complemented, node, prog);
        else
          compile_leaf(geom, index, world, parent, node, prog);
      },
      shape.geom);
  if (!shape.clipped_by.empty()) compile_clips(set, shape, world, parent, id, node, prog);
  // POV-Ray's default Remove_Bounds drops bounded_by on everything but CSG objects and polynomials
  // (checked against renders: a bounded sphere, box, torus or mesh renders whole, a bounded quartic
  // is cut where rays miss the bound).
  const bool removable = node.is_leaf && !leaf_rules(prog.leaves[node.leaf].geom).keeps_bounded_by;
  if (!shape.bounded_by.empty() && !(prog.remove_primitive_bounds && removable))
    compile_bounds(set, shape, world, node, prog);
  node.unbounded = is_unbounded(node.box) && glm::all(glm::isinf(node.box.lo)) && glm::all(glm::isinf(node.box.hi));
  prog.nodes[id] = node;
  return id;
}

double ray_length_scale(const Ray& ray) {
  const double speed = glm::length(ray.dir);
  const Vec3 o = glm::abs(ray.origin);
  return (1.0 + std::max({o.x, o.y, o.z})) / (speed > 0.0 ? speed : 1.0);
}

CsgRay make_csg_ray(const Ray& ray) {
  return CsgRay{ray, make_bvh_ray(ray)};
}

namespace {

// evaluate once the ray is known to meet the node's box in (lo, hi).
// With `first_surface`, the events may end after the first visible surface in (lo, hi).
CsgSpans evaluate_in_box(const CsgProgram& prog, int id, const CsgNode& n, const CsgRay& cr, double lo, double hi,
                         uint32_t skip, CsgScratch& sc, bool first_surface) {
  const int base = int(sc.events.size());
  // A skipped bounded object keeps its outer state, which is right whenever the bound holds it.
  if (n.bound_count > 0 && !ray_in_bound(prog, n, cr, lo, hi, sc)) return {n.outer, base, base};
  if (n.clip_count == 0)
    return n.is_leaf ? eval_leaf(prog, id, n, cr, lo, hi, skip, sc) : eval_combine(prog, n, cr, lo, hi, skip, sc, true, first_surface);
  CsgSpans s = eval_clipped(prog, id, n, cr, lo, hi, skip, sc);
  {
    if (n.clip_flip) {
      s.starts_inside = !s.starts_inside;
      for (int i = s.begin; i < s.end; i++) {
        sc.events[i].inside_after = !sc.events[i].inside_after;
        sc.events[i].inside_at = !sc.events[i].inside_at;
      }
    }
  }
  return s;
}

// True when hit_box passes every ray for the box, with the window as it is: the box is not empty
// and infinite at both ends along every axis (a plane's, a quadric's).
bool all_of_space(const Aabb& b) {
  for (int a = 0; a < 3; a++)
    if (!std::isinf(b.lo[a]) || !std::isinf(b.hi[a])) return false;
  return !is_empty(b);
}

}  // namespace

CsgSpans evaluate(const CsgProgram& prog, int id, const CsgRay& cr, double lo, double hi, uint32_t skip,
                  CsgScratch& sc) {
  const CsgNode& n = prog.nodes[id];
  if (!n.unbounded && !hit_box(cr.box_ray, n.box, lo, hi)) {
    const int base = int(sc.events.size());
    return {n.outer, base, base};
  }
  return evaluate_in_box(prog, id, n, cr, lo, hi, skip, sc);
}

std::optional<CsgEvent> nearest_surface(const CsgProgram& prog, int id, const CsgRay& cr, double lo, double hi,
                                        uint32_t skip, CsgScratch& sc, bool any_hit, double* box_entry) {
  const CsgNode& n = prog.nodes[id];
  if (n.flags & skip) return std::nullopt;
  if (all_of_space(n.surface_box)) {
    if (box_entry) *box_entry = lo;  // hit_box's answer for such a box: every axis passes
  } else if (!hit_box(cr.box_ray, n.surface_box, lo, hi, box_entry)) {
    return std::nullopt;
  }
  if (n.is_leaf && n.clip_count == 0 && n.bound_count == 0) {
    // A plain primitive needs no spans: its first visible crossing is the answer.
    const CsgLeaf& leaf = prog.leaves[n.leaf];
    const Transform* w = leaf_transform(prog, leaf);
    const Ray local = !w ? cr.ray : Ray{apply_point(w->inv, cr.ray.origin), apply_vector(w->inv, cr.ray.dir)};
    const auto c = leaf_first_crossing(leaf.geom, local, lo, hi, any_hit, sc.crossings);
    if (!c) return std::nullopt;
    return CsgEvent{c->t, c->normal, id, c->face, c->u, c->v, false, false};
  }
  // The surface box already met lies in the node's box (usually it is the same box): no second test.
  if (!n.unbounded && !holds(n.box, n.surface_box) && !hit_box(cr.box_ray, n.box, lo, hi)) return std::nullopt;
  const CsgSpans s = evaluate_in_box(prog, id, n, cr, lo, hi, skip, sc, true);
  std::optional<CsgEvent> best;
  for (int i = s.begin; i < s.end; i++) {
    if (sc.events[i].leaf_node != kNoNode && sc.events[i].t > lo && sc.events[i].t < hi) {
      best = sc.events[i];
      break;
    }
  }
  sc.events.resize(s.begin);
  return best;
}

bool inside(const CsgProgram& prog, int id, const Vec3& p) {
  const CsgNode& n = prog.nodes[id];
  bool in;
  if (n.is_leaf) {
    const CsgLeaf& leaf = prog.leaves[n.leaf];
    const Transform* w = leaf_transform(prog, leaf);
    const Vec3 q = !w ? p : apply_point(w->inv, p);
    in = leaf_inside(leaf.geom, q);
  } else if (n.op == CsgOp::intersection_op) {
    in = n.count > 0;
    for (int k = 0; k < n.count && in; k++) in = inside(prog, prog.links[n.first + k], p);
  } else {
    in = false;
    for (int k = 0; k < n.count && !in; k++) in = inside(prog, prog.links[n.first + k], p);
  }
  in = in != n.complement;
  for (int k = 0; k < n.clip_count && in; k++) in = inside(prog, prog.links[n.clip_first + k], p);
  return in != n.clip_flip;
}

void event_normals(const CsgProgram& prog, const CsgEvent& e, Vec3& normal, Vec3& shading) {
  const CsgNode& n = prog.nodes[e.leaf_node];
  const CsgLeaf& leaf = prog.leaves[n.leaf];
  Vec3 ng = e.normal, ns{0.0};
  const std::optional<Vec3> interpolated = leaf_shading_normal(leaf.geom, e.face, e.u, e.v);
  const bool smooth = interpolated.has_value();
  if (smooth) ns = *interpolated;
  if (const Transform* w = leaf_transform(prog, leaf)) {
    ng = apply_normal(*w, ng);
    if (smooth) ns = apply_normal(*w, ns);
  }
  normal = unit_or_up(ng);
  shading = smooth ? glm::normalize(ns) : normal;
  if (n.flip_normal) {
    normal = -normal;
    shading = -shading;
  }
}

}  // namespace solidray
