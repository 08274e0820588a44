#include "geometry/scene_geometry.h"

#include "geometry/leaf.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// A union without clipped_by/bounded_by/inverse at the top level is just its children: POV-Ray
// links them to the scene one by one, and so do we (composing transforms and flags).
void add_items(const ShapeSet& set, int index, const Transform& parent, uint32_t flags, SceneGeometry& geo) {
  const Shape& shape = set.shapes[index];
  if (const auto sphere = compact_sphere(shape, then(transform_of(set, shape), parent), flags)) {
    geo.spheres.push_back({sphere->sphere, index, sphere->flags});
    return;
  }
  const Csg* csg = std::get_if<Csg>(&shape.geom);
  if (csg && csg->op == CsgOp::union_op && !shape.inverse && shape.clipped_by.empty() && shape.bounded_by.empty()) {
    const Transform world = then(transform_of(set, shape), parent);
    for (int child : csg->children) add_items(set, child, world, flags | shape.flags, geo);
    return;
  }
  const int item = compile_shape(set, index, CompileParent{parent, flags}, false, geo.program);
  // POV-Ray skips a top-level object whose box the ray misses; its box can be smaller than the
  // exact one (a disc's flat box in an intersection, although the disc's inside is a half-space).
  CsgNode& node = geo.program.nodes[item];
  node.surface_box = intersect_bounds(node.surface_box, node.pov_box);
  geo.items.push_back(item);
}

// Moves elements in place so that v[d] = old v[from[d]] wherever from[d] >= 0, where `from` is a
// permutation of the positions it names (each cycle is walked once, no copy of the array).
template <class T>
void permute_in_place(std::vector<T>& v, std::vector<int>& from) {
  for (int start = 0; start < int(v.size()); start++) {
    if (from[start] < 0 || from[start] == start) continue;
    T held = std::move(v[start]);
    int d = start;
    while (from[d] != start) {
      const int s = from[d];
      v[d] = std::move(v[s]);
      from[d] = -1;
      d = s;
    }
    v[d] = std::move(held);
    from[d] = -1;
  }
}

// Lays the top-level primitives out in the hierarchy's leaf order (nodes and leaves), so that rays
// which visit neighbouring leaves read neighbouring memory: with 10^6 objects in parse order every
// leaf visit would be a cache miss. Only top-level leaves move; nothing else refers to them.
void order_items_like_bvh(SceneGeometry& geo) {
  CsgProgram& prog = geo.program;
  std::vector<int> moved;  // item indices, in hierarchy order
  for (int item : geo.bvh.items)
    if (item < int(geo.items.size()) && prog.nodes[geo.items[item]].is_leaf) moved.push_back(item);
  std::vector<int> node_slots, leaf_slots;
  for (int item : moved) {
    node_slots.push_back(geo.items[item]);
    leaf_slots.push_back(prog.nodes[geo.items[item]].leaf);
  }
  std::sort(node_slots.begin(), node_slots.end());
  std::sort(leaf_slots.begin(), leaf_slots.end());
  std::vector<int> node_from(prog.nodes.size(), -1), leaf_from(prog.leaves.size(), -1);
  for (size_t k = 0; k < moved.size(); k++) {
    const int node = geo.items[moved[k]];
    node_from[node_slots[k]] = node;
    leaf_from[leaf_slots[k]] = prog.nodes[node].leaf;
    geo.items[moved[k]] = node_slots[k];
  }
  permute_in_place(prog.nodes, node_from);
  permute_in_place(prog.leaves, leaf_from);
  for (size_t k = 0; k < moved.size(); k++) prog.nodes[node_slots[k]].leaf = leaf_slots[k];
}

// The same for the compact spheres: their item numbers follow the hierarchy's leaf order.
void order_spheres_like_bvh(SceneGeometry& geo) {
  const int first = int(geo.items.size()), count = int(geo.spheres.size());
  std::vector<int> from, renumber(count, -1);  // from[new] = old; renumber[old] = new
  from.reserve(count);
  auto place = [&](int old) {
    renumber[old] = int(from.size());
    from.push_back(old);
  };
  for (int item : geo.bvh.items)
    if (item >= first) place(item - first);
  for (int k = 0; k < count; k++)
    if (renumber[k] < 0) place(k);  // not in the hierarchy (empty or unbounded boxes)
  permute_in_place(geo.spheres, from);
  auto renumber_items = [&](std::vector<int>& list) {
    for (int& item : list)
      if (item >= first) item = first + renumber[item - first];
  };
  renumber_items(geo.bvh.items);
  renumber_items(geo.unbounded);
}

// The surface box of an item (what the accelerators hold and early hits are judged by).
Aabb item_box(const SceneGeometry& geo, int item) {
  const int regular = int(geo.items.size());
  return item < regular ? geo.program.nodes[geo.items[item]].surface_box : bounds(geo.spheres[item - regular].sphere);
}

// The shape index of an item, which decides between hits at equal t.
int item_shape(const SceneGeometry& geo, int item) {
  const int regular = int(geo.items.size());
  return item < regular ? geo.program.nodes[geo.items[item]].shape : geo.spheres[item - regular].shape;
}

// True when the item's inside lies within its box in the accelerators, so that a point query
// may skip it wherever that box does not hold the point (compact spheres always qualify).
bool inside_within_box(const SceneGeometry& geo, int item) {
  const Aabb box = item_box(geo, item);
  if (is_empty(box) || is_unbounded(box)) return false;  // not in the hierarchy
  if (item >= int(geo.items.size())) return true;
  const CsgNode& n = geo.program.nodes[geo.items[item]];
  return !n.outer && n.bound_count == 0 && glm::all(glm::greaterThanEqual(n.box.lo, box.lo)) &&
         glm::all(glm::lessThanEqual(n.box.hi, box.hi));
}

// The first visible crossing of a compact sphere in (lo, hi), exactly as nearest_surface finds it
// for the same sphere compiled into a leaf; `entry` gets where the ray enters the sphere's box.
// The leaf's box test comes first there; here it runs only on a hit, which gives the same answer.
std::optional<CsgEvent> sphere_surface(const SphereItem& s, const CsgRay& cr, double lo, double hi, uint32_t skip,
                                       double& entry) {
  if (s.flags & skip) return std::nullopt;
  const std::optional<Crossing> c = first_crossing(cr.ray, s.sphere, lo, hi, false);
  if (!c) return std::nullopt;
  if (!hit_box(cr.box_ray, bounds(s.sphere), lo, hi, &entry)) return std::nullopt;
  return CsgEvent{c->t, c->normal, kNoNode, c->face, c->u, c->v, false, false};
}

Hit make_hit(const SceneGeometry& geo, const Ray& ray, int item, const CsgEvent& e) {
  Hit hit;
  hit.t = e.t;
  hit.point = ray_at(ray, e.t);
  hit.face = e.face;
  hit.bary_u = e.u;
  hit.bary_v = e.v;
  if (item >= int(geo.items.size())) {
    hit.sphere_item = item - int(geo.items.size());
    hit.shape = geo.spheres[hit.sphere_item].shape;
    hit.normal = hit.shading_normal = unit_or_up(e.normal);
    return hit;
  }
  hit.shape = geo.program.nodes[e.leaf_node].shape;
  hit.leaf_node = e.leaf_node;
  event_normals(geo.program, e, hit.normal, hit.shading_normal);
  return hit;
}

// Item windows reach this far past the best hit, relative to the ray's scale: a thousand times the
// coincidence tolerance of csg.cpp and far below any feature of a scene.
constexpr double kWindowSlack = 1e-6;

// Visits the finite items the ray may meet, through whichever accelerator was built.
template <class Visit>
bool visit_finite(const SceneGeometry& geo, const CsgRay& cr, double t_min, double& t_max, QueryScratch& scratch,
                  Visit&& visit) {
  if (geo.accel == Accel::none) return false;  // every item is in `unbounded`
  if (geo.accel == Accel::grid) return traverse_grid(geo.grid, cr.ray, t_min, t_max, scratch.mailbox, visit);
  return traverse_bvh(geo.bvh, cr.box_ray, t_min, t_max, visit, &scratch.box_tests);
}

// POV-Ray's box of a primitive under its own transform: the folded solid's box where the transform
// folds in, else the box in its own space through the transform.
template <class Solid>
Aabb pov_solid_bounds(const Solid& solid, const Transform& own) {
  PrepareContext ctx;
  ctx.bounds_only = true;
  const auto moved = prepare(solid, own, ctx);
  if (moved.folded) return culling_box(moved.geom);
  return transform_bounds(own, culling_box(prepare(solid, Transform{}, ctx).geom));
}

// The box an axis-aligned plane gives an intersection it is part of (POV-Ray's
// Compute_Plane_Min_Max): its half-space along that axis; infinite for any other plane. The plane
// under its own transform, in its parent's space.
Aabb pov_plane_bounds(const Plane& plane, const Transform& own) {
  const Vec3 n0 = glm::normalize(plane.normal);
  const Vec3 n = Vec3(glm::transpose(own.inv) * glm::dvec4(n0, 0.0));
  const Vec3 on_plane = apply_point(own.m, n0 * plane.distance);
  const double d = glm::dot(n, on_plane);
  Aabb b{Vec3(-kInfinity), Vec3(kInfinity)};
  constexpr double kAxisEpsilon = 1e-10;  // POV-Ray's EPSILON
  for (int axis = 0; axis < 3; axis++) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    if (std::abs(n[a1]) >= kAxisEpsilon || std::abs(n[a2]) >= kAxisEpsilon) continue;
    if (n[axis] > 0.0) b.hi[axis] = d / n[axis];
    else if (n[axis] < 0.0) b.lo[axis] = d / n[axis];
  }
  return b;
}

// POV-Ray's box of a CSG operation in its own space: the union of its operands' boxes, or for an
// intersection (and a difference) the meet of the operands' that are not inverted, where an
// axis-aligned plane counts as its half-space.
Aabb pov_csg_bounds(const ShapeSet& set, const Csg& csg) {
  const bool meet = csg.op == CsgOp::intersection_op || csg.op == CsgOp::difference_op;
  Aabb b = meet ? Aabb{Vec3(-kInfinity), Vec3(kInfinity)} : Aabb{};
  for (size_t i = 0; i < csg.children.size(); i++) {
    const int child = csg.children[i];
    const Shape& shape = set.shapes[child];
    const bool inverted = shape.inverse != (csg.op == CsgOp::difference_op && i > 0);
    const Plane* plane = std::get_if<Plane>(&shape.geom);
    if (!meet) b = merge(b, pov_bounds(set, child));
    else if (!inverted && plane && shape.clipped_by.empty())
      b = intersect_bounds(b, pov_plane_bounds(*plane, transform_of(set, shape)));
    else if (!inverted) b = intersect_bounds(b, pov_bounds(set, child));
  }
  return b;
}

// The nearest hit of intersect, over the items `visit_items(test)` hands to `test(item, t_far)`
// (it may lower t_far to the best t so far, for the accelerators' pruning).
template <class VisitItems>
std::optional<Hit> nearest_among(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max,
                                 uint32_t skip_flags, QueryScratch& scratch, VisitItems&& visit_items) {
  // The answer must not depend on the order the accelerator visits items in (the BVH and the
  // grid give the same pixels). Three rules make it so:
  // - of equal t the lower item index wins;
  // - each item is evaluated over a window reaching kWindowSlack past the best t, so a CSG
  //   object's coincident-surface cluster at the best t (csg.cpp, kCoincidentRel) is never cut by
  //   where the window happens to end;
  // - a surface that lies before the ray enters its object's culling box (an early hit) is found
  //   only when the box is entered before the window ends, which depends on the hits found so far.
  //   Early hits are kept aside and count when their box entry lies before the nearest ordinary
  //   hit, which every visiting order finds the same (POV-Ray's rule, made order-free).
  const CsgRay cr = make_csg_ray(ray);
  double scale = -1.0;  // ray_length_scale, worked out at the first hit (most rays of a big scene find none)
  const int regular = int(geo.items.size());
  std::optional<CsgEvent> best;
  int best_item = 0;
  double t_best = t_max;
  scratch.early.clear();
  auto better = [&](double t, int item) {
    return !best || t < t_best || (t == t_best && item_shape(geo, item) < item_shape(geo, best_item));
  };
  auto test = [&](int item, double& t_far) {
    scratch.object_tests++;
    if (best && scale < 0.0) scale = length_scale(cr);
    const double hi = best ? std::min(t_max, t_best + kWindowSlack * (scale + std::abs(t_best))) : t_max;
    double entry = t_min;
    std::optional<CsgEvent> e;
    if (item < regular) {
      const int node = geo.items[item];
      // The entry into the surface box from t_min on does not depend on where the window ends.
      e = nearest_surface(geo.program, node, cr, t_min, hi, skip_flags, scratch.csg, false, &entry);
      if (!e) return false;
    } else {
      e = sphere_surface(geo.spheres[item - regular], cr, t_min, hi, skip_flags, entry);
      if (!e) return false;
    }
    if (e->t < entry) {
      scratch.early.push_back({entry, item, *e});
    } else if (better(e->t, item)) {
      best = e;
      best_item = item;
      t_best = e->t;
      t_far = t_best;
    }
    return false;
  };
  visit_items(cr, t_best, test);
  const double t_ordinary = t_best;
  for (const EarlyHit& h : scratch.early) {
    if (!(h.entry < t_ordinary)) continue;
    if (better(h.event.t, h.item)) {
      best = h.event;
      best_item = h.item;
      t_best = h.event.t;
    }
  }
  if (!best) return std::nullopt;
  return make_hit(geo, ray, best_item, *best);
}

QueryScratch& thread_scratch() {
  thread_local QueryScratch scratch;
  return scratch;
}

}  // namespace

Aabb shape_bounds(const ShapeSet& set, int index) {
  CsgProgram program;
  program.prepare.bounds_only = true;
  const int node = compile_shape(set, index, CompileParent{}, false, program);
  return program.nodes[node].surface_box;
}

Aabb pov_bounds(const ShapeSet& set, int index) {
  const Shape& shape = set.shapes[index];
  const Transform& own = transform_of(set, shape);
  auto moved = [&](const Aabb& b) { return is_empty(b) ? b : transform_bounds(own, b); };
  Aabb b = std::visit(
      [&](const auto& geom) {
        if constexpr (std::is_same_v<std::decay_t<decltype(geom)>, Csg>)
          return shape.inverse ? Aabb{Vec3(-kInfinity), Vec3(kInfinity)} : moved(pov_csg_bounds(set, geom));
        else
          return pov_solid_bounds(geom, own);
      },
      shape.geom);
  // clipped_by and bounded_by objects (in the shape's own space) shrink the box to theirs.
  for (const auto* list : {&shape.clipped_by, &shape.bounded_by})
    for (int other : *list)
      if (!set.shapes[other].inverse) b = intersect_bounds(b, moved(pov_bounds(set, other)));
  return b;
}

SceneGeometry build_geometry(ShapeSet set) { return build_geometry(std::move(set), GeometryOptions{}); }

SceneGeometry build_geometry(ShapeSet set, const GeometryOptions& options) {
  SceneGeometry geo;
  geo.program.remove_primitive_bounds = options.remove_bounds;
  // Each shape becomes one node, so grow the big arrays once (doubling would hold two copies).
  geo.program.nodes.reserve(set.shapes.size());
  geo.program.leaves.reserve(set.shapes.size());
  geo.items.reserve(set.roots.size());
  for (int root : set.roots) add_items(set, root, Transform{}, 0, geo);
  const int shape_count = int(set.shapes.size());
  geo.shape_materials.reserve(set.shapes.size() + set.spheres.size());
  for (const Shape& shape : set.shapes) geo.shape_materials.push_back(shape.material);
  geo.spheres.reserve(geo.spheres.size() + set.spheres.size());
  for (size_t k = 0; k < set.spheres.size(); k++) {
    const SphereObject& s = set.spheres[k];
    geo.shape_materials.push_back(s.material);
    geo.spheres.push_back({s.sphere, shape_count + int(k), s.flags});
  }
  set = ShapeSet{};  // all compiled: the hierarchy below needs the room more
  geo.accel = options.accel;
  const int item_count = int(geo.items.size() + geo.spheres.size());
  std::vector<int> finite;
  for (int i = 0; i < item_count; i++) {
    const Aabb b = item_box(geo, i);
    if (is_empty(b)) continue;  // nothing visible
    if (is_unbounded(b) || geo.accel == Accel::none) geo.unbounded.push_back(i);
    else finite.push_back(i);
  }
  if (geo.accel == Accel::grid) {
    std::vector<Aabb> item_boxes(item_count);
    for (int i : finite) item_boxes[i] = item_box(geo, i);
    geo.grid = make_grid(item_boxes);
  } else if (geo.accel == Accel::bvh) {
    // Leaves of about two objects: a third fewer nodes than the default's single objects (10^6
    // spheres: 118 MB at the peak instead of 147 MB) for the same render time (bench/scaling).
    // (Leaves of one object below 2^18 objects gave 7 % fewer instructions on csg_field and
    // deep_glass, but changed the photons of lights/glassthing.pov: the tree's shape reaches them.)
    BvhSettings top;
    top.item_cost = 0.5;
    geo.bvh = make_bvh(int(finite.size()), [&](int i) { return item_box(geo, finite[i]); }, top);
    for (int& item : geo.bvh.items) item = finite[item];
    finite = {};
    order_items_like_bvh(geo);
    order_spheres_like_bvh(geo);
    for (int i = 0; i < item_count; i++)
      if (!inside_within_box(geo, i)) geo.inside_anywhere.push_back(i);
  }
  return geo;
}

std::optional<Hit> intersect(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max,
                             uint32_t skip_flags, QueryScratch& scratch) {
  return nearest_among(geo, ray, t_min, t_max, skip_flags, scratch, [&](const CsgRay& cr, const double& t_best, auto& test) {
    double t_unused = t_max;
    for (int item : geo.unbounded) test(item, t_unused);
    double t_far = t_best;
    visit_finite(geo, cr, t_min, t_far, scratch, test);
  });
}

void segment_items(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags,
                   QueryScratch& scratch, std::vector<int>& items) {
  const CsgRay cr = make_csg_ray(ray);
  const int regular = int(geo.items.size());
  items.clear();
  // An item is kept when its surface box meets the segment, or for a compact sphere its span on
  // the line does; rays along the segment differ from this one by rounding only, far less than
  // the segment's own ends, which the callers leave a tolerance beyond.
  auto keep = [&](int item) {
    if (item >= regular) {
      const SphereItem& s = geo.spheres[item - regular];
      if (s.flags & skip_flags) return false;
      const std::optional<Span> span = intersect_span(ray, s.sphere);
      return span && span->exit.t >= t_min && span->enter.t <= t_max;
    }
    const CsgNode& n = geo.program.nodes[geo.items[item]];
    return !(n.flags & skip_flags) && hit_box(cr.box_ray, n.surface_box, t_min, t_max);
  };
  for (int item : geo.unbounded)
    if (keep(item)) items.push_back(item);
  double t_far = t_max;
  visit_finite(geo, cr, t_min, t_far, scratch, [&](int item, double&) {
    if (keep(item)) items.push_back(item);
    return false;
  });
}

std::optional<Hit> intersect_items(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max,
                                   uint32_t skip_flags, QueryScratch& scratch, const std::vector<int>& items) {
  return nearest_among(geo, ray, t_min, t_max, skip_flags, scratch, [&](const CsgRay&, const double&, auto& test) {
    double t_unused = t_max;
    for (int item : items) test(item, t_unused);
  });
}

std::optional<Hit> intersect(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max,
                             uint32_t skip_flags) {
  return intersect(geo, ray, t_min, t_max, skip_flags, thread_scratch());
}

bool occluded(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags,
              QueryScratch& scratch, ShadowCache& cache) {
  const CsgRay cr = make_csg_ray(ray);
  const int regular = int(geo.items.size());
  auto test = [&](int item, double& t_far) {
    scratch.object_tests++;
    if (item >= regular) {
      double entry;
      return sphere_surface(geo.spheres[item - regular], cr, t_min, t_far, skip_flags, entry).has_value();
    }
    return nearest_surface(geo.program, geo.items[item], cr, t_min, t_far, skip_flags, scratch.csg, true)
        .has_value();
  };
  double t_far = t_max;
  // Neighbouring shadow rays are usually blocked by the same object: try it first.
  if (cache.item >= 0 && cache.item < regular + int(geo.spheres.size()) && test(cache.item, t_far)) return true;
  auto remember = [&](int item, double& tf) {
    if (item == cache.item || !test(item, tf)) return false;
    cache.item = item;
    return true;
  };
  for (int item : geo.unbounded)
    if (remember(item, t_far)) return true;
  return visit_finite(geo, cr, t_min, t_far, scratch, remember);
}

bool occluded(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags,
              QueryScratch& scratch) {
  ShadowCache none;
  return occluded(geo, ray, t_min, t_max, skip_flags, scratch, none);
}

bool occluded(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags) {
  return occluded(geo, ray, t_min, t_max, skip_flags, thread_scratch());
}

bool inside_any(const SceneGeometry& geo, const Vec3& point) { return !containing_shapes(geo, point).empty(); }

std::vector<int> containing_shapes(const SceneGeometry& geo, const Vec3& point, uint32_t skip_flags) {
  std::vector<int> found;
  containing_shapes(geo, point, skip_flags, found);
  return found;
}

void containing_shapes(const SceneGeometry& geo, const Vec3& point, uint32_t skip_flags, std::vector<int>& found) {
  found.clear();
  const int regular = int(geo.items.size());
  auto test = [&](int item) {
    if (item < regular) {
      const CsgNode& n = geo.program.nodes[geo.items[item]];
      if (!(n.flags & skip_flags) && inside(geo.program, geo.items[item], point)) found.push_back(n.shape);
    } else {
      const SphereItem& s = geo.spheres[item - regular];
      if (!(s.flags & skip_flags) && inside(point, s.sphere)) found.push_back(s.shape);
    }
  };
  if (geo.accel == Accel::bvh) {
    // Through the hierarchy (an orthographic camera asks this for every ray).
    for (int item : geo.inside_anywhere) test(item);
    visit_bvh_point(geo.bvh, point, [&](int item) {
      if (inside_within_box(geo, item)) test(item);
    });
  } else {
    for (int item = 0; item < regular + int(geo.spheres.size()); item++) test(item);
  }
  std::sort(found.begin(), found.end());
}

}  // namespace solidray
