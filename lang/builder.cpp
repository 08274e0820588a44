// Turns the parsed object trees into the flat SceneDesc: shapes by index, one Material per
// distinct texture/interior, textures inherited down CSG trees, lights collected from anywhere.
#include "lang/parser_impl.h"
#include "lang/patterns.h"

#include <map>

namespace solidray {

namespace {

struct Builder {
  SceneDesc& scene;
  std::map<std::pair<const TextureValue*, const ObjectNode*>, int> material_ids;

  // The Material index for a texture and the node whose interior applies (null: default interior).
  int material_for(const std::shared_ptr<const TextureValue>& tex, const ObjectNode* interior_owner) {
    auto key = std::make_pair(tex.get(), interior_owner);
    auto it = material_ids.find(key);
    if (it != material_ids.end()) return it->second;
    Material m;
    m.layers = tex->layers;
    if (interior_owner) m.interior = *interior_owner->interior;
    scene.materials.push_back(std::move(m));
    int id = static_cast<int>(scene.materials.size()) - 1;
    material_ids.emplace(key, id);
    return id;
  }

  // Emits a node and its children; returns its index or kNoShape for a light.
  // `world` is the composed transform of the parents (lights need it; shapes keep their own).
  int emit(const ObjectNode& n, const std::shared_ptr<const TextureValue>& inherited_tex,
           const ObjectNode* inherited_interior, const Transform& parents) {
    if (n.light) {
      LightDesc l = *n.light;
      l.position = apply_point(parents.m, l.position);
      l.point_at = apply_point(parents.m, l.point_at);
      scene.lights.push_back(l);
      return kNoShape;
    }
    // A node's own texture lives in its parent's space: the parents' transforms move it to the
    // world; an inherited texture is already there.
    const auto tex = n.texture ? transform_texture(n.texture, parents) : inherited_tex;
    const ObjectNode* interior = n.interior ? &n : inherited_interior;
    Shape s;
    s.geom = *n.geom;
    s.world_from_object = n.transform;
    s.inverse = n.inverse;
    s.flags = n.flags;
    s.material = material_for(tex, interior);
    Transform here = then(n.transform, parents);
    std::vector<int> kids;
    for (const auto& c : n.children) {
      int id = emit(*c, tex, interior, here);
      if (id != kNoShape) kids.push_back(id);
    }
    std::vector<int> clips, bounds;
    for (const auto& c : n.clipped_by) {
      int id = emit(*c, tex, interior, here);
      if (id != kNoShape) clips.push_back(id);
    }
    for (const auto& c : n.bounded_by) {
      int id = emit(*c, tex, interior, here);
      if (id != kNoShape) bounds.push_back(id);
    }
    if (auto* csg = std::get_if<Csg>(&s.geom)) csg->children = kids;
    s.clipped_by = clips;
    s.bounded_by = bounds;
    scene.shapes.shapes.push_back(std::move(s));
    return static_cast<int>(scene.shapes.shapes.size()) - 1;
  }
};

}  // namespace

void Parser::build_scene() {
  Builder b{scene_, {}};
  for (size_t i = 0; i < roots_.size(); i++) {
    int id = b.emit(*roots_[i], root_default_textures_[i], nullptr, Transform{});
    if (id != kNoShape) scene_.shapes.roots.push_back(id);
  }
  scene_.version = version_;
}

}  // namespace solidray
