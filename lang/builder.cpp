// Turns the parsed object trees into the flat SceneDesc: shapes by index, one Material per
// distinct texture/interior, textures inherited down CSG trees, lights collected from anywhere.
#include "lang/patterns.h"
#include "lang/media_parser.h"
#include "lang/solids.h"

#include <atomic>
#include <deque>
#include <unordered_map>

namespace solidray {

Material material_of(const TextureValue& tex) {
  Material m;
  m.layers = tex.layers;
  if (tex.patterned()) m.pattern = std::make_shared<PatternDesc>(tex.pattern);
  m.texture_map = tex.texture_map;
  return m;
}

namespace {

// True when a material evaluates some pattern at the surface's uv: a layer's pigment or normal,
// its texture pattern, or a texture its map names (the pool's, to kMaxTextureNesting deep).
bool uses_uv(const Material& m, const std::vector<Material>& pool, int depth = 0) {
  for (const Texture& layer : m.layers)
    if (layer.pigment.pattern.uv_mapping || (layer.normal && layer.normal->pattern.uv_mapping)) return true;
  if (m.pattern && m.pattern->uv_mapping) return true;
  if (depth >= kMaxTextureNesting) return false;
  for (const TextureMapEntry& e : m.texture_map)
    if (e.texture >= 0 && e.texture < int(pool.size()) && uses_uv(pool[e.texture], pool, depth + 1)) return true;
  const int i = m.interior_texture;
  return i >= 0 && i < int(pool.size()) && uses_uv(pool[i], pool, depth + 1);
}

}  // namespace

static uint64_t next_build_id() {
  static std::atomic<uint64_t> last{0};
  return ++last;
}

// Builder state that lives from the first top-level object to the last.
struct SceneBuilder {
  SceneDesc& scene;
  // Material per (texture, interior) so shared textures share a Material; the textures are kept
  // alive here because the parse trees are freed while building (a freed address could be reused).
  struct Key {
    const TextureValue* tex;
    const TextureValue* interior_tex;
    bool has_interior;
    bool hollow, double_illuminate;
    double ior, fade_distance, fade_power;
    Vec3 fade_color;
    double caustics;
    const Interior* media;  // the interior holding media (each is its own), or null
    int light_group;
    bool global_lights;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      size_t h = std::hash<const void*>{}(k.tex) ^ std::hash<const void*>{}(k.interior_tex) * 31u;
      for (double d : {k.ior, k.fade_distance, k.fade_power, k.fade_color.x, k.fade_color.y, k.fade_color.z, k.caustics})
        h = h * 1000003u ^ std::hash<double>{}(d);
      return h ^ static_cast<size_t>(k.has_interior) ^ static_cast<size_t>(k.hollow) << 1 ^
             static_cast<size_t>(k.double_illuminate) << 2 ^ static_cast<size_t>(k.light_group) << 3 ^
             static_cast<size_t>(k.global_lights) << 40;
    }
  };
  std::unordered_map<Key, int, KeyHash> material_ids;
  std::vector<std::shared_ptr<const TextureValue>> keep_alive;
  // The interiors of the objects written with one, moved by their parents' transforms (media
  // densities follow the object); a deque, so the addresses the keys hold stay valid.
  std::deque<Interior> placed_interiors;
  // This build's number for the textures' material caches (never 0, which marks "none").
  const uint64_t build_id = next_build_id();
  uint32_t material_flags_ = 0;  // kHollow, kDoubleIlluminate of the objects emit is inside
  // The light_group emit is inside: its number (0: none; groups are numbered from 1 as met) and
  // whether global lights light its objects. POV-Ray gives each object the lights of its
  // innermost group only, and the outermost group's global_lights setting.
  int light_groups_ = 0;
  int light_group_ = 0;
  bool global_lights_ = true;

  // The Material index for a texture, the interior texture (may be null) and the interior that
  // applies (null: the default interior), for an object with the given kHollow and
  // kDoubleIlluminate flags.
  int material_for(const std::shared_ptr<const TextureValue>& tex, const std::shared_ptr<const TextureValue>& itex,
                   const Interior* interior_owner, uint32_t flags) {
    const bool hollow = (flags & kHollow) != 0, double_illuminate = (flags & kDoubleIlluminate) != 0;
    // Fast path: most objects use the default interior; the texture remembers its Material.
    if (!interior_owner && !itex && !hollow && !double_illuminate && light_group_ == 0) {
      if (tex->material.index < 0 || tex->material.build != build_id) {
        scene.materials.push_back(material_of(*tex));
        tex->material.index = static_cast<int>(scene.materials.size()) - 1;
        tex->material.build = build_id;
      }
      return tex->material.index;
    }
    Interior in = interior_owner ? *interior_owner : Interior{};
    const Interior* media = in.media.empty() ? nullptr : interior_owner;
    Key key{tex.get(), itex.get(), interior_owner != nullptr, hollow, double_illuminate, in.ior, in.fade_distance,
            in.fade_power, in.fade_color, in.caustics, media, light_group_, global_lights_};
    auto it = material_ids.find(key);
    if (it != material_ids.end()) return it->second;
    Material m = material_of(*tex);
    m.interior = in;
    m.hollow = hollow;
    m.double_illuminate = double_illuminate;
    m.light_group = light_group_;
    m.global_lights = global_lights_;
    if (itex) {
      scene.texture_pool.push_back(material_of(*itex));
      m.interior_texture = static_cast<int>(scene.texture_pool.size()) - 1;
      keep_alive.push_back(itex);
    }
    scene.materials.push_back(std::move(m));
    int id = static_cast<int>(scene.materials.size()) - 1;
    material_ids.emplace(key, id);
    keep_alive.push_back(tex);
    return id;
  }

  // Whether materials[index] evaluates a pattern at the uv, remembered per material.
  std::vector<signed char> material_uv_{};
  bool material_uses_uv(int index) {
    // A texture's cached Material index may belong to another scene's builder (shapes_of_object
    // for trace() and min_extent reuses the parsed textures): no uv there.
    if (index < 0 || index >= int(scene.materials.size())) return false;
    if (int(material_uv_.size()) <= index) material_uv_.resize(size_t(index) + 1, -1);
    if (material_uv_[index] < 0) material_uv_[index] = uses_uv(scene.materials[index], scene.texture_pool);
    return material_uv_[index] != 0;
  }

  // Emits a light (of light_group `group`, 0 for a global one) and its looks_like object.
  int emit_light(const ObjectNode& n, const std::shared_ptr<const TextureValue>& inherited_tex,
                 const std::shared_ptr<const TextureValue>& inherited_itex, const Interior* inherited_interior,
                 const Transform& parents, int group) {
    LightDesc l = *n.light;
    l.position = apply_point(parents.m, l.position);
    l.point_at = apply_point(parents.m, l.point_at);
    l.projected_transform = then(l.projected_transform, parents);
    l.group = group;
    scene.lights.push_back(l);
    if (n.children.empty()) return kNoShape;
    return emit(*n.children[0], inherited_tex, inherited_itex, inherited_interior, parents);
  }

  // The materials of a multi-textured shape's parts (its textures live where `texture` does),
  // with the shape's interior and flags.
  void emit_part_materials(const ObjectNode& n, int shape, const Transform& parents, const Interior* interior) {
    SceneDesc::PartMaterials parts{shape, {}, n.geom && std::holds_alternative<Mesh>(*n.geom)};
    for (const auto& t : n.part_textures)
      parts.materials.push_back(t ? material_for(transform_texture(t, parents), nullptr, interior, material_flags_ | n.flags)
                                  : kNoMaterial);
    scene.part_materials.push_back(std::move(parts));
  }

  // Emits a node and its children; returns its index, or for a light kNoShape or the shape of its
  // looks_like object. A plain top-level sphere (`top`) goes into ShapeSet::spheres in compact
  // form instead, and kNoShape is returned.
  // `world` is the composed transform of the parents (lights need it; shapes keep their own).
  int emit(const ObjectNode& n, const std::shared_ptr<const TextureValue>& inherited_tex,
           const std::shared_ptr<const TextureValue>& inherited_itex, const Interior* inherited_interior,
           const Transform& parents, bool top = false) {
    if (n.light) return emit_light(n, inherited_tex, inherited_itex, inherited_interior, parents, 0);
    // A node's own texture lives in its parent's space: the parents' transforms move it to the
    // world; an inherited texture is already there.
    const auto tex = n.texture ? transform_texture(n.texture, parents) : inherited_tex;
    const auto itex = n.interior_texture ? transform_texture(n.interior_texture, parents) : inherited_itex;
    const Interior* interior = inherited_interior;
    if (n.interior) {
      placed_interiors.push_back(*n.interior);
      transform_media(placed_interiors.back().media, parents);
      interior = &placed_interiors.back();
    }
    Shape s;
    s.geom = *n.geom;
    s.inverse = n.inverse;
    s.flags = n.flags;
    // `hollow` and `double_illuminate` on a CSG hold for its parts too.
    const uint32_t outer_flags = material_flags_;
    material_flags_ |= n.flags & (kHollow | kDoubleIlluminate);
    s.material = material_for(tex, itex, interior, material_flags_);
    if (material_uses_uv(s.material)) s.flags |= kUvMapped;
    Transform here = then(n.transform, parents);
    if (top && n.children.empty() && n.clipped_by.empty() && n.bounded_by.empty()) {
      if (const auto sphere = compact_sphere(s, here, 0)) {
        scene.shapes.spheres.push_back(*sphere);
        if (n.flags & kPhotonTarget)
          scene.photon_targets.push_back({true, int(scene.shapes.spheres.size()) - 1, n.photon_spacing});
        material_flags_ = outer_flags;
        return kNoShape;
      }
    }
    const int outer_group = light_group_;
    const bool outer_global = global_lights_;
    const bool group = (n.flags & kLightGroup) != 0;
    if (group) {
      if (light_group_ == 0) global_lights_ = (n.flags & kGlobalLights) != 0;
      light_group_ = ++light_groups_;
    }
    std::vector<int> kids;
    for (const auto& c : n.children) {
      // A light_group's own lights (its direct children) light only its objects.
      int id = group && c->light ? emit_light(*c, tex, itex, interior, here, light_group_)
                                 : emit(*c, tex, itex, interior, here);
      if (id != kNoShape) kids.push_back(id);
    }
    std::vector<int> clips, bounds;
    for (const auto& c : n.clipped_by) {
      int id = emit(*c, tex, itex, interior, here);
      if (id != kNoShape) clips.push_back(id);
    }
    // bounded_by { clipped_by } links the two lists to the same objects (POV-Ray), and so do we.
    const bool linked = !n.bounded_by.empty() && n.bounded_by == n.clipped_by;
    if (linked) bounds = clips;
    for (size_t k = 0; k < n.bounded_by.size() && !linked; k++) {
      int id = emit(*n.bounded_by[k], tex, itex, interior, here);
      if (id != kNoShape) bounds.push_back(id);
    }
    material_flags_ = outer_flags;
    light_group_ = outer_group;
    global_lights_ = outer_global;
    if (auto* csg = std::get_if<Csg>(&s.geom)) csg->children = kids;
    s.clipped_by = clips;
    s.bounded_by = bounds;
    scene.shapes.shapes.push_back(std::move(s));
    const int id = static_cast<int>(scene.shapes.shapes.size()) - 1;
    set_transform(scene.shapes, id, n.transform);
    if (!n.part_textures.empty()) emit_part_materials(n, id, parents, interior);
    if (n.flags & kPhotonTarget) scene.photon_targets.push_back({false, id, n.photon_spacing});
    return id;
  }
};

std::pair<ShapeSet, int> shapes_of_object(const ObjectNode& obj) {
  SceneDesc scene;
  SceneBuilder builder{scene, {}, {}, {}};
  const auto texture = std::make_shared<const TextureValue>();
  const int root = builder.emit(obj, texture, nullptr, nullptr, Transform{});
  return {std::move(scene.shapes), root};
}

namespace {

// POV-Ray applies global_settings' noise_generator (unless a pattern names its own) and
// number_of_waves to every pattern, wherever global_settings stands in the file.
void set_globals(PatternDesc& p, const GlobalSettings& g) {
  apply_global_settings(p, g.noise_generator, g.number_of_waves);
}

void apply_global_pattern_settings(SceneDesc& scene) {
  const GlobalSettings& g = scene.settings;
  if (g.noise_generator == 2 && g.number_of_waves == 10) return;  // the defaults everywhere already
  auto set_material = [&](Material& m) {
    if (m.pattern) set_globals(*m.pattern, g);
    for (Texture& layer : m.layers) {
      set_globals(layer.pigment.pattern, g);
      if (layer.normal) {
        auto normal = std::make_shared<NormalDesc>(*layer.normal);
        set_globals(normal->pattern, g);
        layer.normal = normal;
      }
    }
  };
  for (Material& m : scene.materials) set_material(m);
  for (Material& m : scene.texture_pool) set_material(m);
  for (PigmentDesc& p : scene.pigment_pool) set_globals(p.pattern, g);
  for (NormalDesc& n : scene.normal_pool) set_globals(n.pattern, g);
  if (scene.camera.normal) set_globals(scene.camera.normal->pattern, g);
  if (scene.sky_sphere)
    for (PigmentDesc& p : scene.sky_sphere->pigments) set_globals(p.pattern, g);
}

}  // namespace

void Parser::emit_root(const ObjectNode& obj) {
  if (sink_.error_count() > 0) return;  // the scene is discarded: build nothing more
  if (!builder_) builder_ = std::make_shared<SceneBuilder>(SceneBuilder{scene_, {}, {}, {}});
  const int id = builder_->emit(obj, default_texture_, nullptr, nullptr, Transform{}, true);
  if (id != kNoShape) scene_.shapes.roots.push_back(id);
}

int Parser::add_pool_pigment(const PigmentDesc& p) {
  scene_.pigment_pool.push_back(p);
  return static_cast<int>(scene_.pigment_pool.size()) - 1;
}

int Parser::add_pool_normal(const NormalDesc& n) {
  scene_.normal_pool.push_back(n);
  return static_cast<int>(scene_.normal_pool.size()) - 1;
}

int Parser::pool_texture_nesting(int index) {
  // Entries name earlier pool textures (they are added before the map that holds them), so the
  // recursion ends; each answer is remembered.
  if (pool_texture_nesting_.size() < scene_.texture_pool.size())
    pool_texture_nesting_.resize(scene_.texture_pool.size(), -1);
  if (pool_texture_nesting_[static_cast<size_t>(index)] < 0) {
    int nesting = 0;
    for (const TextureMapEntry& e : scene_.texture_pool[static_cast<size_t>(index)].texture_map)
      if (e.texture >= 0 && e.texture < index) nesting = std::max(nesting, 1 + pool_texture_nesting(e.texture));
      else nesting = std::max(nesting, 1);
    pool_texture_nesting_[static_cast<size_t>(index)] = nesting;
  }
  return pool_texture_nesting_[static_cast<size_t>(index)];
}

int Parser::add_pool_texture(Material m) {
  scene_.texture_pool.push_back(std::move(m));
  return static_cast<int>(scene_.texture_pool.size()) - 1;
}

void Parser::build_scene() {
  builder_.reset();
  scene_.version = version_;
  apply_global_pattern_settings(scene_);
}

}  // namespace solidray
