#include "render/trace.h"
#include "render/hash.h"

#include "geometry/uv.h"
#include "lang/compiled_object.h"

#include "render/media.h"
#include "render/noise.h"
#include "render/pattern.h"
#include "render/spectral.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace solidray {
namespace {

// POV-Ray's tolerances (configbackend.h): shadow blockers must lie this far from both ends,
// and hits beyond kMaxDistance are ignored.
constexpr double kShadowTolerance = 1e-3;
constexpr double kMaxDistance = 1e7;
constexpr double kEpsilon = 1e-10;

// Which objects a ray skips, by what kind of ray it is.
enum class RayKind { camera, reflected, refracted, shadow };

uint32_t skip_flags(RayKind kind) {
  switch (kind) {
    case RayKind::camera: return kNoImage;
    case RayKind::reflected: return kNoReflection;
    case RayKind::refracted: return 0;
    case RayKind::shadow: return kNoShadow;
  }
  return 0;
}

double max_component(const Vec3& v) { return std::max({v.x, v.y, v.z}); }

// The pigment colour at a world point; pigment_map entries index the scene's pool.
Color pigment_at(const Pigment& pigment, const std::vector<PigmentDesc>& pool, const Vec3& p,
                 const SurfacePoint* surface = nullptr) {
  if (pigment.pattern.kind == PatternKind::solid) return pigment.color;
  return evaluate_pigment(pigment, pool, p, surface);
}

// POV-Ray's metallic tint: highlights and reflections take on the surface colour, less so at
// grazing angles (an approximate Fresnel curve in the angle).
Vec3 metallic_tint(double metallic, double cos_angle, const Vec3& surface) {
  if (metallic <= 0.0) return Vec3(1.0);
  const double x = std::acos(std::clamp(cos_angle, -1.0, 1.0)) / (kPi / 2.0);
  const double f = std::clamp(0.014567225 / ((x - 1.12) * (x - 1.12)) - 0.011612903, 0.0, 1.0);
  return Vec3(1.0) + metallic * (1.0 - f) * (surface - Vec3(1.0));
}

// Unpolarised Fresnel reflectance for cosine cos_i and relative index eta (POV's FresnelR).
double fresnel_reflectance(double cos_i, double eta) {
  const double g2 = eta * eta + cos_i * cos_i - 1.0;
  if (g2 <= 0.0) return 1.0;  // total internal reflection
  const double g = std::sqrt(g2);
  const double a = (g - cos_i) / (g + cos_i);
  const double b = (cos_i * (g + cos_i) - 1.0) / (cos_i * (g - cos_i) + 1.0);
  return 0.5 * a * a * (1.0 + b * b);
}

}  // namespace

double cubic_spline(double low, double high, double pos) {
  if (pos < low) return 0.0;
  if (pos >= high) return 1.0;
  const double t = (pos - low) / (high - low);
  return (3.0 - 2.0 * t) * t * t;
}

Vec3 finish_reflectivity(const Finish& f, double cos_incidence, double eta, double& weight) {
  if (f.fresnel) {
    const double g2 = eta * eta + cos_incidence * cos_incidence - 1.0;
    Vec3 r = f.reflection_max;
    if (g2 > 0.0) {
      const double fr = std::clamp(fresnel_reflectance(cos_incidence, eta), 0.0, 1.0);
      r = fr * f.reflection_max + (1.0 - fr) * f.reflection_min;
    }
    weight *= max_component(r);
    return r;
  }
  weight *= std::max(max_component(f.reflection_max), max_component(f.reflection_min));
  const double frac = std::abs(f.reflection_falloff - 1.0) > kEpsilon ? std::pow(1.0 - cos_incidence, f.reflection_falloff)
                                                                     : 1.0 - cos_incidence;
  if (std::abs(frac) < kEpsilon) return f.reflection_min;
  if (std::abs(frac - 1.0) < kEpsilon) return f.reflection_max;
  return frac * f.reflection_max + (1.0 - frac) * f.reflection_min;
}

namespace {

// Light arriving at a point from one light, before shadows: direction to the light, its
// distance (for shadow rays) and its colour after spotlight and distance fading.
struct LightSample {
  Vec3 dir{0.0};
  double distance = 0.0;
  Vec3 color{0.0};
};

// x^e for a highlight exponent: by squaring when e is a whole number up to 256 (phong_size is one
// as a rule, 40 by default), else std::pow. Squaring differs from pow by a few ulps at most, far
// below what an 8-bit or 16-bit channel can show.
double highlight_power(double x, double e) {
  if (!(e >= 1.0 && e <= 256.0) || e != std::floor(e)) return std::pow(x, e);
  unsigned n = unsigned(e);
  double result = 1.0, base = x;
  for (; n > 0; n >>= 1, base *= base)
    if (n & 1u) result *= base;
  return result;
}

// POV-Ray's Attenuate_Light: spotlight cone, cylinder beam, then distance fading.
double attenuate_light(const LightDesc& light, const Vec3& p, const Vec3& dir_to_light, double distance) {
  const Vec3 axis = glm::normalize(light.point_at - light.position);
  double attenuation = 1.0;
  if (light.kind == LightKind::spotlight) {
    const double cos_theta = -glm::dot(dir_to_light, axis);
    if (cos_theta <= 0.0) return 0.0;
    attenuation = std::pow(cos_theta, light.tightness);
    const double cos_radius = std::cos(glm::radians(light.radius));
    if (cos_radius > 0.0 && cos_theta < cos_radius)
      attenuation *= cubic_spline(std::cos(glm::radians(light.falloff)), cos_radius, cos_theta);
  } else if (light.kind == LightKind::cylinder) {
    const Vec3 v = p - light.position;
    const double k = glm::dot(v, axis);
    if (k <= 0.0) return 0.0;
    const double len = glm::length(v - k * axis);
    if (len >= light.falloff) return 0.0;
    const double dist = 1.0 - len / light.falloff;
    attenuation = std::pow(dist, light.tightness);
    if (light.radius > 0.0 && len > light.radius)
      attenuation *= cubic_spline(0.0, 1.0 - light.radius / light.falloff, dist);
  }
  if (attenuation > 0.0 && light.fade_power > 0.0 && std::abs(light.fade_distance) > kEpsilon)
    attenuation *= 2.0 / (1.0 + std::pow(distance / light.fade_distance, light.fade_power));
  return attenuation;
}

// Direction and distance from p to a light centre (POV's ComputeOneWhiteLightRay) and its
// attenuated colour. Parallel and cylinder lights shine along point_at - position, and their
// shadow rays end at the plane through the light.
LightSample sample_light(const LightDesc& light, const Vec3& p) {
  LightSample s;
  const Vec3 to_light = light.position - p;
  s.distance = glm::length(to_light);
  s.dir = to_light / s.distance;
  if (light.kind == LightKind::cylinder || light.parallel) {
    const Vec3 beam = glm::normalize(light.position - light.point_at);
    s.distance = glm::dot(to_light, beam);
    s.dir = beam;
  }
  s.color = light.color * attenuate_light(light, p, s.dir, s.distance);
  return s;
}

// Area-light jitter in [-0.5, 0.5)² for grid sample (u, v) of light `light` seen from point p: a
// pure function of its inputs, so threads and tiles cannot change it.
glm::dvec2 area_jitter(const Vec3& p, int light, int u, int v) {
  uint64_t h = 0x9e3779b97f4a7c15ULL;
  for (double c : {p.x, p.y, p.z}) {
    uint64_t bits;
    std::memcpy(&bits, &c, sizeof bits);
    h = mix64(h ^ bits);
  }
  h = mix64(h ^ (uint64_t(uint32_t(light)) << 40 ^ uint64_t(uint32_t(u)) << 20 ^ uint64_t(uint32_t(v))));
  const double a = double(h >> 40) / double(1 << 24), b = double((h >> 16) & 0xffffff) / double(1 << 24);
  return {a - 0.5, b - 0.5};
}


// A patterned texture's mix of its entries at pattern-space point tp (POV's
// ComputeOneTextureColour and ComputeAverageTextureColours): `sub(i)` gives pool texture i's
// colour; the two entries around the pattern value are mixed linearly, `average` weighs all.
template <class Sub>
auto blend_texture_map(const Material& tex, const Vec3& tp, const SurfacePoint& surface, Sub&& sub) {
  using Value = std::decay_t<decltype(sub(0))>;  // a colour, or a colour and its transmittance
  if (tex.pattern->kind == PatternKind::average) {
    Value sum(0.0);
    float total = 0.0f;  // POV sums the weights in single precision
    for (const TextureMapEntry& e : tex.texture_map) {
      const float w = static_cast<float>(e.value);
      sum += double(w) * sub(e.texture);
      total += w;
    }
    return total == 0.0f ? Value(0.0) : sum / double(total);
  }
  const MapSpan span = map_span(tex.texture_map, pattern_value_local(*tex.pattern, tp, &surface));
  const Value cur = sub(tex.texture_map[span.cur].texture);
  if (span.prev == span.cur) return cur;
  return span.weight * cur + (1.0 - span.weight) * sub(tex.texture_map[span.prev].texture);
}

// POV-Ray's greyscale of a colour (its Colour::greyscale weights).
double greyscale(const Vec3& c) { return 0.297 * c.r + 0.589 * c.g + 0.114 * c.b; }

class Tracer final : public SampleTracer, public MediaLights {
 public:
  Tracer(const RenderScene& scene, TraceContext& ctx)
      : scene_(scene),
        desc_(scene.desc),
        ctx_(ctx),
        max_level_(ctx.max_trace_level >= 0 ? ctx.max_trace_level : scene.desc.settings.max_trace_level),
        adc_bailout_(scene.desc.settings.adc_bailout) {}

  // A radiosity sample ray (render/radiosity.cpp asks): POV-Ray traces it with the radiosity
  // settings' bailout and its own trace level, and everything it leads to is a radiosity ray.
  Vec3 trace_sample(const Ray& ray, int level, int max_level, double weight, double adc_bailout,
                    double& distance) override {
    const int saved_level = max_level_;
    const double saved_adc = adc_bailout_;
    const bool saved_radiosity = radiosity_ray_;
    max_level_ = max_level;
    adc_bailout_ = adc_bailout;
    radiosity_ray_ = true;
    const Vec3 c = trace(ray, RayKind::refracted, level, weight, distance);
    max_level_ = saved_level;
    adc_bailout_ = saved_adc;
    radiosity_ray_ = saved_radiosity;
    return c;
  }

  // Colour along a ray at a recursion level with a contribution weight; `depth` receives the
  // hit distance (infinite when nothing was hit).
  Vec3 trace(const Ray& ray, RayKind kind, int level, double weight, double& depth) {
    depth = kInfinity;
    if (level >= max_level_ || weight < adc_bailout_) {
      if (weight < adc_bailout_) ctx_.stats.adc_saves++;
      ctx_.transmittance = 0.0;
      return Vec3(0.0);  // POV-Ray returns black, not the background, at the limit
    }
    ctx_.stats.max_level = std::max(ctx_.stats.max_level, level + 1);
    const std::optional<Hit> hit =
        intersect(scene_.geometry, ray, kMinIsectDepth, kMaxDistance,
                  skip_flags(kind) | (radiosity_ray_ ? uint32_t(kNoRadiosity) : 0u), ctx_.scratch);
    // POV-Ray's fog applies to rays travelling outside every object; a miss is 2e10 away.
    // Radiosity rays see no fog unless radiosity has `media on` (POV-Ray drops Q_VOLUME for them).
    const bool fogged = !radiosity_ray_ || desc_.settings.radiosity.media;
    // Media too: first the interiors' (POV's ComputeTextureColour), then the atmosphere's.
    // The rainbows come before the atmosphere and the fog, as in POV-Ray's TraceRay.
    if (!hit) return fogged ? with_fog(ray, 2e10, atmosphere_media(ray, 2e10, with_rainbows(ray, 2e10, sky(ray.dir)))) : sky(ray.dir);
    depth = hit->t;
    const Vec3 c = shade(ray, *hit, kind, level, weight);
    if (!fogged) return c;
    return with_fog(ray, hit->t, atmosphere_media(ray, hit->t, with_rainbows(ray, hit->t, interior_media(ray, hit->t, c))));
  }

  // The light reaching a media sample point from a light, after shadows (POV's TestShadow).
  bool light_at(int li, const Vec3& p, Vec3& to_light, Vec3& colour) override {
    const LightDesc& light = desc_.lights[li];
    LightSample ls = sample_light(light, p);
    if (max_component(glm::abs(ls.color)) < kEpsilon) return false;
    if (!light.shadowless || light.projected_through) ls.color = shadow_filter(p, ls, light, li);
    if (max_component(glm::abs(ls.color)) < kEpsilon) return false;
    to_light = ls.dir;
    colour = ls.color;
    return true;
  }

 private:
  // What reaches p of a light's colour along a shadow ray to a point at `distance` in direction
  // `dir` (POV's TracePointLightShadowRay): opaque blockers stop it, transparent ones filter it
  // and the ray goes on from them.
  Vec3 point_shadow(const Vec3& p, const Vec3& dir, double distance, Vec3 color, int light) {
    Ray ray{p, dir};
    double remaining = distance;
    // projected_through: no light unless the ray to the light meets the object before the light;
    // then only what lies before the object shadows (POV-Ray's TracePointLightShadowRay).
    double cut = 0.0;  // the part of the ray next to the light where nothing shadows
    const LightDesc& ld = desc_.lights[light];
    if (ld.projected_through) {
      const Transform& t = ld.projected_transform;
      const Ray local{apply_point(t.inv, p), apply_vector(t.inv, dir)};  // t stays the world distance
      const std::optional<double> through = compiled_hit(*ld.projected_through, local, kMinIsectDepth, ctx_.scratch.csg);
      if (!through || *through >= distance) return Vec3(0.0);
      if (ld.shadowless) return color;
      cut = distance - *through;
    }
    if (scene_.all_opaque) {
      ctx_.stats.shadow_rays++;
      // POV-Ray's shadow cache: the last occluder of this light is tested first.
      if (ctx_.shadow_caches.size() < desc_.lights.size()) ctx_.shadow_caches.resize(desc_.lights.size());
      const bool blocked = occluded(scene_.geometry, ray, kShadowTolerance, remaining - cut - kShadowTolerance,
                                    kNoShadow, ctx_.scratch, ctx_.shadow_caches[light]);
      if (blocked) return Vec3(0.0);
      return shadow_media(ray, distance, nullptr, 0, false, desc_.lights[light], color);
    }
    // The shadow ray starts inside whatever the ray that reached p was inside, and enters or
    // leaves an interior at each transparent surface it passes (POV's ComputeShadowMedia).
    constexpr int kMaxShadowInteriors = 16;
    int inside[kMaxShadowInteriors];
    int inside_count = 0;
    for (int m : ctx_.interiors)
      if (inside_count < kMaxShadowInteriors) inside[inside_count++] = m;
    // After the first transparent surface, the legs that follow test only the objects their
    // segment reaches (segment_items), which gives each leg the same hit without a new walk of
    // the accelerator.
    bool on_segment = false;
    while (true) {
      ctx_.stats.shadow_rays++;
      const double lo = kShadowTolerance, hi = remaining - cut - kShadowTolerance;
      const std::optional<Hit> hit =
          on_segment ? intersect_items(scene_.geometry, ray, lo, hi, kNoShadow, ctx_.scratch, ctx_.scratch.segment)
                     : intersect(scene_.geometry, ray, lo, hi, kNoShadow, ctx_.scratch);
      if (!hit)
        return remaining > kShadowTolerance ? shadow_media(ray, remaining, inside, inside_count, false, desc_.lights[light], color)
                                            : color;
      const int material = scene_.geometry.shape_materials[hit->shape];
      const int parts = part_materials_of(hit->shape);
      if (material < 0 || (parts < 0 ? scene_.opaque[material] : scene_.parts_opaque[parts])) return Vec3(0.0);
      // Light through a photon target that refracts this light's photons arrives as photons.
      if (scene_.photons && scene_.photons->surface.size() > 0 && !lit_ignores_photons_ &&
          photon_blocks_shadow(scene_.photon_shapes, hit->shape, desc_.lights[light].photon_flags))
        return Vec3(0.0);
      const bool from_inside = glm::dot(hit->shading_normal, ray.dir) > 0.0;
      ShadowCaustics caustics;
      caustics.power = desc_.materials[material].interior.caustics;
      caustics.normal = from_inside ? -hit->shading_normal : hit->shading_normal;
      caustics.dir = ray.dir;
      caustics.surface = {hit->point, caustics.normal};
      caustics.uv.hit = &*hit;
      color *= parts < 0 || (from_inside && desc_.materials[material].interior_texture >= 0 &&
                             desc_.part_materials[parts].interior_texture_first)
                   ? shadow_filter_of(surface_texture(desc_.materials[material], from_inside), hit->point, 0, caustics)
                   : blended_shadow_filter(desc_.part_materials[parts], material, *hit, caustics);
      color = shadow_media(ray, hit->t, inside, inside_count, true, desc_.lights[light], color);
      int* found = std::find(inside, inside + inside_count, material);
      if (found != inside + inside_count) {
        // Leaving the interior: the light faded over the distance it travelled inside.
        color *= fade(desc_.materials[material].interior, hit->t, true);
        std::copy(found + 1, inside + inside_count, found);
        inside_count--;
      } else if (inside_count < kMaxShadowInteriors) {
        inside[inside_count++] = material;
      }
      if (max_component(glm::abs(color)) < kEpsilon) return Vec3(0.0);
      ray.origin = hit->point;
      remaining -= hit->t;
      if (!on_segment)
        segment_items(scene_.geometry, ray, 0.5 * kShadowTolerance, remaining - 0.5 * kShadowTolerance, kNoShadow,
                      ctx_.scratch, ctx_.scratch.segment);
      on_segment = true;
    }
  }

  // A hit's uv as the point <u, v, 0> that uv-mapped patterns are evaluated at (POV-Ray's
  // uv_mapping), computed on first use only: most surfaces never need it.
  struct UvPoint {
    const Hit* hit = nullptr;
    mutable bool done = false;
    mutable Vec3 point{0.0};
  };

  // Where a pattern is evaluated: the hit's uv point when it is uv-mapped, else `ep`.
  Vec3 eval_point(const PatternDesc& pattern, const Vec3& ep, const UvPoint& uv) const {
    if (!pattern.uv_mapping || !uv.hit) return ep;
    if (!uv.done) {
      const Vec2 st = surface_uv(scene_.geometry, *uv.hit);
      uv.point = Vec3(st.x, st.y, 0.0);
      uv.done = true;
    }
    return uv.point;
  }

  // POV-Ray's fake caustics (interior { caustics }) for one shadow-ray hit: every layer's filter
  // is multiplied by 1 + |N·D|^power, N the layer's normal (the surface normal facing against the
  // shadow ray, perturbed by the layer's normal pattern), D the shadow ray's direction.
  struct ShadowCaustics {
    double power = 0.0;  // 45 × the scene's value; 0: none
    Vec3 normal{0.0};
    Vec3 dir{0.0};
    const PatternDesc* enclosing[kMaxTextureNesting] = {};  // patterned textures around the layer
    SurfacePoint surface;  // the hit, its normal facing against the shadow ray (for slope patterns)
    UvPoint uv;            // the shadow ray's hit (for uv-mapped patterns)
  };

  // What a surface lets through of a shadow ray (POV's ComputeShadowTexture): the product of
  // its layers' filter and transmit (times the fake caustics); a patterned texture mixes its
  // entries' filters.
  Vec3 shadow_filter_of(const Material& tex, const Vec3& ep, int depth, ShadowCaustics& caustics) const {
    if (tex.texture_map.empty()) {
      Vec3 f(1.0);
      for (const Texture& layer : tex.layers) {
        const Color c = pigment_at(layer.pigment, desc_.pigment_pool, eval_point(layer.pigment.pattern, ep, caustics.uv),
                                   &caustics.surface);
        f *= c.rgb * c.filter + Vec3(c.transmit);
        if (caustics.power == 0.0) continue;
        const double cos_d = glm::dot(layer_normal(layer, ep, caustics, depth), caustics.dir);
        f *= 1.0 + std::pow(std::abs(cos_d), caustics.power);
      }
      return f;
    }
    const Vec3 tp = pattern_point(*tex.pattern, eval_point(*tex.pattern, ep, caustics.uv));
    if (depth < kMaxTextureNesting) caustics.enclosing[depth] = tex.pattern.get();
    auto sub = [&](int i) {
      const bool ok = i >= 0 && i < int(desc_.texture_pool.size()) && depth < kMaxTextureNesting;
      return ok ? shadow_filter_of(desc_.texture_pool[i], tp, depth + 1, caustics) : Vec3(1.0);
    };
    return blend_texture_map(tex, tp, caustics.surface, sub);
  }

  // A layer's normal for the fake caustics: as in shading, perturbed in the space of the
  // `count` enclosing patterned textures.
  Vec3 layer_normal(const Texture& layer, const Vec3& ep, const ShadowCaustics& caustics, int count) const {
    Vec3 ln = caustics.normal;
    if (!layer.normal) return ln;
    for (int i = 0; i < count; i++) ln = warp_normal_into(*caustics.enclosing[i], ln);
    ln = perturb_normal(*layer.normal, desc_.normal_pool, eval_point(layer.normal->pattern, ep, caustics.uv), ln);
    for (int i = count - 1; i >= 0; i--) ln = unwarp_normal_from(*caustics.enclosing[i], ln);
    return ln;
  }

  // The light colour after shadows: one ray for a point light, POV's recursive corner
  // subdivision of the grid for an area light.
  Vec3 shadow_filter(const Vec3& p, const LightSample& centre, const LightDesc& light, int light_index) {
    // Radiosity rays see area lights as point lights (POV-Ray turns Q_AREA_LIGHT off for them).
    if (!light.area_light || (light.area_size1 <= 1 && light.area_size2 <= 1) || radiosity_ray_)
      return point_shadow(p, centre.dir, centre.distance, centre.color, light_index);
    Vec3 axis1 = light.area_axis1, axis2 = light.area_axis2;
    if (light.orient) {
      // Face the axes towards the point, keeping the first axis' length for both (square).
      const double length = glm::length(axis1);
      const Vec3 helper = std::abs(std::abs(centre.dir.z) - 1.0) < 0.01 ? Vec3(0, 1, 0) : Vec3(0, 0, 1);
      axis1 = glm::normalize(glm::cross(centre.dir, helper));
      axis2 = glm::normalize(glm::cross(centre.dir, axis1));
      axis1 *= length;
      axis2 *= length;
    }
    AreaGrid grid{light, light_index, p, centre.color, axis1, axis2, ctx_.area_samples};
    grid.samples.assign(size_t(light.area_size1) * light.area_size2, Vec3(-1.0));
    return area_subset(grid, 0, 0, light.area_size1 - 1, light.area_size2 - 1, 0);
  }

  struct AreaGrid {
    const LightDesc& light;
    int light_index;
    Vec3 p;
    Vec3 color;
    Vec3 axis1, axis2;
    std::vector<Vec3>& samples;  // per grid point, red < 0 while not traced yet
  };

  // The shadowed light colour of grid point (u, v).
  Vec3 area_sample(AreaGrid& g, int u, int v) {
    Vec3& cached = g.samples[size_t(u) * g.light.area_size2 + v];
    if (cached.r >= 0.0) return cached;
    const int n1 = g.light.area_size1, n2 = g.light.area_size2;
    double ju = u, jv = v;
    if (g.light.jitter) {
      // POV-Ray adds a random ±½ cell here; a hash of the shaded point, the light and the grid
      // sample gives the same spread while every render of the scene stays bit-identical.
      const glm::dvec2 j = area_jitter(g.p, g.light_index, u, v);
      ju += j.x;
      jv += j.y;
    }
    Vec3 offset(0.0);
    if (g.light.circular) {
      // Squares of samples mapped onto circles of the same "radius".
      ju = ju / (n1 - 1) - 0.5 + 0.001;
      jv = jv / (n2 - 1) - 0.5 + 0.001;
      const double scale = std::max(std::abs(ju), std::abs(jv)) / std::sqrt(ju * ju + jv * jv);
      offset = g.axis1 * (ju * scale) + g.axis2 * (jv * scale);
    } else {
      if (n1 > 1) offset += g.axis1 * (ju / (n1 - 1) - 0.5);
      if (n2 > 1) offset += g.axis2 * (jv / (n2 - 1) - 0.5);
    }
    LightDesc moved = g.light;
    moved.position += offset;
    moved.point_at += offset;
    const LightSample s = sample_light(moved, g.p);
    cached = point_shadow(g.p, s.dir, s.distance, g.color, g.light_index);
    return cached;
  }

  static double colour_distance(const Vec3& a, const Vec3& b) {
    return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
  }

  // POV's TraceAreaLightSubsetShadowRay: trace the corners of a sub-rectangle; split it into
  // four while the level is below `adaptive` or the corners differ; average the four parts.
  Vec3 area_subset(AreaGrid& g, int u1, int v1, int u2, int v2, int level) {
    Vec3 c[4] = {area_sample(g, u1, v1), area_sample(g, u2, v1), area_sample(g, u1, v2), area_sample(g, u2, v2)};
    if ((u2 - u1 > 1 || v2 - v1 > 1) &&
        (level < g.light.adaptive || colour_distance(c[0], c[1]) > 0.1 || colour_distance(c[1], c[3]) > 0.1 ||
         colour_distance(c[3], c[2]) > 0.1 || colour_distance(c[2], c[0]) > 0.1)) {
      const int um_lo = (u1 + u2) / 2, um_hi = (u1 + u2 + 1) / 2;
      const int vm_lo = (v1 + v2) / 2, vm_hi = (v1 + v2 + 1) / 2;
      c[0] = area_subset(g, u1, v1, um_lo, vm_lo, level + 1);
      c[1] = area_subset(g, um_hi, v1, u2, vm_lo, level + 1);
      c[2] = area_subset(g, u1, vm_hi, um_lo, v2, level + 1);
      c[3] = area_subset(g, um_hi, vm_hi, u2, v2, level + 1);
    }
    return (c[0] + c[1] + c[2] + c[3]) * 0.25;
  }

  // True when every interior the ray is in is hollow (POV's IsHollowRay): fog applies then.
  bool hollow_ray() const {
    for (int m : ctx_.interiors)
      if (m < 0 || !desc_.materials[m].hollow) return false;
    return true;
  }

  // The media of the interiors a camera-side ray travels in, over `depth` (when all of them are
  // hollow, as POV-Ray requires), then the result; lights scatter in them toward the eye.
  Vec3 interior_media(const Ray& ray, double depth, const Vec3& color) {
    if (ctx_.interiors.empty() || !hollow_ray()) return color;
    std::vector<const MediaDesc*>& list = ctx_.media.media;
    list.clear();
    for (int m : ctx_.interiors)
      for (const MediaDesc& media : desc_.materials[m].interior.media) list.push_back(&media);
    if (list.empty()) return color;
    return apply_media(list, MediaSegment{ray.origin, ray.dir, depth, false}, desc_, this, ctx_.media, color,
                       ctx_.transmittance);
  }

  // The scene's atmosphere media over `depth` of a ray outside every non-hollow object.
  Vec3 atmosphere_media(const Ray& ray, double depth, const Vec3& color) {
    if (desc_.atmosphere.empty() || !hollow_ray()) return color;
    std::vector<const MediaDesc*>& list = ctx_.media.media;
    list.clear();
    for (const MediaDesc& media : desc_.atmosphere) list.push_back(&media);
    return apply_media(list, MediaSegment{ray.origin, ray.dir, depth, false}, desc_, this, ctx_.media, color,
                       ctx_.transmittance);
  }

  // What media take from a shadow ray over `length` (POV's ComputeShadowColour and
  // ComputeShadowMedia): the media of the `count` interiors it is in when all are hollow (at a
  // surface it passes), and the atmosphere's and the fog's for lights with media_attenuation (and
  // media_interaction): at a surface always, on the last stretch to the light when all are hollow.
  Vec3 shadow_media(const Ray& ray, double length, const int* inside, int count, bool at_surface,
                    const LightDesc& light, Vec3 color) {
    bool hollow = true;
    for (int i = 0; i < count; i++) hollow = hollow && inside[i] >= 0 && desc_.materials[inside[i]].hollow;
    std::vector<const MediaDesc*>& list = ctx_.shadow_media.media;
    const MediaSegment segment{ray.origin, ray.dir, length, true};
    double ignored = 1.0;
    if (at_surface && count > 0 && hollow) {
      list.clear();
      for (int i = 0; i < count; i++)
        for (const MediaDesc& media : desc_.materials[inside[i]].interior.media) list.push_back(&media);
      color = apply_media(list, segment, desc_, nullptr, ctx_.shadow_media, color, ignored);
    }
    if (!light.media_attenuation || !light.media_interaction) return color;
    if (max_component(color) < kEpsilon || (!at_surface && !hollow)) return color;
    if (!desc_.atmosphere.empty()) {
      list.clear();
      for (const MediaDesc& media : desc_.atmosphere) list.push_back(&media);
      color = apply_media(list, segment, desc_, nullptr, ctx_.shadow_media, color, ignored);
    }
    // Fog dims the light too, where the shadow ray is in no non-hollow object.
    return hollow ? with_fog(ray, length, color, true) : color;
  }

  // POV-Ray's ComputeFog: each fog attenuates what lies `width` along the ray and adds its colour
  // (a shadow ray's only loses light; its caller decides whether the ray is in fog).
  Vec3 with_fog(const Ray& ray, double width, const Vec3& color, bool shadow = false) const {
    if (desc_.fogs.empty() || (!shadow && !hollow_ray())) return color;
    Vec3 attenuation(1.0), added(0.0);
    for (const Fog& fog : desc_.fogs) {
      if (std::abs(fog.distance) <= kEpsilon) continue;
      double density = 1.0, fog_width = width;
      if (fog.has_turbulence) {
        // POV-Ray samples the turbulence at the middle of the stretch, scaled by its amount, and
        // thins the fog by it, the less the further the stretch reaches.
        const Vec3 mid = (ray.origin + ray.dir * (0.5 * width)) * fog.turbulence.amount;
        const double k = std::exp(-width / fog.distance);
        const double turb = turbulence(mid, fog.turbulence, desc_.settings.noise_generator);
        fog_width = width * (1.0 - k * std::min(1.0, turb * fog.turb_depth));
      }
      if (fog.type == 2) {
        // Ground fog: density 1 below fog_offset, 1/(1+y²) above it (in fog_alt units); its
        // integral along the ray is atan.
        const double start = (glm::dot(ray.origin, fog.up) - fog.offset) / fog.alt;
        const double end = (glm::dot(ray.origin + ray.dir * width, fog.up) - fog.offset) / fog.alt;
        if (start <= 0.0) density = end <= 0.0 ? 1.0 : (std::atan(end) - start) / (end - start);
        else if (end <= 0.0) density = (std::atan(start) - end) / (start - end);
        else if (std::abs(start - end) > kEpsilon) density = (std::atan(start) - std::atan(end)) / (start - end);
        else density = 1.0 / (start * start + 1.0);
      }
      const double att = std::max(std::exp(-fog_width * density / fog.distance), fog.color.transmit);
      attenuation *= att * ((1.0 - fog.color.filter) + fog.color.filter * fog.color.rgb);
      if (!shadow) added += (1.0 - att) * fog.color.rgb;
    }
    return added + attenuation * color;
  }

  // POV-Ray's ComputeRainbow for a ray outside every non-hollow object whose hit (or miss, at 2e10)
  // is `depth` away: each rainbow that the ray sees within its arc mixes its colour-map colour in,
  // the more the further the hit (exp(-depth / distance)), less towards the arc's ends; the
  // results of the rainbows seen are averaged.
  Vec3 with_rainbows(const Ray& ray, double depth, const Vec3& color) const {
    if (desc_.rainbows.empty() || !hollow_ray()) return color;
    Vec3 sum(0.0);
    int seen = 0;
    for (size_t i = 0; i < desc_.rainbows.size(); i++) {
      const Rainbow& r = desc_.rainbows[i];
      if (r.color_map.empty() || r.distance == 0.0 || r.width == 0.0) continue;
      const double x = glm::dot(ray.dir, r.right);
      double y = glm::dot(ray.dir, r.up);
      const double l = x * x + y * y;
      if (l > 0.0) y /= std::sqrt(l);
      const double angle = std::abs(std::acos(std::clamp(y, -1.0, 1.0)));
      if (angle > r.arc_angle) continue;
      const double cos_bow = glm::dot(ray.dir, r.antisolar);
      if (cos_bow < 0.0) continue;
      double index = (std::acos(std::min(cos_bow, 1.0)) - r.angle) / r.width;
      // POV-Ray jitters the index at random; a hash of the ray's direction spreads it alike and
      // keeps every render of the scene the same.
      if (r.jitter > 0.0) index += (2.0 * unit_hash(ray.dir, i) - 1.0) * r.jitter;
      if (index < 0.0 || index > 1.0 - kEpsilon) continue;
      const Color c = color_map_lookup(r.color_map, index);
      double fade = 0.0;
      if (r.falloff_width > 0.0 && angle > r.falloff_angle) {
        fade = (angle - r.falloff_angle) / r.falloff_width;
        fade = (3.0 - 2.0 * fade) * fade * fade;
      }
      const double k = std::max(std::exp(-depth / r.distance), fade * (1.0 - c.transmit) + c.transmit);
      const double f = c.filter * (1.0 - k);
      sum += k * color * ((1.0 - f) + f * c.rgb) + (1.0 - k) * c.rgb;
      seen++;
    }
    return seen > 0 ? sum / double(seen) : color;
  }

  // A number in [0, 1) from a direction and a salt, the same for the same inputs.
  static double unit_hash(const Vec3& v, size_t salt) {
    uint64_t h = 0x2545f4914f6cdd1dULL ^ uint64_t(salt);
    for (double c : {v.x, v.y, v.z}) {
      uint64_t bits;
      std::memcpy(&bits, &c, sizeof bits);
      h = mix64(h ^ bits);
    }
    return double(h >> 11) / double(uint64_t(1) << 53);
  }

  // What a ray that hits nothing sees (POV-Ray 3.7's ComputeSky): the sky_sphere's pigments, the
  // last written on top, then the background behind them, its filter and transmit ignored unless
  // the render has an alpha channel (+UA) and the ray is not a reflection. Sets the ray's
  // transmittance: what the filter and transmit of the sky and background let through.
  Vec3 sky(const Vec3& dir) {
    ctx_.transmittance = 0.0;
    const bool alpha = ctx_.alpha && ctx_.alpha_background;
    Color background = desc_.background;
    if (!alpha) background.filter = background.transmit = 0.0;
    if (!desc_.sky_sphere && !alpha) return desc_.background.rgb;
    if (alpha && desc_.version < 3.7) {
      // POV-Ray 3.7 gives scenes of earlier versions a fully transparent black background.
      ctx_.transmittance = 1.0;
      return Vec3(0.0);
    }
    Vec3 color(0.0), filter(1.0);
    if (desc_.sky_sphere) {
      const SkySphere& sky = *desc_.sky_sphere;
      const Vec3 p = apply_point(sky.transform.inv, dir);
      if (desc_.version < 3.7) return legacy_sky(sky, p);
      for (int i = int(sky.pigments.size()) - 1; i >= 0; i--) {
        const Color c = pigment_at(sky.pigments[i], desc_.pigment_pool, p);
        color += c.rgb * (1.0 - c.filter - c.transmit) * filter * sky.emission;
        filter *= c.rgb * c.filter + Vec3(c.transmit);
      }
    }
    color += background.rgb * (1.0 - background.filter - background.transmit) * filter;
    filter *= background.rgb * background.filter + Vec3(background.transmit);
    if (alpha) ctx_.transmittance = std::min(1.0, std::abs(greyscale(filter)));
    return color;
  }

  // POV-Ray 3.6's sky_sphere, which 3.7 keeps for scenes of earlier versions: each layer shows
  // in proportion to what the layers above pass (the sum of their multiplied filters and
  // transmits), and the background shows through the product of all the layers' colours,
  // weighted by the product of their filters plus that of their transmits.
  Vec3 legacy_sky(const SkySphere& sky, const Vec3& p) const {
    Vec3 color(0.0), through(1.0);
    double through_filter = 1.0, through_transmit = 1.0, pass = 1.0;
    for (int i = int(sky.pigments.size()) - 1; i >= 0; i--) {
      const Color c = pigment_at(sky.pigments[i], desc_.pigment_pool, p);
      color += c.rgb * (pass * (1.0 - c.filter - c.transmit));
      through *= c.rgb;
      through_filter *= c.filter;
      through_transmit *= c.transmit;
      pass = std::abs(through_filter) + std::abs(through_transmit);
    }
    color *= sky.emission;
    return color + desc_.background.rgb * (through * through_filter + Vec3(through_transmit));
  }

  // POV's ComputeReflection: the mirror direction about the layer normal; where a perturbed
  // normal would send the ray below the true surface, the raw normal fixes it.
  static Vec3 reflect_dir(const Vec3& d, const Vec3& n, const Vec3& raw) {
    Vec3 r = d - 2.0 * glm::dot(d, n) * n;
    const double below = glm::dot(r, raw);
    if (below < 0.0) {
      if (glm::dot(r, n) < 0.0) r = d - 2.0 * glm::dot(d, raw) * raw;
      else r -= 2.0 * below * raw;
    }
    return glm::normalize(r);
  }

  // The hit being shaded, shared by every texture a patterned texture mixes.
  struct Surface {
    const Ray& ray;
    RayKind kind;
    int level;
    double weight;
    double t;           // hit distance
    Vec3 p;             // hit point (world)
    Vec3 n;             // unit normal facing the ray
    int material;       // the object's material index (its interior decides refraction)
    bool ray_inside;    // the arriving ray travels inside that interior
    int shape;          // the hit shape (its photon flags)
    // The patterned textures enclosing the one being shaded, outermost first.
    const PatternDesc* enclosing[kMaxTextureNesting];
    int enclosing_count = 0;
    // What slope patterns see as the normal (POV-Ray's PNormal): n, until a layer's normal
    // pattern replaces it with its perturbed normal, which then holds for the rest of this hit
    // (later layers, and the texture_map entries shaded after that one).
    Vec3 pattern_normal{0.0};
    UvPoint uv;  // the hit, for uv-mapped patterns
  };

  // The index in SceneDesc::part_materials of a multi-textured shape's entry, or -1.
  int part_materials_of(int shape) const {
    const auto& all = desc_.part_materials;
    if (all.empty()) return -1;
    const auto it = std::lower_bound(all.begin(), all.end(), shape, [](const auto& e, int s) { return e.shape < s; });
    return it != all.end() && it->shape == shape ? int(it - all.begin()) : -1;
  }

  // The material a part of a multi-textured shape shows (its own, or the shape's).
  const Material& part_texture(const SceneDesc::PartMaterials& parts, int part, int own) const {
    static const Material kDefaultMaterial;
    const int m = part >= 0 && part < int(parts.materials.size()) ? parts.materials[part] : kNoMaterial;
    if (m >= 0) return desc_.materials[m];
    return own >= 0 ? desc_.materials[own] : kDefaultMaterial;
  }

  // POV-Ray's ComputeTextureColour for a multi-textured hit: each texture of weight at least
  // adc_bailout shaded in full, the colours and transmittances summed by weight.
  Vec3 blended_textures(const SceneDesc::PartMaterials& parts, const Hit& hit, const Surface& s) {
    std::vector<TextureWeight>& weights = ctx_.texture_weights;
    const size_t first = weights.size();
    texture_weights(scene_.geometry, hit, weights);
    Vec3 colour(0.0);
    double transmittance = 0.0;
    // By index: the rays the textures trace push weights of their own hits above ours.
    for (size_t i = first; i < weights.size(); i++) {
      const TextureWeight w = weights[i];
      if (w.weight < adc_bailout_) continue;
      Surface one = s;
      ctx_.transmittance = 0.0;
      colour += w.weight * texture_colour(part_texture(parts, w.part, s.material), hit.point, one, 0);
      transmittance += w.weight * ctx_.transmittance;
    }
    weights.resize(first);
    ctx_.transmittance = transmittance;
    return colour;
  }

  // The shadow filter of a multi-textured hit: its textures' filters summed by weight.
  Vec3 blended_shadow_filter(const SceneDesc::PartMaterials& parts, int own, const Hit& hit, ShadowCaustics& caustics) {
    std::vector<TextureWeight>& weights = ctx_.texture_weights;
    const size_t first = weights.size();
    texture_weights(scene_.geometry, hit, weights);
    Vec3 filter(0.0);
    for (size_t i = first; i < weights.size(); i++)
      if (weights[i].weight >= adc_bailout_)
        filter += weights[i].weight * shadow_filter_of(part_texture(parts, weights[i].part, own), hit.point, 0, caustics);
    weights.resize(first);
    return filter;
  }

  Vec3 shade(const Ray& ray, const Hit& hit, RayKind kind, int level, double weight) {
    const int material_index = scene_.geometry.shape_materials[hit.shape];
    static const Material kDefaultMaterial;
    const Material& material = material_index >= 0 ? desc_.materials[material_index] : kDefaultMaterial;
    Vec3 n = hit.shading_normal;  // POV-Ray shades smooth triangles with their interpolated normal
    // POV-Ray always shades the side facing the ray; meeting the surface from inside selects the
    // interior_texture, when there is one.
    const bool from_inside = glm::dot(n, ray.dir) > 0.0;
    if (from_inside) n = -n;
    // Is the ray that arrived here travelling inside this object's interior?
    const bool ray_inside = std::find(ctx_.interiors.begin(), ctx_.interiors.end(), material_index) !=
                            ctx_.interiors.end();
    Surface s{ray, kind, level, weight, hit.t, hit.point, n, material_index, ray_inside, hit.shape, {}, 0, n, {&hit}};
    // A blob with component textures or a mesh with a texture list blends them (seen from
    // inside, a mesh's interior_texture replaces them all, as in POV-Ray).
    const int parts = part_materials_of(hit.shape);
    if (parts >= 0 && !(from_inside && material.interior_texture >= 0 && desc_.part_materials[parts].interior_texture_first))
      return blended_textures(desc_.part_materials[parts], hit, s);
    return texture_colour(surface_texture(material, from_inside), hit.point, s, 0);
  }

  // The texture seen from outside, or from inside when the material has an interior_texture.
  const Material& surface_texture(const Material& material, bool from_inside) const {
    const int i = material.interior_texture;
    if (from_inside && i >= 0 && i < int(desc_.texture_pool.size())) return desc_.texture_pool[i];
    return material;
  }

  // POV's ComputeOneTextureColour: a plain texture is lit layer by layer; a patterned one shades
  // the two entries around its pattern value in full and mixes the colours. `ep` is the point in
  // the enclosing texture's pattern space (the hit point at the top).
  // Sets the transmittance of the mix, mixed as the colours are.
  Vec3 texture_colour(const Material& tex, const Vec3& ep, Surface& s, int depth) {
    if (tex.texture_map.empty()) return lighted_layers(tex.layers, ep, s);
    const Vec3 tp = pattern_point(*tex.pattern, eval_point(*tex.pattern, ep, s.uv));
    s.enclosing[s.enclosing_count++] = tex.pattern.get();
    auto sub = [&](int i) {
      const bool ok = i >= 0 && i < int(desc_.texture_pool.size()) && depth + 1 < kMaxTextureNesting;
      ctx_.transmittance = 0.0;
      const Vec3 c = ok ? texture_colour(desc_.texture_pool[i], tp, s, depth + 1) : Vec3(0.0);
      return glm::dvec4(c, ctx_.transmittance);
    };
    const glm::dvec4 c = blend_texture_map(tex, tp, SurfacePoint{s.p, s.pattern_normal}, sub);
    s.enclosing_count--;
    ctx_.transmittance = c.w;
    return Vec3(c);
  }

  // POV's ComputeLightedTexture: ambient, lights, transmission and reflection of layered textures.
  Vec3 lighted_layers(const std::vector<Texture>& layers, const Vec3& ep, Surface& s) {
    const Ray& ray = s.ray;
    const Vec3 d = ray.dir;
    const Vec3 n = s.n;
    const Vec3 p = s.p;
    const int material_index = s.material;
    static const Material kDefaultMaterial;
    const Material& material = material_index >= 0 ? desc_.materials[material_index] : kDefaultMaterial;
    const RayKind kind = s.kind;
    const int level = s.level;
    const double weight = s.weight;
    Vec3 top_normal = n;

    Vec3 result(0.0);
    Vec3 radiosity(0.0);          // the radiosity at this hit, computed for the first layer that needs it
    bool radiosity_done = false;
    Vec3 radiosity_back(0.0);     // the same for the back side (diffuse_back)
    bool radiosity_back_done = false;
    Vec3 filter(1.0);      // what the layers so far let through (POV's filCol)
    double transparency = 1.0;  // its greyscale, which ends the layer loop when small
    // Every layer's reflection waits until all layers and the transmitted ray are done. They go on
    // the thread's stack of them, above those of the hits that led here, and come off at the end:
    // any number of layers, and no allocation per ray once the stack has grown.
    std::vector<LayerReflection>& reflections = ctx_.layer_reflections;
    const size_t first_layer = reflections.size();
    for (const Texture& layer : layers) {
      if (transparency <= adc_bailout_) break;
      // The layer's normal: the surface normal, perturbed by the layer's normal pattern (in the
      // space of the enclosing patterned textures, as POV-Ray warps it there and back).
      Vec3 ln = n;
      if (layer.normal) {
        for (int i = 0; i < s.enclosing_count; i++) ln = warp_normal_into(*s.enclosing[i], ln);
        const SurfacePoint surface{p, s.pattern_normal};
        ln = perturb_normal(*layer.normal, desc_.normal_pool, eval_point(layer.normal->pattern, ep, s.uv), ln, &surface);
        s.pattern_normal = ln;  // in the enclosing textures' space, as POV-Ray leaves it
        for (int i = s.enclosing_count - 1; i >= 0; i--) ln = unwarp_normal_from(*s.enclosing[i], ln);
      }
      if (reflections.size() == first_layer) top_normal = ln;
      const double cos_incidence = -glm::dot(d, ln);
      // A slope pigment sees the layer's normal (POV-Ray perturbs it before the pigment).
      const SurfacePoint surface{p, s.pattern_normal};
      const Color c = pigment_at(layer.pigment, desc_.pigment_pool, eval_point(layer.pigment.pattern, ep, s.uv), &surface);
      const Finish& f = layer.finish;
      LayerReflection refl;
      refl.normal = ln;
      refl.weight = weight * transparency;
      refl.exponent = f.reflection_exponent;
      refl.finish = &f;
      refl.reflectivity = reflectivity(f, cos_incidence, material_index, refl.weight);
      if (f.reflection_metallic > 0.0) refl.reflectivity *= metallic_tint(f.reflection_metallic, cos_incidence, c.rgb);

      const double opacity = layer_opacity(c);
      Vec3 local = c.rgb * f.emission * opacity;
      // With radiosity on, POV-Ray 3.7 scenes drop `ambient`: the radiosity takes its place.
      if (!radiosity_on_ || desc_.version < 3.7) local += c.rgb * f.ambient * desc_.settings.ambient_light * opacity;
      if (radiosity_on_ && ctx_.radiosity.depth < desc_.settings.radiosity.recursion_limit) {
        if (f.raw_diffuse != 0.0)
          local += c.rgb * radiosity_at(s, filter * c.rgb, opacity * f.raw_diffuse, ln, radiosity, radiosity_done) *
                   (opacity * f.raw_diffuse);
        // Backside illumination gathers the radiosity on the other side too (POV-Ray 3.7).
        if (f.raw_diffuse_back != 0.0) {
          Surface back = s;
          back.n = -s.n;
          local += c.rgb * radiosity_at(back, filter * c.rgb, opacity * f.raw_diffuse_back, -ln, radiosity_back,
                                        radiosity_back_done) *
                   (opacity * f.raw_diffuse_back);
        }
      }
      // The pretrace needs only what radiosity rays see: its camera paths skip the lights.
      const bool lights_needed = !ctx_.radiosity.pretrace_eye || radiosity_ray_;
      const bool ignores_photons = s.shape >= 0 && s.shape < int(scene_.photon_shapes.flags.size()) &&
                                   (scene_.photon_shapes.flags[s.shape] & kPhotonIgnore);
      lit_ignores_photons_ = ignores_photons;
      if (lights_needed && (f.diffuse != 0.0 || f.diffuse_back != 0.0 || f.phong != 0.0 || f.specular != 0.0))
        local += direct_light(f, c, p, ln, d, opacity, material);
      if (scene_.photons && !ignores_photons) {
        const PhotonSurface ps{&f, c.rgb, p, n, ln, d, opacity, material.double_illuminate, !radiosity_ray_};
        local += photon_light(*scene_.photons, desc_.settings.photons, ps, ctx_.photon_gather);
      }
      result += local * filter;

      filter *= c.rgb * c.filter + Vec3(c.transmit);
      if (f.conserve_energy) filter *= glm::min(Vec3(1.0), Vec3(1.0) - refl.reflectivity);
      transparency = std::min(1.0, std::abs(0.297 * filter.r + 0.589 * filter.g + 0.114 * filter.b));
      reflections.push_back(refl);
    }

    // Light passing through the surface: straight on when the index does not change, bent by
    // Snell's law otherwise, or totally reflected (then unfiltered by the surface colour).
    bool total_reflection = false;
    double transmittance = 0.0;  // for the alpha channel: what of the background shows through here
    if (transparency > adc_bailout_) {
      const double w = weight * std::max({std::abs(filter.r), std::abs(filter.g), std::abs(filter.b)});
      ctx_.transmittance = 0.0;
      const Vec3 transmitted =
          transmit(ray, p, top_normal, n, material_index, kind, level, w, layers.front().finish, total_reflection);
      Vec3 attenuation(1.0);
      if (s.ray_inside) attenuation = fade(material.interior, s.t, false);
      result += total_reflection ? attenuation * transmitted : attenuation * transmitted * filter;
      if (!total_reflection) transmittance = greyscale(attenuation) * ctx_.transmittance * transparency;
    }
    // Reflected rays see the background opaque, as in POV-Ray (ComputeReflection).
    const bool alpha_background = ctx_.alpha_background;
    ctx_.alpha_background = false;

    // Reflections; after total internal reflection the mirror ray about the top normal was
    // traced already, so layers sharing that normal are skipped.
    for (size_t i = first_layer; i < reflections.size(); i++) {
      const LayerReflection refl = reflections[i];  // a copy: the rays traced below use the stack too
      if (total_reflection && refl.normal == top_normal) continue;
      {
        if (max_component(glm::abs(refl.reflectivity)) <= 0.0) continue;
        ctx_.stats.reflected_rays++;
        double depth;
        const Vec3 dir = reflect_dir(d, refl.normal, n);
        Vec3 reflected = trace(Ray{p, dir}, RayKind::reflected, level + 1, refl.weight, depth);
        if (refl.finish->irid > 0.0) reflected *= irid_colour(*refl.finish, dir, d, refl.normal, p);
        if (refl.exponent != 1.0) reflected = glm::pow(glm::max(reflected, Vec3(0.0)), Vec3(1.0 / refl.exponent));
        result += refl.reflectivity * reflected;
      }
    }
    reflections.resize(first_layer);
    ctx_.alpha_background = alpha_background;
    ctx_.transmittance = transmittance;
    return result;
  }

  // How much of a layer's own colour shows: 1 - filter - transmit, or for scenes of POV-Ray
  // versions before 3.7 the older rule 1 - (filter * max(r, g, b) + transmit) (measured against
  // povray with tests/scenes/legacy_layer_opacity.scene).
  double layer_opacity(const Color& c) const {
    if (desc_.version < 3.7) return 1.0 - (c.filter * max_component(c.rgb) + c.transmit);
    return 1.0 - c.filter - c.transmit;
  }

  // Diffuse, phong and specular light from every light source that lights the object at p (POV's
  // ComputeDiffuseLight: the global lights unless a light_group turns them off, and the lights of
  // its light_group); a double-illuminated surface is lit by lights behind it too (by |N·L|).
  Vec3 direct_light(const Finish& f, const Color& c, const Vec3& p, const Vec3& n, const Vec3& d, double opacity,
                    const Material& material) {
    const bool double_illuminate = material.double_illuminate;
    Vec3 sum(0.0);
    for (int li = 0; li < int(desc_.lights.size()); li++) {
      const LightDesc& light = desc_.lights[li];
      if (light.group == 0 ? !material.global_lights : light.group != material.light_group) continue;
      LightSample ls = sample_light(light, p);
      if (max_component(glm::abs(ls.color)) < kEpsilon) continue;
      double n_dot_l = glm::dot(n, ls.dir);
      // A light behind the surface lights it by the second diffuse value (POV-Ray 3.7's
      // backside illumination: |N·L|, no highlights), unless the surface is double-illuminated.
      bool backside = false;
      if (!double_illuminate && n_dot_l < kEpsilon) {
        if (f.diffuse_back == 0.0) continue;
        backside = true;
      }
      n_dot_l = std::abs(n_dot_l);
      if (!light.shadowless || light.projected_through) {
        ls.color = shadow_filter(p, ls, light, li);
        if (max_component(glm::abs(ls.color)) <= kEpsilon) continue;
      }
      Vec3 here(0.0);  // this light's diffuse and highlights
      if (const double kd = backside ? f.diffuse_back : f.diffuse; kd > 0.0) {
        const double cosine = f.brilliance == 1.0 ? n_dot_l : std::pow(n_dot_l, f.brilliance);
        double intensity = kd * cosine * opacity;
        if (f.crand > 0.0) intensity -= (area_jitter(p, li, -1, -1).x + 0.5) * f.crand;  // POV's ComputeDiffuseColour
        here += intensity * c.rgb * ls.color;
      }
      if (!light.shadowless && !radiosity_ray_ && !backside) {  // fill lights and radiosity rays give no highlights
        if (f.phong > 0.0) {
          const Vec3 r = d - 2.0 * glm::dot(d, n) * n;
          const double cos_r = glm::dot(r, ls.dir);
          if (cos_r > 0.0 && (f.phong_size < 60.0 || cos_r > 0.0008))
            here += f.phong * highlight_power(cos_r, f.phong_size) * ls.color * metallic_tint(f.metallic, n_dot_l, c.rgb);
        }
        if (f.specular > 0.0) {
          const Vec3 h = (ls.dir - d) * 0.5;
          const double length = glm::length(h);
          const double cos_h = length > 0.0 ? glm::dot(h, n) / length : 0.0;
          if (cos_h > 0.0)
            here += f.specular * std::pow(cos_h, 1.0 / f.roughness) * ls.color * metallic_tint(f.metallic, n_dot_l, c.rgb);
        }
      }
      if (f.irid > 0.0) here *= irid_colour(f, ls.dir, d, n, p);
      sum += here;
    }
    return sum;
  }

  // POV-Ray's ComputeIridColour: thin-film interference, a per-channel factor
  // 1 + irid·cos(2π·thickness·(|N·L| + |N·E|) / wavelength), the thickness varied by turbulence.
  Vec3 irid_colour(const Finish& f, const Vec3& to_light, const Vec3& eye, const Vec3& n, const Vec3& p) const {
    double thickness = f.irid_thickness;
    if (f.irid_turbulence != 0.0) {
      Turbulence t;
      t.omega = 0.5;
      t.lambda = 2.0;
      t.octaves = 5;
      const double noise = 2.0 * turbulence(p, t, desc_.settings.noise_generator) - 1.0;
      thickness *= 1.0 + noise * f.irid_turbulence;
    }
    const Vec3& wl = desc_.settings.irid_wavelength;
    const double interference = 2.0 * kPi * thickness * (std::abs(glm::dot(n, to_light)) + std::abs(glm::dot(n, eye)));
    return Vec3(1.0 + f.irid * std::cos(interference / wl.x), 1.0 + f.irid * std::cos(interference / wl.y),
                1.0 + f.irid * std::cos(interference / wl.z));
  }

  Vec3 reflectivity(const Finish& f, double cos_incidence, int material, double& weight) const {
    return finish_reflectivity(f, cos_incidence, f.fresnel ? fresnel_ior(material) : 1.0, weight);
  }

  // The index ratio Fresnel reflection uses (POV's ComputeRelativeIOR: n_object / n_outside
  // when entering, n_outside / n_object when leaving).
  double fresnel_ior(int material) const {
    const double n_obj = material_ior(material);
    const std::vector<int>& stack = ctx_.interiors;
    if (stack.empty()) return n_obj;
    if (std::find(stack.begin(), stack.end(), material) != stack.end())
      return stack.size() == 1 ? 1.0 / n_obj : material_ior(stack.back()) / n_obj;
    return n_obj / material_ior(stack.back());
  }

  double material_ior(int material) const { return material >= 0 ? desc_.materials[material].interior.ior : 1.0; }
  // POV-Ray keeps dispersion in single precision.
  double material_dispersion(int material) const {
    return material >= 0 ? double(float(desc_.materials[material].interior.dispersion)) : 1.0;
  }

  // The transmitted ray (POV's ComputeRefraction). The interior stack decides the index ratio
  // (and the dispersion ratio): entering from outside, leaving the innermost object, leaving an
  // overlap (ratio 1), or entering a nested object — whatever the normal says.
  // After total internal reflection the top layer's iridescence tints the mirrored ray, as in
  // POV-Ray, where that ray is a reflection of the top layer's finish.
  Vec3 transmit(const Ray& ray, const Vec3& p, const Vec3& n, const Vec3& raw, int material, RayKind kind, int level,
                double weight, const Finish& top_finish, bool& total_reflection) {
    std::vector<int>& stack = ctx_.interiors;
    // The stack belongs to the ray being traced: the change made here is undone on return.
    int pushed = 0;
    int removed_at = -1;
    const double n_obj = material_ior(material);
    const double d_obj = material_dispersion(material);
    int bands = material >= 0 ? desc_.materials[material].interior.dispersion_samples : 7;
    double ratio, dispersion;
    if (stack.empty()) {
      stack.push_back(material), pushed = 1;
      ratio = 1.0 / n_obj;
      dispersion = 1.0 / d_obj;
    } else if (stack.back() == material) {
      removed_at = int(stack.size()) - 1;
      stack.pop_back();
      ratio = stack.empty() ? n_obj : n_obj / material_ior(stack.back());
      dispersion = stack.empty() ? d_obj : d_obj / material_dispersion(stack.back());
      if (!stack.empty() && stack.back() >= 0)
        bands = std::max(bands, desc_.materials[stack.back()].interior.dispersion_samples);
    } else if (auto it = std::find(stack.begin(), stack.end(), material); it != stack.end()) {
      removed_at = int(it - stack.begin());
      stack.erase(it);
      ratio = 1.0;
      dispersion = 1.0;
    } else {
      ratio = material_ior(stack.back()) / n_obj;
      dispersion = material_dispersion(stack.back()) / d_obj;
      stack.push_back(material), pushed = 1;
    }
    auto restore = [&] {
      if (pushed) stack.pop_back();
      if (removed_at >= 0) stack.insert(stack.begin() + removed_at, material);
      pushed = 0, removed_at = -1;
    };

    Vec3 color(0.0);
    double depth;
    if (std::abs(ratio - 1.0) < kEpsilon && std::abs(dispersion - 1.0) < kEpsilon) {
      // No bending: the ray continues and does not use up a trace level.
      ctx_.stats.transmitted_rays++;
      color = trace(Ray{p, ray.dir}, kind == RayKind::camera ? RayKind::camera : RayKind::refracted, level, weight,
                    depth);
    } else if (std::abs(dispersion - 1.0) < kEpsilon || band_.monochromatic) {
      const double eta = band_.monochromatic ? dispersion_ior(band_, ratio, dispersion) : ratio;
      color = refract(ray, p, n, raw, eta, level, weight, top_finish, total_reflection, [&] { restore(); });
    } else {
      // Dispersion: one monochromatic ray per band, each weighed by its hue (POV-Ray 3.7). A band
      // totally reflected is reflected as the arriving ray, in the arriving ray's interiors.
      const SpectralBand arriving = band_;
      const std::vector<int> changed = stack;  // the interiors the transmitted rays travel in
      const int pushed_here = pushed, removed_here = removed_at;
      Vec3 sum(0.0);
      for (int i = 0; i < bands; i++) {
        band_ = spectral_band(i, bands);
        bool reflected = false;
        const Vec3 c = refract(ray, p, n, raw, dispersion_ior(band_, ratio, dispersion), level, weight, top_finish,
                               reflected, [&] {
          restore();
          band_ = arriving;
        });
        sum += c * spectral_hue(band_);
        if (reflected) {  // the reflection undid the change: make it again for the next band
          stack = changed;
          pushed = pushed_here, removed_at = removed_here;
        }
        band_ = arriving;
      }
      color = sum / double(bands);
    }
    restore();
    return color;
  }

  // Snell's law with index ratio `eta` (Heckbert's method), or total internal reflection, for
  // which `leave` first returns the interiors and band to those of the arriving ray.
  template <class Leave>
  Vec3 refract(const Ray& ray, const Vec3& p, const Vec3& n, const Vec3& raw, double eta, int level, double weight,
               const Finish& top_finish, bool& total_reflection, Leave&& leave) {
    double depth;
    const double cos_n = -glm::dot(ray.dir, n);  // n faces the ray, so this is positive
    const double k = 1.0 + eta * eta * (cos_n * cos_n - 1.0);
    if (k < 0.0) {
      total_reflection = true;
      leave();
      ctx_.stats.reflected_rays++;
      const bool alpha_background = ctx_.alpha_background;
      ctx_.alpha_background = false;
      const Vec3 dir = reflect_dir(ray.dir, n, raw);
      Vec3 color = trace(Ray{p, dir}, RayKind::reflected, level + 1, weight, depth);
      if (top_finish.irid > 0.0) color *= irid_colour(top_finish, dir, ray.dir, n, p);
      ctx_.alpha_background = alpha_background;
      return color;
    }
    ctx_.stats.refracted_rays++;
    const Vec3 dir = eta * ray.dir + (eta * cos_n - std::sqrt(k)) * n;
    return trace(Ray{p, dir}, RayKind::refracted, level + 1, weight, depth);
  }

  // Interior fading of light that travelled `depth` inside (POV: applied where the ray leaves).
  // Shadow rays use it only with a positive fade_power; lit surfaces with any fade_distance.
  static Vec3 fade(const Interior& in, double depth, bool for_shadow) {
    if (std::abs(in.fade_distance) <= kEpsilon || (for_shadow && in.fade_power <= 0.0)) return Vec3(1.0);
    if (in.fade_power >= 1000.0) return glm::exp(-(Vec3(1.0) - in.fade_color) * (depth / in.fade_distance));
    return in.fade_color + (Vec3(1.0) - in.fade_color) / (1.0 + std::pow(depth / in.fade_distance, in.fade_power));
  }

  // POV-Ray's radiosity in ComputeLightedTexture: computed once per hit, when the layer's share
  // of the pixel (its greyscale colour through the layers above, times opacity and diffuse) is
  // above the bailout; the objects marked no_radiosity are left out of the scene it sees.
  Vec3 radiosity_at(const Surface& s, const Vec3& through, double share, const Vec3& ln, Vec3& cached, bool& done) {
    if (done) return cached;
    const double contribution = (0.297 * through.r + 0.589 * through.g + 0.114 * through.b) * share;
    if (contribution <= adc_bailout_) return cached;
    const double to_eye = glm::length(scene_.camera.location - s.p);
    cached = radiosity_ambient(desc_.settings.radiosity, ctx_.radiosity, *this, s.p, s.n, ln, s.weight * contribution,
                               to_eye, max_level_);
    done = true;
    return cached;
  }

  const RenderScene& scene_;
  const SceneDesc& desc_;
  TraceContext& ctx_;
  int max_level_;        // POV-Ray's maxAllowedTraceLevel: radiosity sample rays raise it
  double adc_bailout_;   // the ray's bailout: radiosity sample rays use the radiosity setting's
  bool radiosity_ray_ = false;  // tracing a radiosity sample ray or a ray it led to
  SpectralBand band_;           // the wavelength band of the ray being traced (dispersion)
  bool lit_ignores_photons_ = false;  // the surface being lit has photons { collect off }
  const bool radiosity_on_ = ctx_.radiosity.cache != nullptr;
};

// Sets `found` to the materials of the top-level objects containing point p, by shape index,
// reusing its memory (orthographic cameras ask this for every ray); hollow ones too, as in
// POV-Ray: they change refraction, and fog stays on inside them (hollow_ray).
void containing_interiors(const SceneGeometry& geo, const Vec3& p, std::vector<int>& found) {
  containing_shapes(geo, p, 0, found);
  size_t n = 0;
  for (int shape : found)
    if (shape >= 0 && shape < int(geo.shape_materials.size())) found[n++] = geo.shape_materials[shape];
  found.resize(n);
}

// True when any layer of the texture, or of any texture its map can pick, has filter or transmit.
bool material_has_filter(const Material& m, const SceneDesc& desc, int depth) {
  const int inside = m.interior_texture;
  if (inside >= 0 && inside < int(desc.texture_pool.size()) && depth < kMaxTextureNesting &&
      material_has_filter(desc.texture_pool[inside], desc, depth + 1))
    return true;
  for (const Texture& layer : m.layers)
    if (m.texture_map.empty() && pigment_has_filter(layer.pigment, desc.pigment_pool)) return true;
  for (const TextureMapEntry& e : m.texture_map)
    if (e.texture >= 0 && e.texture < int(desc.texture_pool.size()) && depth < kMaxTextureNesting &&
        material_has_filter(desc.texture_pool[e.texture], desc, depth + 1))
      return true;
  return false;
}

}  // namespace

void add_stats(TraceStats& a, const TraceStats& b) {
  a.camera_rays += b.camera_rays;
  a.shadow_rays += b.shadow_rays;
  a.reflected_rays += b.reflected_rays;
  a.refracted_rays += b.refracted_rays;
  a.transmitted_rays += b.transmitted_rays;
  a.adc_saves += b.adc_saves;
  a.box_tests += b.box_tests;
  a.object_tests += b.object_tests;
  a.max_level = std::max(a.max_level, b.max_level);
}

RenderScene make_render_scene(SceneDesc desc, const GeometryOptions& geometry) {
  RenderScene scene;
  scene.camera = make_camera(desc.camera, desc.normal_pool);
  scene.opaque.reserve(desc.materials.size());
  for (const Material& m : desc.materials) {
    const bool opaque = !material_has_filter(m, desc, 0);
    scene.opaque.push_back(opaque);
    scene.all_opaque = scene.all_opaque && opaque;
  }
  for (const SceneDesc::PartMaterials& parts : desc.part_materials) {
    // The textures a hit may blend: the parts' own and the shape's (parts and faces without one).
    const int own = desc.shapes.shapes[parts.shape].material;
    bool opaque = own < 0 || scene.opaque[own];
    for (int m : parts.materials) opaque = opaque && (m < 0 || scene.opaque[m]);
    scene.parts_opaque.push_back(opaque);
  }
  scene.photon_shapes = photon_shapes_of(desc);
  scene.geometry = build_geometry(std::move(desc.shapes), geometry);
  scene.desc = std::move(desc);
  containing_interiors(scene.geometry, scene.camera.location, scene.camera_interiors);
  if (scene.desc.settings.photons.enabled) scene.photons = std::make_shared<const PhotonMaps>(shoot_photons(scene));
  return scene;
}

Vec3 trace_camera_ray(const RenderScene& scene, const Ray& ray, TraceContext& ctx) {
  ctx.stats.camera_rays++;
  // The ray starts inside the objects around its origin (the camera location, or a point of an
  // orthographic camera's plane). Their interiors decide Fresnel and refraction ratios as in
  // POV-Ray; fog then skips the ray, as POV-Ray's does inside a non-hollow object.
  if (ray.origin == scene.camera.location) ctx.interiors = scene.camera_interiors;
  else containing_interiors(scene.geometry, ray.origin, ctx.interiors);
  if (ctx.radiosity.cache && ctx.radiosity.final)
    begin_final_camera_ray(ctx.radiosity, ray, scene.desc.settings.radiosity.direction_pool);
  Tracer tracer(scene, ctx);
  double depth;
  ctx.alpha_background = ctx.alpha;
  ctx.transmittance = 0.0;
  const Vec3 c = tracer.trace(ray, RayKind::camera, 0, 1.0, depth);
  ctx.interiors.clear();
  return c;
}

}  // namespace solidray
