#include "render/renderer.h"

#include <catch2/catch.hpp>

using namespace solidray;

namespace {

// A grey sphere of radius 1 at the origin, seen and lit from (0,0,-3).
SceneDesc lit_sphere(const Color& color, const Finish& finish = {}) {
  SceneDesc scene;
  scene.camera.location = {0, 0, -3};
  scene.camera.look_at = {0, 0, 0};
  scene.camera.has_look_at = true;
  LightDesc light;
  light.position = {0, 0, -3};
  scene.lights.push_back(light);
  Material material;
  material.layers[0].pigment.color = color;
  material.layers[0].finish = finish;
  scene.materials.push_back(material);
  Shape sphere;
  sphere.geom = Sphere{{0, 0, 0}, 1.0};
  sphere.material = 0;
  scene.shapes.shapes.push_back(sphere);
  scene.shapes.roots.push_back(0);
  return scene;
}

Vec3 centre_colour(const SceneDesc& desc) {
  const RenderScene scene = make_render_scene(desc);
  TraceContext ctx;
  return trace_camera_ray(scene, Ray{{0, 0, -3}, {0, 0, 1}}, ctx);
}

}  // namespace

TEST_CASE("trace: head-on lit sphere is pigment * (ambient + diffuse)", "[render]") {
  const Vec3 c = centre_colour(lit_sphere(Color{Vec3(0.5)}));
  CHECK(c.r == Approx(0.5 * (0.1 + 0.6)));
  CHECK(c.g == Approx(c.r));
}

TEST_CASE("trace: diffuse falls off with the cosine to the light", "[render]") {
  SceneDesc desc = lit_sphere(Color{Vec3(1.0)});
  const RenderScene scene = make_render_scene(desc);
  TraceContext ctx;
  // Aim at the point of the sphere whose normal makes 60 degrees with the direction to the light.
  const Vec3 target{std::sin(glm::radians(60.0)), 0, -std::cos(glm::radians(60.0))};
  const Vec3 origin{0, 0, -3};
  const Vec3 c = trace_camera_ray(scene, Ray{origin, glm::normalize(target - origin)}, ctx);
  const double n_dot_l = glm::dot(target, glm::normalize(origin - target));
  CHECK(c.r == Approx(0.1 + 0.6 * n_dot_l));
}

TEST_CASE("trace: phong highlight adds untinted light at the mirror direction", "[render]") {
  Finish finish;
  finish.phong = 0.5;
  const Vec3 c = centre_colour(lit_sphere(Color{Vec3(1.0, 0.0, 0.0)}, finish));
  // cos = 1 at the centre: phong adds 0.5 to every channel, not tinted by the red pigment.
  CHECK(c.r == Approx(0.7 + 0.5));
  CHECK(c.g == Approx(0.5));
}

TEST_CASE("trace: a box between light and surface casts a full shadow", "[render]") {
  SceneDesc desc = lit_sphere(Color{Vec3(1.0)});
  desc.lights[0].position = {0, 0, -10};
  Shape blocker;
  blocker.geom = Box{{-0.2, -0.2, -6}, {0.2, 0.2, -5.5}};
  blocker.material = 0;
  desc.shapes.shapes.push_back(blocker);
  desc.shapes.roots.push_back(1);
  // Ambient only: 1.0 * 0.1.
  CHECK(centre_colour(desc).r == Approx(0.1));
  desc.shapes.shapes[1].flags = kNoShadow;
  CHECK(centre_colour(desc).r == Approx(0.7));
}

TEST_CASE("trace: a mirror facing the camera returns reflected light", "[render]") {
  SceneDesc desc = lit_sphere(Color{Vec3(0.0)});
  desc.materials[0].layers[0].finish.reflection_max = Vec3(1.0);
  desc.materials[0].layers[0].finish.reflection_min = Vec3(1.0);
  desc.background.rgb = {0.0, 0.5, 0.0};
  // A black sphere that mirrors everything sees the background behind the camera.
  CHECK(centre_colour(desc).g == Approx(0.5));
}

TEST_CASE("trace: max_trace_level returns black, not the background, at the limit", "[render]") {
  SceneDesc desc = lit_sphere(Color{Vec3(0.0)});
  desc.background.rgb = {0.0, 0.5, 0.0};
  desc.materials[0].layers[0].finish.reflection_max = Vec3(1.0);
  desc.materials[0].layers[0].finish.reflection_min = Vec3(1.0);
  desc.settings.max_trace_level = 1;
  CHECK(centre_colour(desc).g == Approx(0.0));
}

TEST_CASE("trace: ior 1 transparency passes the ray straight through", "[render]") {
  SceneDesc desc = lit_sphere(Color{Vec3(1.0), 0.0, 1.0});
  desc.background.rgb = {0.25, 0.25, 0.25};
  desc.lights.clear();
  // Fully transmitting, no ambient contribution (opacity 0): the background shows unchanged.
  CHECK(centre_colour(desc).r == Approx(0.25));
}

TEST_CASE("renderer: the image is the same for one and for two threads", "[render]") {
  const RenderScene scene = make_render_scene(lit_sphere(Color{Vec3(0.8, 0.4, 0.2)}));
  RenderOptions one;
  one.width = 70;
  one.height = 50;
  one.threads = 1;
  RenderOptions two = one;
  two.threads = 2;
  RenderStats s1, s2;
  const Image a = render_image(scene, one, s1), b = render_image(scene, two, s2);
  CHECK(a.pixels == b.pixels);
  CHECK(s1.trace.camera_rays == 70u * 50u);
  CHECK(s2.trace.camera_rays == s1.trace.camera_rays);
}

TEST_CASE("renderer: anti-aliasing supersamples only edge pixels", "[render]") {
  const RenderScene scene = make_render_scene(lit_sphere(Color{Vec3(1.0)}));
  RenderOptions options;
  options.width = 40;
  options.height = 30;
  options.antialias = true;
  RenderStats stats;
  render_image(scene, options, stats);
  CHECK(stats.samples > stats.pixels);
  CHECK(stats.samples < stats.pixels * 10);
}

TEST_CASE("renderer: stratified supersampling is deterministic and smooths an edge", "[render]") {
  const RenderScene scene = make_render_scene(lit_sphere(Color{Vec3(1.0)}));
  RenderOptions options;
  options.width = 40;
  options.height = 30;
  options.spp = 16;
  options.threads = 1;
  RenderStats s1, s2;
  const Image a = render_image(scene, options, s1);
  options.threads = 2;
  const Image b = render_image(scene, options, s2);
  CHECK(a.pixels == b.pixels);
  CHECK(s1.samples == s1.pixels * 16);
  CHECK(s1.trace.camera_rays == uint64_t(s1.samples));
  // Some edge pixel of the sphere is partly covered: strictly between background and the lit
  // sphere's darkest value.
  RenderOptions plain = options;
  plain.spp = 0;
  RenderStats s3;
  const Image c = render_image(scene, plain, s3);
  int partial = 0;
  for (size_t i = 0; i < a.pixels.size(); i++)
    if (a.pixels[i].r > 0.0f && c.pixels[i].r == 0.0f) partial++;
  CHECK(partial > 0);
}

TEST_CASE("renderer: AA method 2 and jitter are the same for one and for two threads", "[render]") {
  const RenderScene scene = make_render_scene(lit_sphere(Color{Vec3(1.0)}));
  for (int method : {1, 2}) {
    for (double jitter : {0.0, 1.0}) {
      RenderOptions options;
      options.width = 45;
      options.height = 35;
      options.antialias = true;
      options.aa_method = method;
      options.jitter = jitter;
      options.threads = 1;
      RenderStats s1, s2;
      const Image a = render_image(scene, options, s1);
      options.threads = 2;
      const Image b = render_image(scene, options, s2);
      INFO("method " << method << " jitter " << jitter);
      CHECK(a.pixels == b.pixels);
      CHECK(s1.samples == s2.samples);
      // Method 2 traces every pixel corner, then subdivides only near the edge.
      if (method == 2) CHECK(s1.samples > int64_t(46 * 36));
      CHECK(s1.samples < s1.pixels * 10);
    }
  }
}

TEST_CASE("renderer: AA method 2 averages four equal corners to their colour", "[render]") {
  SceneDesc desc = lit_sphere(Color{Vec3(1.0)});
  desc.lights.clear();
  desc.shapes.shapes.clear();
  desc.shapes.roots.clear();
  desc.background = Color{Vec3(0.25), 0.0, 0.0};
  const RenderScene scene = make_render_scene(desc);
  RenderOptions options;
  options.width = 8;
  options.height = 6;
  options.antialias = true;
  options.aa_method = 2;
  options.aa_threshold = 0.0;  // subdivide everything: every sample is the background
  RenderStats stats;
  const Image image = render_image(scene, options, stats);
  for (const glm::vec3& p : image.pixels) CHECK(p.r == Approx(0.25f));
  CHECK(stats.samples > int64_t(9 * 7));
}

TEST_CASE("renderer: a jittered area light gives the same image every time and on any thread count", "[render]") {
  SceneDesc desc = lit_sphere(Color{Vec3(0.8)});
  // A floor behind the sphere that catches a soft shadow from a light off to the side.
  Shape floor;
  floor.geom = Plane{{0, 0, -1}, -2.0};
  floor.material = 0;
  desc.shapes.shapes.push_back(floor);
  desc.shapes.roots.push_back(1);
  LightDesc& light = desc.lights[0];
  light.position = {-2, 1, -3};
  light.area_light = true;
  light.area_axis1 = {1, 0, 0};
  light.area_axis2 = {0, 1, 0};
  light.area_size1 = light.area_size2 = 4;
  light.jitter = true;
  const RenderScene scene = make_render_scene(desc);
  RenderOptions options;
  options.width = 40;
  options.height = 30;
  options.threads = 1;
  RenderStats s1, s2, s3;
  const Image a = render_image(scene, options, s1);
  const Image b = render_image(scene, options, s2);
  options.threads = 2;
  const Image c = render_image(scene, options, s3);
  CHECK(a.pixels == b.pixels);
  CHECK(a.pixels == c.pixels);
  // The jitter moves the samples: the picture is not the grid's.
  SceneDesc grid = desc;
  grid.lights[0].jitter = false;
  RenderStats s4;
  options.threads = 1;
  const Image d = render_image(make_render_scene(grid), options, s4);
  CHECK(a.pixels != d.pixels);
}
