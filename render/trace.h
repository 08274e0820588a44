// Whitted-style recursive ray tracing with POV-Ray 3.7's shading model.
#pragma once

#include "geometry/scene_geometry.h"
#include "geometry/texture_weights.h"
#include "lang/scene.h"
#include "render/camera.h"
#include "render/media.h"
#include "render/photons.h"
#include "render/radiosity.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace solidray {

// Everything the tracer reads: immutable while rendering and shared by all threads.
struct RenderScene {
  SceneDesc desc;
  SceneGeometry geometry;
  Camera camera;
  std::vector<bool> opaque;  // per material: no layer has filter or transmit
  std::vector<bool> parts_opaque;  // per SceneDesc::part_materials entry: every texture it may blend is opaque
  bool all_opaque = true;    // then shadow rays are any-hit queries
  // The interiors (material indices) of the top-level objects that contain the camera location:
  // POV-Ray starts every camera ray inside them (TracePixel::InitRayContainerState).
  std::vector<int> camera_interiors;
  PhotonShapes photon_shapes;             // photon flags and targets of the shapes
  std::shared_ptr<const PhotonMaps> photons;  // shot when the scene has photons { }; else null
};

// Rays traced by kind; one per thread, summed at the end.
struct TraceStats {
  uint64_t camera_rays = 0;
  uint64_t shadow_rays = 0;
  uint64_t reflected_rays = 0;
  uint64_t refracted_rays = 0;
  uint64_t transmitted_rays = 0;
  uint64_t adc_saves = 0;
  uint64_t box_tests = 0;     // top-level bounding hierarchy nodes tested
  uint64_t object_tests = 0;  // top-level objects tested
  int max_level = 0;
};

// Adds b's counts to a.
void add_stats(TraceStats& a, const TraceStats& b);

// One texture layer's reflection, traced after all layers and the transmitted ray (POV-Ray's order).
struct LayerReflection {
  Vec3 reflectivity{0.0};
  Vec3 normal{0.0};  // the layer's (possibly perturbed) normal
  double weight = 0.0;
  double exponent = 1.0;
  const Finish* finish = nullptr;  // for irid
};

// Per-thread scratch: statistics and the stack of interiors the current ray is inside.
struct TraceContext {
  TraceStats stats;
  std::vector<int> interiors;  // material indices, innermost last
  std::vector<Vec3> area_samples;  // reused grid of one area light's shadow samples
  QueryScratch scratch;            // geometry query memory, reused by every ray of the thread
  std::vector<ShadowCache> shadow_caches;  // per light: its last occluder
  // The layer reflections still to trace, of the hit being shaded and of the hits that led to it.
  std::vector<LayerReflection> layer_reflections;
  // The texture weights of the multi-textured hits being shaded (a stack, like layer_reflections).
  std::vector<TextureWeight> texture_weights;
  int max_trace_level = -1;    // the --max-depth override; -1: global_settings max_trace_level
  bool alpha = false;             // the render writes an alpha channel (+UA): rays keep a transmittance
  bool alpha_background = false;  // the ray being traced sees the background's transmit (not under reflections)
  double transmittance = 0.0;     // of the ray traced last: how much of the background shows (alpha = 1 - it)
  RadiosityThread radiosity;   // the radiosity cache and this thread's place in the render
  MediaScratch media;          // media along camera-side rays ...
  MediaScratch shadow_media;   // ... and along the shadow rays their samples send
  std::vector<GatheredPhoton> photon_gather;  // reused by every photon gather of the thread
};

// Prepares a parsed scene for rendering (geometry build with the given options, camera setup).
RenderScene make_render_scene(SceneDesc desc, const GeometryOptions& geometry = {});

// POV-Ray's cubic_spline: 0 below low, 1 from high on, smooth in between (spotlight falloff).
double cubic_spline(double low, double high, double pos);

// POV-Ray's ComputeReflectivity: a finish's reflection for a ray meeting the surface at cosine
// cos_incidence, min at normal incidence and max at grazing (or Fresnel's weights with relative
// index eta); scales `weight` by the strongest reflection. Camera rays and photons share it.
Vec3 finish_reflectivity(const Finish& f, double cos_incidence, double eta, double& weight);
// Linear radiance seen along a camera ray; with ctx.alpha, premultiplied by the alpha that
// ctx.transmittance then gives (alpha = 1 - transmittance), as POV-Ray keeps it.
Vec3 trace_camera_ray(const RenderScene& scene, const Ray& ray, TraceContext& ctx);

}  // namespace solidray
