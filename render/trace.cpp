#include "render/trace.h"

#include <algorithm>
#include <cmath>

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

// The pigment colour at a point (solid colours only so far).
Color pigment_at(const Pigment& pigment, const Vec3&) { return pigment.color; }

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

// Light arriving at a point from one light, before shadows: direction to the light, its
// distance (for shadow rays) and its colour after spotlight and distance fading.
struct LightSample {
  Vec3 dir{0.0};
  double distance = 0.0;
  Vec3 color{0.0};
};

LightSample sample_light(const LightDesc& light, const Vec3& p) {
  LightSample s;
  s.color = light.color;
  if (light.kind == LightKind::parallel) {
    s.dir = glm::normalize(light.position - light.point_at);
    // Shadow rays of a parallel light end at the plane through the light perpendicular to it.
    s.distance = glm::dot(light.position - p, s.dir);
    if (s.distance <= 0.0) s.distance = kMaxDistance;
  } else {
    const Vec3 to_light = light.position - p;
    s.distance = glm::length(to_light);
    s.dir = to_light / s.distance;
  }
  if (light.kind == LightKind::spotlight) {
    const Vec3 spot_dir = glm::normalize(light.point_at - light.position);
    const double c = glm::dot(-s.dir, spot_dir);
    if (c <= 0.0) return s.color = Vec3(0.0), s;
    double factor = light.tightness > 0.0 ? std::pow(c, light.tightness) : 1.0;
    const double cos_radius = std::cos(glm::radians(light.radius));
    const double cos_falloff = std::cos(glm::radians(light.falloff));
    if (c < cos_radius) {
      if (c <= cos_falloff || cos_radius <= cos_falloff) {
        factor = 0.0;
      } else {
        const double t = (c - cos_falloff) / (cos_radius - cos_falloff);
        factor *= (3.0 - 2.0 * t) * t * t;
      }
    }
    s.color *= factor;
  }
  if (light.fade_power > 0.0 && light.fade_distance != 0.0 && light.kind != LightKind::parallel)
    s.color *= 2.0 / (1.0 + std::pow(s.distance / light.fade_distance, light.fade_power));
  return s;
}

class Tracer {
 public:
  Tracer(const RenderScene& scene, TraceContext& ctx)
      : scene_(scene),
        desc_(scene.desc),
        ctx_(ctx),
        max_level_(ctx.max_trace_level >= 0 ? ctx.max_trace_level : scene.desc.settings.max_trace_level) {}

  // Colour along a ray at a recursion level with a contribution weight; `depth` receives the
  // hit distance (infinite when nothing was hit).
  Vec3 trace(const Ray& ray, RayKind kind, int level, double weight, double& depth) {
    depth = kInfinity;
    if (level >= max_level_ || weight < desc_.settings.adc_bailout) {
      if (weight < desc_.settings.adc_bailout) ctx_.stats.adc_saves++;
      return Vec3(0.0);  // POV-Ray returns black, not the background, at the limit
    }
    ctx_.stats.max_level = std::max(ctx_.stats.max_level, level + 1);
    const std::optional<Hit> hit = intersect(scene_.geometry, ray, kMinIsectDepth, kMaxDistance, skip_flags(kind));
    if (!hit) return desc_.background.rgb;
    depth = hit->t;
    return shade(ray, *hit, kind, level, weight);
  }

 private:
  // Fraction of a light's colour that reaches p through the scene (1 unblocked, 0 in shadow).
  Vec3 shadow_filter(const Vec3& p, const LightSample& light, int light_index) {
    Vec3 filter(1.0);
    Ray ray{p, light.dir};
    double remaining = light.distance;
    (void)light_index;
    while (true) {
      ctx_.stats.shadow_rays++;
      const std::optional<Hit> hit =
          intersect(scene_.geometry, ray, kShadowTolerance, remaining - kShadowTolerance, kNoShadow);
      if (!hit) return filter;
      const int material = scene_.geometry.set.shapes[hit->shape].material;
      if (material < 0 || scene_.opaque[material]) return Vec3(0.0);
      for (const Texture& layer : desc_.materials[material].layers) {
        const Color c = pigment_at(layer.pigment, hit->point);
        filter *= c.rgb * c.filter + Vec3(c.transmit);
      }
      if (max_component(filter) <= 0.0) return Vec3(0.0);
      ray.origin = hit->point;
      remaining -= hit->t;
    }
  }

  Vec3 shade(const Ray& ray, const Hit& hit, RayKind kind, int level, double weight) {
    const int material_index = scene_.geometry.set.shapes[hit.shape].material;
    static const Material kDefaultMaterial;
    const Material& material = material_index >= 0 ? desc_.materials[material_index] : kDefaultMaterial;
    const Vec3 d = ray.dir;
    Vec3 n = hit.normal;
    const bool inside = glm::dot(n, d) > 0.0;
    if (inside) n = -n;  // POV-Ray always shades the side facing the ray
    const Vec3 p = hit.point;
    const double cos_incidence = -glm::dot(d, n);

    Vec3 result(0.0);
    Vec3 filter(1.0);  // transparency of the layers above the current one
    for (const Texture& layer : material.layers) {
      const Color c = pigment_at(layer.pigment, p);
      const Finish& f = layer.finish;
      const double opacity = 1.0 - c.filter - c.transmit;
      Vec3 local = c.rgb * (f.ambient * desc_.settings.ambient_light + f.emission) * opacity;
      for (int li = 0; li < int(desc_.lights.size()); li++) {
        const LightDesc& light = desc_.lights[li];
        LightSample ls = sample_light(light, p);
        if (max_component(ls.color) <= 0.0) continue;
        const double n_dot_l = glm::dot(n, ls.dir);
        if (n_dot_l < kEpsilon) continue;
        if (!light.shadowless) {
          ls.color *= shadow_filter(p, ls, li);
          if (max_component(ls.color) <= 0.0) continue;
        }
        if (f.diffuse > 0.0) {
          const double intensity = f.brilliance == 1.0 ? n_dot_l : std::pow(n_dot_l, f.brilliance);
          local += f.diffuse * intensity * opacity * c.rgb * ls.color;
        }
        if (light.shadowless) continue;  // fill lights give no highlights
        if (f.phong > 0.0) {
          const Vec3 r = d - 2.0 * glm::dot(d, n) * n;
          const double cos_r = glm::dot(r, ls.dir);
          if (cos_r > 0.0 && (f.phong_size < 60.0 || cos_r > 0.0008))
            local += f.phong * std::pow(cos_r, f.phong_size) * ls.color * metallic_tint(f.metallic, n_dot_l, c.rgb);
        }
        if (f.specular > 0.0) {
          const Vec3 h = (ls.dir - d) * 0.5;
          const double cos_h = glm::dot(h, n) / glm::length(h);
          if (cos_h > 0.0)
            local += f.specular * std::pow(cos_h, 1.0 / f.roughness) * ls.color *
                     metallic_tint(f.metallic, n_dot_l, c.rgb);
        }
      }
      result += local * filter;

      // Reflection of this layer, weighted by what the layers above let through.
      Vec3 reflectivity;
      if (f.fresnel) {
        const double fr = fresnel_reflectance(cos_incidence, relative_ior(material_index, inside));
        reflectivity = fr * f.reflection_max + (1.0 - fr) * f.reflection_min;
      } else {
        const double frac = f.reflection_falloff == 1.0 ? 1.0 - cos_incidence
                                                        : std::pow(1.0 - cos_incidence, f.reflection_falloff);
        reflectivity = frac * f.reflection_max + (1.0 - frac) * f.reflection_min;
      }
      if (f.reflection_metallic > 0.0) reflectivity *= metallic_tint(f.reflection_metallic, cos_incidence, c.rgb);
      reflectivity *= filter;
      if (max_component(reflectivity) > 0.0) {
        const Vec3 dir = d - 2.0 * glm::dot(d, n) * n;
        ctx_.stats.reflected_rays++;
        double depth;
        Vec3 reflected = trace(Ray{p, dir}, RayKind::reflected, level + 1,
                               weight * max_component(glm::max(f.reflection_max, f.reflection_min)), depth);
        if (f.reflection_exponent != 1.0) reflected = glm::pow(glm::max(reflected, Vec3(0.0)), Vec3(1.0 / f.reflection_exponent));
        result += reflectivity * reflected;
      }
      filter *= c.rgb * c.filter + Vec3(c.transmit);
      if (f.conserve_energy) filter *= Vec3(1.0) - reflectivity;
    }

    // Light passing through the surface: straight on when the index does not change,
    // bent by Snell's law otherwise, or totally reflected.
    const double transparency = std::min(1.0, std::abs(0.297 * filter.r + 0.589 * filter.g + 0.114 * filter.b));
    if (transparency > desc_.settings.adc_bailout)
      result += filter * transmit(ray, p, n, inside, material_index, kind, level, weight * max_component(filter));
    return result;
  }

  // Index of refraction of the medium the ray is in, outside the given material.
  double outer_ior(int skip_material) const {
    for (int i = int(ctx_.interiors.size()) - 1; i >= 0; i--)
      if (ctx_.interiors[i] != skip_material) return desc_.materials[ctx_.interiors[i]].interior.ior;
    return 1.0;
  }

  double material_ior(int material) const { return material >= 0 ? desc_.materials[material].interior.ior : 1.0; }

  // Ratio n_from / n_to at a surface of the material, entering when !inside.
  double relative_ior(int material, bool inside) const {
    const double n_obj = material_ior(material);
    return inside ? n_obj / outer_ior(material) : outer_ior(material) / n_obj;
  }

  Vec3 transmit(const Ray& ray, const Vec3& p, const Vec3& n, bool inside, int material, RayKind kind, int level,
                double weight) {
    const double eta = relative_ior(material, inside);
    // Enter or leave the interior while the transmitted ray is traced.
    std::vector<int>& stack = ctx_.interiors;
    int removed_at = -1;
    if (inside) {
      for (int i = int(stack.size()) - 1; i >= 0; i--)
        if (stack[i] == material) {
          removed_at = i;
          break;
        }
      if (removed_at >= 0) stack.erase(stack.begin() + removed_at);
    } else {
      stack.push_back(material);
    }

    Vec3 color(0.0);
    double depth = kInfinity;
    if (eta == 1.0) {
      // No bending: the ray continues and does not use up a trace level.
      ctx_.stats.transmitted_rays++;
      color = trace(Ray{p, ray.dir}, kind == RayKind::camera ? RayKind::camera : RayKind::refracted, level, weight,
                    depth);
    } else {
      const double cos_n = -glm::dot(ray.dir, n);
      const double k = 1.0 + eta * eta * (cos_n * cos_n - 1.0);
      if (k < 0.0) {
        // Total internal reflection: the ray stays in the same medium.
        if (inside) {
          if (removed_at >= 0) stack.insert(stack.begin() + removed_at, material);
        } else {
          stack.pop_back();
        }
        ctx_.stats.reflected_rays++;
        const Vec3 dir = ray.dir - 2.0 * glm::dot(ray.dir, n) * n;
        return trace(Ray{p, dir}, RayKind::reflected, level + 1, weight, depth) * fade(material, inside, depth);
      }
      ctx_.stats.refracted_rays++;
      const Vec3 dir = glm::normalize(eta * ray.dir + (eta * cos_n - std::sqrt(k)) * n);
      color = trace(Ray{p, dir}, RayKind::refracted, level + 1, weight, depth);
    }
    // The transmitted ray travels inside the object when it entered it here.
    if (!inside) color *= fade(material, false, depth);

    if (inside) {
      if (removed_at >= 0) stack.insert(stack.begin() + removed_at, material);
    } else {
      stack.pop_back();
    }
    return color;
  }

  // Interior fading for light that travelled `depth` inside the material (when `inside_ray`).
  Vec3 fade(int material, bool leaving, double depth) const {
    (void)leaving;
    if (material < 0) return Vec3(1.0);
    const Interior& in = desc_.materials[material].interior;
    if (in.fade_distance <= 0.0 || in.fade_power <= 0.0 || !std::isfinite(depth)) return Vec3(1.0);
    if (in.fade_power >= 1000.0) return glm::exp(-(Vec3(1.0) - in.fade_color) * (depth / in.fade_distance));
    return in.fade_color + (Vec3(1.0) - in.fade_color) / (1.0 + std::pow(depth / in.fade_distance, in.fade_power));
  }

  const RenderScene& scene_;
  const SceneDesc& desc_;
  TraceContext& ctx_;
  const int max_level_;
};

}  // namespace

void add_stats(TraceStats& a, const TraceStats& b) {
  a.camera_rays += b.camera_rays;
  a.shadow_rays += b.shadow_rays;
  a.reflected_rays += b.reflected_rays;
  a.refracted_rays += b.refracted_rays;
  a.transmitted_rays += b.transmitted_rays;
  a.adc_saves += b.adc_saves;
  a.max_level = std::max(a.max_level, b.max_level);
}

RenderScene make_render_scene(SceneDesc desc) {
  RenderScene scene;
  scene.camera = make_camera(desc.camera);
  scene.opaque.reserve(desc.materials.size());
  for (const Material& m : desc.materials) {
    bool opaque = true;
    for (const Texture& layer : m.layers)
      opaque = opaque && layer.pigment.color.filter == 0.0 && layer.pigment.color.transmit == 0.0;
    scene.opaque.push_back(opaque);
  }
  scene.geometry = build_geometry(desc.shapes);
  scene.desc = std::move(desc);
  return scene;
}

Vec3 trace_camera_ray(const RenderScene& scene, const Ray& ray, TraceContext& ctx) {
  ctx.stats.camera_rays++;
  Tracer tracer(scene, ctx);
  double depth;
  return tracer.trace(ray, RayKind::camera, 0, 1.0, depth);
}

}  // namespace solidray
