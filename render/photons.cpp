#include "render/photons.h"
#include "render/hash.h"
#include "geometry/uv.h"

#include "render/pattern.h"
#include "render/spectral.h"
#include "render/trace.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

namespace solidray {
namespace {

constexpr double kEpsilon = 1e-10;     // POV-Ray's EPSILON
constexpr double kMaxDistance = 1e7;   // POV-Ray's MAX_DISTANCE

// ---------------------------------------------------------------------------------------------
// Deterministic stand-ins for POV-Ray's random numbers.

// A number in [0, 1) that depends only on the three keys.
double hash_unit(uint64_t a, uint64_t b, uint64_t c) {
  const uint64_t h = mix64(mix64(mix64(a + 0x9e3779b97f4a7c15ULL) ^ b) ^ c);
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

double greyscale(const Vec3& c) { return 0.297 * c.r + 0.589 * c.g + 0.114 * c.b; }
double max_component(const Vec3& v) { return std::max({v.x, v.y, v.z}); }

// Rotation of v about the unit axis by angle (radians).
Vec3 rotate_about(const Vec3& v, const Vec3& axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + glm::cross(axis, v) * s + axis * (glm::dot(axis, v) * (1.0 - c));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The kd-tree.

PhotonMap::PhotonMap(std::vector<Photon> photons) : photons_(std::move(photons)), axis_(photons_.size(), 0) {
  if (!photons_.empty()) build(0, int(photons_.size()) - 1);
}

void PhotonMap::build(int lo, int hi) {
  // Split the range at its median along its widest axis (POV-Ray's sortAndSubdivide).
  while (lo <= hi) {
    Vec3 mn(kInfinity), mx(-kInfinity);
    for (int i = lo; i <= hi; i++) {
      mn = glm::min(mn, photons_[size_t(i)].point);
      mx = glm::max(mx, photons_[size_t(i)].point);
    }
    const Vec3 extent = mx - mn;
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    const int mid = (lo + hi) >> 1;
    std::nth_element(photons_.begin() + lo, photons_.begin() + mid, photons_.begin() + hi + 1,
                     [axis](const Photon& a, const Photon& b) { return a.point[axis] < b.point[axis]; });
    axis_[size_t(mid)] = uint8_t(axis);
    build(lo, mid - 1);
    lo = mid + 1;  // the right half iteratively
  }
}

double PhotonMap::gather(const Vec3& p, double radius, int max_count, const Vec3* normal,
                         std::vector<GatheredPhoton>& out) const {
  out.clear();
  if (photons_.empty() || max_count <= 0) return radius;
  double dmax = radius * radius;  // squared reach; shrinks once the heap is full
  double reach = radius;
  struct Range {
    int lo, hi;
  };
  Range stack[64];
  int top = 0;
  stack[top++] = {0, int(photons_.size()) - 1};
  while (top > 0) {
    const Range r = stack[--top];
    if (r.lo > r.hi) continue;
    const int mid = (r.lo + r.hi) >> 1;
    const Photon& ph = photons_[size_t(mid)];
    const int axis = axis_[size_t(mid)];
    const Vec3 v = ph.point - p;
    double d = glm::dot(v, v);
    if (normal) d += std::abs(glm::dot(*normal, v)) * d * 16.0;
    if (d < dmax) {
      if (int(out.size()) < max_count) {
        out.push_back({d, mid});
        std::push_heap(out.begin(), out.end());
      } else {
        // More than max_count within the radius: from now on only the nearest max_count are
        // kept and the reach is that of the farthest of them (POV-Ray's FullPQInsert, which
        // returns that reach as the radius).
        if (d < out.front().first) {
          std::pop_heap(out.begin(), out.end());
          out.back() = {d, mid};
          std::push_heap(out.begin(), out.end());
        }
        dmax = out.front().first;
        reach = std::sqrt(dmax);
      }
    }
    // Near side last, so it is searched first.
    const double delta = p[axis] - ph.point[axis];
    const bool left_first = delta < 0.0;
    const Range left{r.lo, mid - 1}, right{mid + 1, r.hi};
    const bool left_ok = p[axis] - reach < ph.point[axis];
    const bool right_ok = p[axis] + reach > ph.point[axis];
    if (top + 2 > 64) continue;  // cannot happen: the tree is balanced
    if (left_first) {
      if (right_ok) stack[top++] = right;
      if (left_ok) stack[top++] = left;
    } else {
      if (left_ok) stack[top++] = left;
      if (right_ok) stack[top++] = right;
    }
  }
  return reach;
}

// ---------------------------------------------------------------------------------------------
// Which shapes are targets.

namespace {

void mark_shapes(const ShapeSet& set, int shape, uint32_t inherited, int target, PhotonShapes& out,
                 const std::map<int, double>& spacing) {
  const Shape& s = set.shapes[size_t(shape)];
  const uint32_t flags = inherited | s.flags;
  if (target < 0 && (s.flags & kPhotonTarget)) {
    // POV-Ray shoots at the outermost target of a tree, never at targets inside it.
    auto it = spacing.find(shape);
    out.targets.push_back({pov_bounds(set, shape), it != spacing.end() ? it->second : 1.0, flags});
    target = int(out.targets.size()) - 1;
  }
  out.flags[size_t(shape)] = flags;
  out.target[size_t(shape)] = target;
  if (const auto* csg = std::get_if<Csg>(&s.geom))
    for (int child : csg->children) mark_shapes(set, child, flags, target, out, spacing);
}

}  // namespace

PhotonShapes photon_shapes_of(const SceneDesc& desc) {
  PhotonShapes out;
  const ShapeSet& set = desc.shapes;
  const size_t count = set.shapes.size() + set.spheres.size();
  out.flags.assign(count, 0);
  out.target.assign(count, -1);
  std::map<int, double> shape_spacing, sphere_spacing;
  for (const PhotonTargetDesc& t : desc.photon_targets) (t.sphere ? sphere_spacing : shape_spacing)[t.index] = t.spacing;
  for (int root : set.roots) mark_shapes(set, root, 0, -1, out, shape_spacing);
  for (size_t k = 0; k < set.spheres.size(); k++) {
    const SphereObject& s = set.spheres[k];
    const size_t shape = set.shapes.size() + k;
    out.flags[shape] = s.flags;
    if (!(s.flags & kPhotonTarget)) continue;
    auto it = sphere_spacing.find(int(k));
    const Vec3 r(s.sphere.radius);
    out.targets.push_back({Aabb{s.sphere.center - r, s.sphere.center + r},
                           it != sphere_spacing.end() ? it->second : 1.0, s.flags});
    out.target[shape] = int(out.targets.size()) - 1;
  }
  return out;
}

bool photon_blocks_shadow(const PhotonShapes& shapes, int blocker, uint32_t light) {
  if (blocker < 0 || blocker >= int(shapes.flags.size())) return false;
  const uint32_t f = shapes.flags[size_t(blocker)];
  return (f & kPhotonTarget) && !(f & kPhotonRefractOff) && !(light & kLightPhotonRefractOff) &&
         ((f & kPhotonRefractOn) || (light & kLightPhotonRefractOn));
}

// ---------------------------------------------------------------------------------------------
// Shooting.

namespace {

// Refraction and reflection of one light-target pair, as POV-Ray merges their flags.
struct MergedFlags {
  bool refract = false, reflect = false;
};
MergedFlags merged_flags(uint32_t target, uint32_t light) {
  const bool rfr_on = (target & kPhotonRefractOn) || (light & kLightPhotonRefractOn);
  const bool rfr_off = (target & kPhotonRefractOff) || (light & kLightPhotonRefractOff);
  const bool rfl_on = (target & kPhotonReflectOn) || (light & kLightPhotonReflectOn);
  const bool rfl_off = (target & kPhotonReflectOff) || (light & kLightPhotonReflectOff);
  return {rfr_on && !rfr_off, rfl_on && !rfl_off};
}

// The bounding sphere of a target seen from a light (POV-Ray's ShootingDirection).
struct Aim {
  Vec3 ctr{0.0}, toctr{0.0}, left{0.0}, up{0.0};
  double rad = 0.0, dist = 0.0;
};

Aim aim_at(const LightDesc& light, const Vec3& light_dir, const Aabb& box) {
  Aim a;
  a.ctr = box.lo + (box.hi - box.lo) * 0.5;
  a.rad = glm::length(a.ctr - box.lo);
  a.toctr = a.ctr - light.position;
  a.dist = glm::length(a.toctr);
  a.toctr = a.dist > 0.0 ? a.toctr / a.dist : Vec3(0, 0, 1);
  a.up = std::abs(std::abs(a.toctr.z) - 1.0) < 0.1 ? Vec3(0, 1, 0) : Vec3(0, 0, 1);
  a.left = glm::normalize(glm::cross(light.parallel ? light_dir : a.toctr, a.up));
  return a;
}

// One light-target pair with its angular grid (POV-Ray's LightTargetCombo).
struct Combo {
  int light = 0, target = 0;
  Aim aim;
  double spread = 0.0, dtheta = 0.0, maxtheta = 0.0;
  bool area = false;  // shoot from every grid point of the area light
};

Vec3 light_direction(const LightDesc& l) {
  const Vec3 d = l.point_at - l.position;
  const double len = glm::length(d);
  return len > 0.0 ? d / len : Vec3(0, 0, 1);
}

// POV-Ray's computeAnglesAndDeltas; false when the pair shoots nothing.
bool make_combo(const LightDesc& light, const PhotonTarget& target, double spacing, Combo& c) {
  c.aim = aim_at(light, light_direction(light), target.box);
  c.spread = target.spacing * spacing;
  if (!light.parallel) c.spread /= c.aim.dist;
  c.area = light.area_light && (light.photon_flags & kLightPhotonAreaLight) && !light.parallel;
  if (light.area_light && (light.photon_flags & kLightPhotonAreaLight))
    c.spread *= std::sqrt(double(light.area_size1 * light.area_size2));
  c.dtheta = light.parallel ? c.spread : std::atan(c.spread);
  if (!(c.spread > 0.0)) return false;
  if (light.parallel) c.maxtheta = c.aim.rad;
  else if (c.aim.dist >= c.aim.rad) c.maxtheta = std::asin(c.aim.rad / c.aim.dist);
  else {
    c.maxtheta = kPi;
    if (std::abs(c.aim.dist) < kEpsilon) {
      c.aim.up = Vec3(1, 0, 0);
      c.aim.left = Vec3(0, 1, 0);
      c.aim.toctr = Vec3(0, 0, 1);
    }
    c.aim.dist = c.aim.rad;
  }
  return true;
}

// Spotlight and cylinder attenuation of a photon leaving the light (POV-Ray's computeAttenuation).
double shot_attenuation(const LightDesc& l, const Vec3& light_dir, const Ray& ray, double dist_from_center) {
  if (l.kind == LightKind::spotlight) {
    const double cos_spot = glm::dot(ray.dir, light_dir);
    if (cos_spot <= 0.0) return 0.0;
    double a = std::pow(cos_spot, l.tightness);
    const double cos_radius = std::cos(glm::radians(l.radius));
    if (cos_radius > 0.0) a *= cubic_spline(std::cos(glm::radians(l.falloff)), cos_radius, cos_spot);
    return a;
  }
  if (l.kind == LightKind::cylinder) {
    if (glm::dot(ray.dir, light_dir) <= 0.0) return 0.0;
    if (dist_from_center >= l.falloff) return 0.0;
    const double dist = 1.0 - dist_from_center / l.falloff;
    double a = std::pow(dist, l.tightness);
    if (l.radius > 0.0 && dist_from_center > l.radius) a *= cubic_spline(0.0, 1.0 - l.radius / l.falloff, dist);
    return a;
  }
  return 1.0;
}

// The state of one photon's path (POV-Ray keeps it in its thread data).
struct PathState {
  const Combo* combo = nullptr;
  const LightDesc* light = nullptr;
  double depth = 0.0;       // distance travelled so far
  bool pass_prev = true;    // the previous surface let the photon pass (or it just left the light)
  bool pass_this = false;
  bool hit_target = false;  // the photon's first surface was the target
};

// Traces photons through the scene and stores them where they land (POV-Ray's PhotonTrace).
class PhotonTracer {
 public:
  PhotonTracer(const RenderScene& scene, std::vector<Photon>& out)
      : scene_(scene), desc_(scene.desc), shapes_(scene.photon_shapes), out_(out) {
    const PhotonSettings& ps = desc_.settings.photons;
    max_level_ = ps.max_trace_level >= 0 ? ps.max_trace_level : desc_.settings.max_trace_level;
    adc_bailout_ = ps.adc_bailout >= 0.0 ? ps.adc_bailout : desc_.settings.adc_bailout;
  }

  // POV-Ray's PhotonTrace::TraceRay: `level` surfaces were met before this one.
  void trace(const Ray& ray, const Vec3& color, double weight, int level, std::vector<int> interiors, PathState& st,
             bool reflected) {
    if (level >= max_level_ || weight < adc_bailout_) return;
    const int here = level + 1;
    const std::optional<Hit> hit =
        intersect(scene_.geometry, ray, kMinIsectDepth, kMaxDistance, reflected ? uint32_t(kNoReflection) : 0u, scratch_);
    if (!hit) return;
    const bool old_prev = st.pass_prev;
    st.pass_prev = st.pass_this;
    st.pass_this = false;
    if (here == 1 || st.pass_prev) {
      // Photons go on only through their target or through pass_through objects.
      const uint32_t f = shape_flags(hit->shape);
      const bool is_target = (f & kPhotonTarget) && shapes_.target[size_t(hit->shape)] == st.combo->target;
      if (is_target) st.hit_target = true;
      else if (f & kPhotonPassThrough) st.pass_this = true;
      else {
        st.pass_this = st.pass_prev;
        st.pass_prev = old_prev;
        return;
      }
    }
    shade(ray, *hit, color, weight, here, interiors, st);
    st.pass_this = st.pass_prev;
    st.pass_prev = old_prev;
  }

 private:
  uint32_t shape_flags(int shape) const {
    return shape >= 0 && shape < int(shapes_.flags.size()) ? shapes_.flags[size_t(shape)] : 0u;
  }

  // POV-Ray's ComputeTextureColour in the photon pass: the side facing the photon, the interior
  // texture from inside.
  void shade(const Ray& ray, const Hit& hit, const Vec3& color, double weight, int level,
             const std::vector<int>& interiors, PathState& st) {
    const int material = scene_.geometry.shape_materials[size_t(hit.shape)];
    static const Material kDefault;
    const Material& m = material >= 0 ? desc_.materials[size_t(material)] : kDefault;
    Vec3 n = hit.shading_normal;
    const bool from_inside = glm::dot(n, ray.dir) > 0.0;
    if (from_inside) n = -n;
    const Material* tex = &m;
    if (from_inside && m.interior_texture >= 0 && m.interior_texture < int(desc_.texture_pool.size()))
      tex = &desc_.texture_pool[size_t(m.interior_texture)];
    Surface s{ray, hit, n, material, m, interiors};
    texture(*tex, hit.point, color, weight, level, s, st, 0);
  }

  struct Surface {
    const Ray& ray;
    const Hit& hit;
    Vec3 n;  // facing the photon
    int material;
    const Material& m;
    const std::vector<int>& interiors;
  };

  // Where a pattern is evaluated: the hit's uv point when it is uv-mapped, else `ep`.
  Vec3 eval_point(const PatternDesc& pattern, const Vec3& ep, const Hit& hit) const {
    if (!pattern.uv_mapping) return ep;
    const Vec2 uv = surface_uv(scene_.geometry, hit);
    return Vec3(uv.x, uv.y, 0.0);
  }

  // A patterned texture splits the photon between the two entries around the pattern value.
  void texture(const Material& tex, const Vec3& ep, const Vec3& color, double weight, int level, const Surface& s,
               PathState& st, int depth) {
    if (tex.texture_map.empty()) return lighted(tex.layers, ep, color, weight, level, s, st);
    if (depth + 1 >= kMaxTextureNesting) return;
    const Vec3 tp = pattern_point(*tex.pattern, eval_point(*tex.pattern, ep, s.hit));
    auto sub = [&](int i, const Vec3& c) {
      if (i >= 0 && i < int(desc_.texture_pool.size()))
        texture(desc_.texture_pool[size_t(i)], tp, c, weight, level, s, st, depth + 1);
    };
    if (tex.pattern->kind == PatternKind::average) {
      double total = 0.0;
      for (const TextureMapEntry& e : tex.texture_map) total += e.value;
      if (total == 0.0) return;
      for (const TextureMapEntry& e : tex.texture_map) sub(e.texture, color * (e.value / total));
      return;
    }
    const MapSpan span = map_span(tex.texture_map, pattern_value_local(*tex.pattern, tp));
    if (span.prev == span.cur) return sub(tex.texture_map[size_t(span.cur)].texture, color);
    sub(tex.texture_map[size_t(span.cur)].texture, color * span.weight);
    sub(tex.texture_map[size_t(span.prev)].texture, color * (1.0 - span.weight));
  }

  double material_ior(int material) const { return material >= 0 ? desc_.materials[size_t(material)].interior.ior : 1.0; }

  // The index ratio Fresnel reflection uses (as render/trace.cpp's fresnel_ior).
  double fresnel_ior(int material, const std::vector<int>& stack) const {
    const double n_obj = material_ior(material);
    if (stack.empty()) return n_obj;
    if (std::find(stack.begin(), stack.end(), material) != stack.end())
      return stack.size() == 1 ? 1.0 / n_obj : material_ior(stack.back()) / n_obj;
    return n_obj / material_ior(stack.back());
  }

  // POV-Ray's ComputeReflectivity (as render/trace.cpp's reflectivity).
  Vec3 reflectivity(const Finish& f, double cos_i, const Surface& s, double& weight) const {
    return finish_reflectivity(f, cos_i, f.fresnel ? fresnel_ior(s.material, s.interiors) : 1.0, weight);
  }

  struct LayerReflection {
    double weight;
    Vec3 normal;
    Vec3 reflectivity;
    double exponent;
  };

  // POV-Ray's PhotonTrace::ComputeLightedTexture: store the photon, then send it on by
  // refraction and by each layer's reflection.
  void lighted(const std::vector<Texture>& layers, const Vec3& ep, Vec3 color, double weight, int level,
               const Surface& s, PathState& st) {
    const Interior& in = s.m.interior;
    const bool inside = std::find(s.interiors.begin(), s.interiors.end(), s.material) != s.interiors.end();
    if (inside && in.fade_power > 0.0 && std::abs(in.fade_distance) > kEpsilon) {
      if (in.fade_power >= 1000.0) color *= glm::exp(-(Vec3(1.0) - in.fade_color) * (s.hit.t / in.fade_distance));
      else color *= in.fade_color + (Vec3(1.0) - in.fade_color) / (1.0 + std::pow(s.hit.t / in.fade_distance, in.fade_power));
    }
    st.depth += s.hit.t;
    const uint32_t flags = shape_flags(s.hit.shape);
    if (level > 1 && !st.pass_prev && !(flags & kPhotonIgnore)) deposit(s.hit.point, s.ray.origin, color, st);
    if (st.pass_this) {
      // Through a pass_through object: straight on, entering or leaving its interior. (POV-Ray
      // does not take the distance off again here.)
      std::vector<int> next = s.interiors;
      auto it = std::find(next.begin(), next.end(), s.material);
      if (it != next.end()) next.erase(it);
      else next.push_back(s.material);
      trace(Ray{s.hit.point, s.ray.dir}, color, weight, level, std::move(next), st, false);
      return;
    }
    Vec3 filter(1.0), top_normal = s.n, last_normal = s.n;
    double trans = 1.0;
    std::vector<LayerReflection> refl;
    for (const Texture& layer : layers) {
      if (trans <= adc_bailout_) break;
      Vec3 ln = s.n;
      if (layer.normal) ln = perturb_normal(*layer.normal, desc_.normal_pool, eval_point(layer.normal->pattern, ep, s.hit), ln);
      if (refl.empty()) top_normal = ln;
      last_normal = ln;
      const Color c = layer.pigment.pattern.kind == PatternKind::solid
                          ? layer.pigment.color
                          : evaluate_pigment(layer.pigment, desc_.pigment_pool, eval_point(layer.pigment.pattern, ep, s.hit));
      LayerReflection r{weight * trans, ln, Vec3(0.0), layer.finish.reflection_exponent};
      const double cos_i = -glm::dot(s.ray.dir, ln);
      r.reflectivity = reflectivity(layer.finish, cos_i, s, r.weight);
      if (layer.finish.reflection_metallic != 0.0) {
        const double x = std::abs(std::acos(std::clamp(cos_i, -1.0, 1.0))) / (kPi / 2.0);
        const double fm = std::clamp(0.014567225 / ((x - 1.12) * (x - 1.12)) - 0.011612903, 0.0, 1.0);
        r.reflectivity *= Vec3(1.0) + layer.finish.reflection_metallic * (1.0 - fm) * (c.rgb * filter - Vec3(1.0));
      }
      filter *= c.rgb * c.filter + Vec3(c.transmit);
      if (layer.finish.conserve_energy) filter *= glm::min(Vec3(1.0), Vec3(1.0) - r.reflectivity);
      trans = std::min(1.0, std::abs(greyscale(filter)));
      refl.push_back(r);
    }
    const uint32_t lf = st.light->photon_flags;
    const bool refract = ((flags & kPhotonRefractOn) && !(lf & kLightPhotonRefractOff)) ||
                         (!(flags & kPhotonRefractOff) && (lf & kLightPhotonRefractOn));
    bool total_reflection = false;
    if (refract && trans > adc_bailout_) {
      const double w = weight * std::max(max_component(filter), 0.0);
      total_reflection = refract_photon(s, top_normal, color, filter, w, level, st);
    }
    const bool reflect = ((flags & kPhotonReflectOn) && !(lf & kLightPhotonReflectOff)) ||
                         (!(flags & kPhotonReflectOff) && (lf & kLightPhotonReflectOn));
    if (reflect) {
      for (const LayerReflection& r : refl) {
        if (total_reflection && r.normal == top_normal) continue;
        if (r.reflectivity == Vec3(0.0)) continue;
        const Vec3 c = r.exponent != 1.0 ? r.reflectivity * glm::pow(glm::max(color, Vec3(0.0)), Vec3(r.exponent))
                                         : r.reflectivity * color;
        // POV-Ray reflects about the last layer's normal, with this layer's weight.
        reflect_photon(s, last_normal, c, r.weight * max_component(r.reflectivity), level, st);
      }
    }
    st.depth -= s.hit.t;
  }

  // POV-Ray's ComputeReflection for a photon.
  void reflect_photon(const Surface& s, const Vec3& n, const Vec3& color, double weight, int level, PathState& st) {
    const Vec3 d = s.ray.dir, raw = s.n;
    Vec3 r = d - 2.0 * glm::dot(d, n) * n;
    const double below = glm::dot(r, raw);
    if (below < 0.0) {
      if (glm::dot(r, n) < 0.0) r = d - 2.0 * glm::dot(d, raw) * raw;
      else r -= 2.0 * below * raw;
    }
    trace(Ray{s.hit.point, glm::normalize(r)}, color, weight, level, s.interiors, st, true);
  }

  // POV-Ray's ComputeRefractionForPhotons: the interior stack gives the index ratio (and the
  // dispersion ratio: with dispersion the photon splits into one photon per wavelength band, its
  // colour weighed by the band's hue); true on total internal reflection.
  bool refract_photon(const Surface& s, const Vec3& n, const Vec3& color, const Vec3& filter, double weight, int level,
                      PathState& st) {
    std::vector<int> next = s.interiors;
    const double n_obj = material_ior(s.material);
    const double d_obj = material_dispersion(s.material);
    int bands = s.material >= 0 ? desc_.materials[size_t(s.material)].interior.dispersion_samples : 7;
    double ratio, dispersion;
    if (next.empty()) {
      next.push_back(s.material);
      ratio = 1.0 / n_obj;
      dispersion = 1.0 / d_obj;
    } else if (next.back() == s.material) {
      next.pop_back();
      ratio = next.empty() ? n_obj : n_obj / material_ior(next.back());
      dispersion = next.empty() ? d_obj : d_obj / material_dispersion(next.back());
      if (!next.empty() && next.back() >= 0)
        bands = std::max(bands, desc_.materials[size_t(next.back())].interior.dispersion_samples);
    } else if (auto it = std::find(next.begin(), next.end(), s.material); it != next.end()) {
      next.erase(it);
      ratio = 1.0;
      dispersion = 1.0;
    } else {
      ratio = material_ior(next.back()) / n_obj;
      dispersion = material_dispersion(next.back()) / d_obj;
      next.push_back(s.material);
    }
    if (std::abs(ratio - 1.0) < kEpsilon && std::abs(dispersion - 1.0) < kEpsilon) {
      trace(Ray{s.hit.point, s.ray.dir}, color * filter, weight, level, std::move(next), st, false);
      return false;
    }
    double cos_n = glm::dot(s.ray.dir, n);
    Vec3 local = n;
    if (cos_n <= 0.0) cos_n = -cos_n;
    else local = -n;
    // One refracted photon of index ratio eta, or its total internal reflection (reflected as
    // the arriving photon, in its band).
    const SpectralBand arriving = band_;
    auto refract = [&](double eta, const Vec3& c, std::vector<int> interiors) {
      const double k = 1.0 + eta * eta * (cos_n * cos_n - 1.0);
      if (k < 0.0) {
        const SpectralBand band = band_;
        band_ = arriving;
        reflect_photon(s, n, c, weight, level, st);
        band_ = band;
        return true;
      }
      const Vec3 dir = eta * s.ray.dir + (eta * cos_n - std::sqrt(k)) * local;
      trace(Ray{s.hit.point, dir}, c * filter, weight, level, std::move(interiors), st, false);
      return false;
    };
    if (std::abs(dispersion - 1.0) < kEpsilon) return refract(ratio, color, std::move(next));
    if (band_.monochromatic) return refract(dispersion_ior(band_, ratio, dispersion), color, std::move(next));
    for (int i = 0; i < bands; i++) {
      band_ = spectral_band(i, bands);
      refract(dispersion_ior(band_, ratio, dispersion), color * spectral_hue(band_) / double(bands), next);
    }
    band_ = arriving;
    return false;
  }

  // POV-Ray keeps dispersion in single precision.
  double material_dispersion(int material) const {
    return material >= 0 ? double(float(desc_.materials[size_t(material)].interior.dispersion)) : 1.0;
  }

  // POV-Ray's addSurfacePhoton: the light's distance fade, and the photon's share of the area
  // the grid spacing gives it at the distance travelled.
  void deposit(const Vec3& point, const Vec3& origin, const Vec3& color, const PathState& st) {
    const LightDesc& l = *st.light;
    double att = 1.0;
    if (l.fade_power > 0.0 && std::abs(l.fade_distance) > kEpsilon)
      att = 2.0 / (1.0 + std::pow(st.depth / l.fade_distance, l.fade_power));
    Vec3 c = color * (att * st.combo->spread * st.combo->spread);
    if (!l.parallel) c *= st.depth * st.depth;
    const Vec3 from = origin - point;
    const double len = glm::length(from);
    out_.push_back({point, glm::vec3(c), glm::vec3(len > 0.0 ? from / len : Vec3(0, 1, 0))});
  }

  const RenderScene& scene_;
  const SceneDesc& desc_;
  const PhotonShapes& shapes_;
  std::vector<Photon>& out_;
  QueryScratch scratch_;
  int max_level_ = 5;
  double adc_bailout_ = 1.0 / 255.0;
  SpectralBand band_;  // the wavelength band of the photon being traced (dispersion)
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// The shooting pass.

namespace {

// The lights that shoot photons: all but fill lights (POV-Ray's shadowless lights).
bool shoots(const LightDesc& l) { return !l.shadowless; }

// POV-Ray's PhotonEstimationTask: with `count`, the spacing that would shoot about that many.
double estimated_spacing(const SceneDesc& desc, const PhotonShapes& shapes) {
  const PhotonSettings& ps = desc.settings.photons;
  double spacing = ps.spacing;
  if (ps.count <= 0) return spacing;
  double estimate = 0.0;
  for (const LightDesc& light : desc.lights) {
    if (!shoots(light)) continue;
    for (const PhotonTarget& t : shapes.targets) {
      const MergedFlags m = merged_flags(t.flags, light.photon_flags);
      if (!m.refract && !m.reflect) continue;
      const Aim aim = aim_at(light, light_direction(light), t.box);
      double x = aim.rad / (t.spacing * spacing);
      x = x * x * kPi;
      if (m.refract && m.reflect) x *= 1.5;
      if (!(t.flags & kPhotonIgnore) && m.refract) x *= m.reflect ? 3.0 : 2.0;
      estimate += 0.5 * x;
    }
  }
  if (estimate <= 0.0) return spacing;
  return spacing * std::sqrt(estimate / ps.count);
}

// Shoots one light-target pair (POV-Ray's ShootPhotonsAtObject); returns the photons shot.
int64_t shoot_combo(PhotonTracer& tracer, const RenderScene& scene, const Combo& c, int combo_index) {
  const LightDesc& light = scene.desc.lights[size_t(c.light)];
  const PhotonSettings& ps = scene.desc.settings.photons;
  const Vec3 light_dir = light_direction(light);
  const int xs = c.area ? light.area_size1 : 1, ys = c.area ? light.area_size2 : 1;
  int64_t shot = 0;
  bool hit_once = false;
  std::vector<int> start_interiors, found;
  int ring = 0;
  for (double theta = 0.0; theta < c.maxtheta; theta += c.dtheta, ring++) {
    PathState st;
    st.combo = &c;
    st.light = &light;
    const double dphi = theta < kEpsilon ? 2.0 * kPi : light.parallel ? c.dtheta / theta : c.dtheta / std::sin(theta);
    const double minphi = -kPi + dphi * hash_unit(uint64_t(combo_index), uint64_t(ring), ~0ull) * 0.5;
    const double maxphi = kPi - dphi / 2.0 + (minphi + kPi);
    int step = 0;
    for (double phi = minphi; phi < maxphi; phi += dphi, step++) {
      const uint64_t key = uint64_t(ring) << 32 | uint32_t(step);
      const double jphi = phi + dphi * (hash_unit(uint64_t(combo_index), key, 1) - 0.5) * ps.jitter;
      const double jtheta = theta + c.dtheta * (hash_unit(uint64_t(combo_index), key, 2) - 0.5) * ps.jitter;
      for (int ax = 0; ax < xs; ax++)
        for (int ay = 0; ay < ys; ay++) {
          Ray ray{light.position, Vec3(0, 0, 1)};
          Aim aim = c.aim;
          if (c.area) {
            // Each grid point aims anew at the target's centre.
            if (light.area_size1 > 1) ray.origin += light.area_axis1 * (double(ax) / (light.area_size1 - 1) - 0.5);
            if (light.area_size2 > 1) ray.origin += light.area_axis2 * (double(ay) / (light.area_size2 - 1) - 0.5);
            aim.toctr = aim.ctr - ray.origin;
            aim.dist = glm::length(aim.toctr);
            aim.toctr /= aim.dist;
            aim.up = std::abs(std::abs(aim.toctr.z) - 1.0) < 0.1 ? Vec3(0, 1, 0) : Vec3(0, 0, 1);
            aim.left = glm::normalize(glm::cross(aim.toctr, aim.up));
          }
          double from_center = 0.0;
          if (light.parallel) {
            ray.dir = light_dir;
            const double a = glm::dot(ray.dir, aim.toctr);
            ray.origin = aim.ctr + ray.dir * (-a * aim.dist);
            ray.origin += rotate_about(aim.left * jtheta, light_dir, jphi);
            if (light.kind == LightKind::cylinder) from_center = glm::length(ray.origin - light.position);
          } else {
            const Vec3 v = -std::sin(jtheta) * aim.left + std::cos(jtheta) * aim.toctr;
            ray.dir = glm::normalize(rotate_about(v, aim.toctr, jphi));
          }
          double attenuation = shot_attenuation(light, light_dir, ray, from_center) / (xs * ys);
          shot++;
          if (attenuation < 0.00001) continue;
          containing_shapes(scene.geometry, ray.origin, 0, found);
          start_interiors.clear();
          for (int shape : found)
            if (shape >= 0 && shape < int(scene.geometry.shape_materials.size()))
              start_interiors.push_back(scene.geometry.shape_materials[size_t(shape)]);
          st.depth = 0.0;
          st.pass_prev = true;
          st.pass_this = false;
          tracer.trace(ray, light.color * attenuation, 1.0, 0, start_interiors, st, false);
        }
    }
    // POV-Ray's autostop: once the target was hit, a ring past the autostop share of the cone
    // that misses it ends the pair.
    if (st.hit_target) hit_once = true;
    if (hit_once && !st.hit_target && theta > ps.autostop * c.maxtheta) break;
  }
  return shot;
}

// POV-Ray's setGatherOptions: without a `radius`, the first gather radius is the one that
// would hold gather_max photons at the map's mean density (measured around sample photons),
// widened where many samples see a lower density.
double estimated_radius(const PhotonMap& map, const PhotonSettings& ps) {
  const int n = int(map.size());
  const int samples = std::clamp(n / 20, 100, 1000);
  std::vector<GatheredPhoton> scratch;
  auto density_at = [&](int i, double radius, double& r) {
    const int pick = int(mix64(uint64_t(i) * 2654435761ULL + uint64_t(radius * 1e6)) % uint64_t(n));
    r = map.gather(map[pick].point, radius, ps.gather_max, nullptr, scratch);
    return r > 0.0 ? double(scratch.size()) / (kPi * r * r) : -1.0;
  };
  double sum = 0.0;
  for (int i = 0; i < samples; i++) {
    double r;
    double d = density_at(i, 10000000.0, r);
    if (d < 0.0) d = i > 0 ? sum / i : 0.0;
    sum += d;
  }
  const double average = sum / samples;
  if (!(average > 0.0)) return 0.0;
  double radius = std::sqrt(ps.gather_max / (average * kPi));
  int less = 0;
  for (int i = 0; i < samples; i++) {
    double r;
    const double d = density_at(samples + i, radius, r);
    if (d >= 0.0 && d < average * 0.7 && d > average * 0.05) less++;
  }
  return radius * (1.0 + 20.0 * double(less) / samples);
}

}  // namespace

PhotonMaps shoot_photons(const RenderScene& scene) {
  PhotonMaps maps;
  const SceneDesc& desc = scene.desc;
  const PhotonSettings& ps = desc.settings.photons;
  const PhotonShapes& shapes = scene.photon_shapes;
  maps.spacing = estimated_spacing(desc, shapes);
  std::vector<Photon> photons;
  PhotonTracer tracer(scene, photons);
  int combo_index = 0;
  for (int li = 0; li < int(desc.lights.size()); li++) {
    const LightDesc& light = desc.lights[size_t(li)];
    if (!shoots(light)) continue;
    for (int ti = 0; ti < int(shapes.targets.size()); ti++) {
      const PhotonTarget& t = shapes.targets[size_t(ti)];
      const MergedFlags m = merged_flags(t.flags, light.photon_flags);
      Combo c;
      c.light = li;
      c.target = ti;
      if (!m.refract && !m.reflect) continue;
      if (!make_combo(light, t, maps.spacing, c)) continue;
      maps.shot += shoot_combo(tracer, scene, c, combo_index++);
    }
  }
  maps.surface = PhotonMap(std::move(photons));
  if (maps.surface.size() > 0) {
    maps.min_radius = ps.radius > 0.0 ? ps.radius : estimated_radius(maps.surface, ps);
    maps.min_radius *= ps.radius_multiplier;
    maps.radius_step = maps.min_radius * 2.0;
  }
  return maps;
}

double gather_photons(const PhotonMaps& maps, const PhotonSettings& ps, const Vec3& p, const Vec3& normal,
                      std::vector<GatheredPhoton>& out) {
  double size = maps.min_radius;
  double radius = maps.surface.gather(p, size, ps.gather_max, &normal, out);
  int num = int(out.size());
  double prev = radius > 0.0 ? num / (radius * radius) : 0.0;
  if (prev == 0.0) prev = 1e-16;
  // POV-Ray gathers at most twice (gatherNumSteps 2).
  if (num < ps.gather_min) {
    std::vector<GatheredPhoton> wider;
    size += maps.radius_step;
    const double r2 = maps.surface.gather(p, size, ps.gather_max, &normal, wider);
    const int n2 = int(wider.size());
    const double density = r2 > 0.0 ? n2 / (r2 * r2) : 0.0;
    if ((density - prev) / prev < ps.expand_tolerance || (n2 < ps.expand_min && n2 > 0)) {
      out.swap(wider);
      radius = r2;
    }
  }
  return radius;
}

Vec3 photon_light(const PhotonMaps& maps, const PhotonSettings& ps, const PhotonSurface& s,
                  std::vector<GatheredPhoton>& scratch) {
  const Finish& f = *s.finish;
  if (maps.surface.size() == 0 || (f.diffuse == 0.0 && f.diffuse_back == 0.0 && f.specular == 0.0 && f.phong == 0.0)) return Vec3(0.0);
  const double r = gather_photons(maps, ps, s.point, s.layer_normal, scratch);
  if (scratch.empty() || !(r > 0.0)) return Vec3(0.0);
  Vec3 sum(0.0);
  for (const GatheredPhoton& g : scratch) {
    const Photon& ph = maps.surface[g.second];
    const Vec3 l(ph.from);
    // The photon stands for light over an area facing it: undo the cosine the diffuse term
    // applies, at most tenfold (POV-Ray's limit against bright dots).
    double att = glm::dot(s.raw_normal, l);
    if (att > 1.0) att = 1.0;
    if (att < 0.1) att = 0.1;
    const Vec3 color = Vec3(ph.color) * (1.0 / att);
    double cos_l = glm::dot(s.layer_normal, l);
    // Photons from behind light the back side by diffuse_back (no highlights), as direct light does.
    bool backside = false;
    if (!s.double_illuminate && cos_l < kEpsilon) {
      if (f.diffuse_back == 0.0) continue;
      backside = true;
    }
    cos_l = std::abs(cos_l);
    if (const double kd = backside ? f.diffuse_back : f.diffuse; kd > 0.0) {
      const double intensity = f.brilliance == 1.0 ? cos_l : std::pow(cos_l, f.brilliance);
      sum += kd * intensity * s.opacity * s.pigment * color;
    }
    if (!s.highlights || backside) continue;
    if (f.phong > 0.0) {
      const Vec3 refl = s.eye_dir - 2.0 * glm::dot(s.eye_dir, s.layer_normal) * s.layer_normal;
      const double cos_r = glm::dot(refl, l);
      if (cos_r > 0.0 && (f.phong_size < 60.0 || cos_r > 0.0008)) sum += f.phong * std::pow(cos_r, f.phong_size) * color;
    }
    if (f.specular > 0.0) {
      const Vec3 h = (l - s.eye_dir) * 0.5;
      const double len = glm::length(h);
      const double cos_h = len > 0.0 ? glm::dot(h, s.layer_normal) / len : 0.0;
      if (cos_h > 0.0) sum += f.specular * std::pow(cos_h, 1.0 / f.roughness) * color;
    }
  }
  return sum / (kPi * r * r);
}

}  // namespace solidray
