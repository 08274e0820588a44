#include "geometry/scene_geometry.h"

#include <algorithm>

namespace solidray {
namespace {

// A union without clipped_by/bounded_by/inverse at the top level is just its children: POV-Ray
// links them to the scene one by one, and so do we (composing transforms and flags).
void add_items(const ShapeSet& set, int index, const Transform& parent, uint32_t flags, SceneGeometry& geo) {
  const Shape& shape = set.shapes[index];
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

// Lays the top-level primitives out in the hierarchy's leaf order (nodes and leaves), so that rays
// which visit neighbouring leaves read neighbouring memory: with 10^6 objects in parse order every
// leaf visit would be a cache miss. Only top-level leaves move; nothing else refers to them.
void order_items_like_bvh(SceneGeometry& geo) {
  CsgProgram& prog = geo.program;
  std::vector<int> moved;  // item indices, in hierarchy order
  for (int item : geo.bvh.items)
    if (prog.nodes[geo.items[item]].is_leaf) moved.push_back(item);
  std::vector<int> node_slots, leaf_slots;
  for (int item : moved) {
    node_slots.push_back(geo.items[item]);
    leaf_slots.push_back(prog.nodes[geo.items[item]].leaf);
  }
  std::sort(node_slots.begin(), node_slots.end());
  std::sort(leaf_slots.begin(), leaf_slots.end());
  std::vector<CsgNode> nodes(moved.size());
  std::vector<CsgLeaf> leaves(moved.size());
  for (size_t k = 0; k < moved.size(); k++) {
    nodes[k] = prog.nodes[geo.items[moved[k]]];
    leaves[k] = std::move(prog.leaves[nodes[k].leaf]);
  }
  for (size_t k = 0; k < moved.size(); k++) {
    nodes[k].leaf = leaf_slots[k];
    prog.nodes[node_slots[k]] = nodes[k];
    prog.leaves[leaf_slots[k]] = std::move(leaves[k]);
    geo.items[moved[k]] = node_slots[k];
  }
}

Hit make_hit(const SceneGeometry& geo, const Ray& ray, const CsgEvent& e) {
  Hit hit;
  hit.t = e.t;
  hit.point = ray_at(ray, e.t);
  hit.shape = geo.program.nodes[e.leaf_node].shape;
  hit.face = e.face;
  event_normals(geo.program, e, hit.normal, hit.shading_normal);
  return hit;
}

QueryScratch& thread_scratch() {
  thread_local QueryScratch scratch;
  return scratch;
}

}  // namespace

Aabb shape_bounds(const ShapeSet& set, int index) {
  CsgProgram program;
  program.bounds_only = true;
  const int node = compile_shape(set, index, CompileParent{}, false, program);
  return program.nodes[node].surface_box;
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
  geo.shape_materials.reserve(set.shapes.size());
  for (const Shape& shape : set.shapes) geo.shape_materials.push_back(shape.material);
  set = ShapeSet{};  // all compiled: the hierarchy below needs the room more
  std::vector<Aabb> boxes;
  std::vector<int> finite;
  for (int i = 0; i < int(geo.items.size()); i++) {
    const Aabb& b = geo.program.nodes[geo.items[i]].surface_box;
    if (is_empty(b)) continue;  // nothing visible
    if (is_unbounded(b)) {
      geo.unbounded.push_back(i);
    } else {
      boxes.push_back(b);
      finite.push_back(i);
    }
  }
  geo.bvh = make_bvh(boxes);
  for (int& item : geo.bvh.items) item = finite[item];
  order_items_like_bvh(geo);
  return geo;
}

std::optional<Hit> intersect(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max,
                             uint32_t skip_flags, QueryScratch& scratch) {
  const CsgRay cr = make_csg_ray(ray);
  std::optional<CsgEvent> best;
  double t_best = t_max;
  auto test = [&](int item, double& t_far) {
    if (auto e = nearest_surface(geo.program, geo.items[item], cr, t_min, t_far, skip_flags, scratch.csg)) {
      best = e;
      t_far = e->t;
    }
    return false;
  };
  for (int item : geo.unbounded) test(item, t_best);
  traverse_bvh(geo.bvh, cr.box_ray, t_min, t_best, test);
  if (!best) return std::nullopt;
  return make_hit(geo, ray, *best);
}

std::optional<Hit> intersect(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max,
                             uint32_t skip_flags) {
  return intersect(geo, ray, t_min, t_max, skip_flags, thread_scratch());
}

bool occluded(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags,
              QueryScratch& scratch, ShadowCache& cache) {
  const CsgRay cr = make_csg_ray(ray);
  auto test = [&](int item, double& t_far) {
    return nearest_surface(geo.program, geo.items[item], cr, t_min, t_far, skip_flags, scratch.csg, true)
        .has_value();
  };
  double t_far = t_max;
  // Neighbouring shadow rays are usually blocked by the same object: try it first.
  if (cache.item >= 0 && cache.item < int(geo.items.size()) && test(cache.item, t_far)) return true;
  auto remember = [&](int item, double& tf) {
    if (item == cache.item || !test(item, tf)) return false;
    cache.item = item;
    return true;
  };
  for (int item : geo.unbounded)
    if (remember(item, t_far)) return true;
  return traverse_bvh(geo.bvh, cr.box_ray, t_min, t_far, remember);
}

bool occluded(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags,
              QueryScratch& scratch) {
  ShadowCache none;
  return occluded(geo, ray, t_min, t_max, skip_flags, scratch, none);
}

bool occluded(const SceneGeometry& geo, const Ray& ray, double t_min, double t_max, uint32_t skip_flags) {
  return occluded(geo, ray, t_min, t_max, skip_flags, thread_scratch());
}

bool inside_any(const SceneGeometry& geo, const Vec3& point) {
  for (int item : geo.items)
    if (inside(geo.program, item, point)) return true;
  return false;
}

}  // namespace solidray
