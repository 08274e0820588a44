// Photons: the kd-tree against a brute-force search, the shooting grid, and repeatable maps.
#include "lang/parser.h"
#include "render/photons.h"
#include "render/renderer.h"
#include "render/trace.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

using namespace solidray;

namespace {

// The photons a brute-force search keeps and the radius it reports (POV-Ray's rule: the
// radius asked for, or with more than max_count inside it, the distance of the farthest kept).
double brute_gather(const std::vector<Photon>& photons, const Vec3& p, double radius, int max_count,
                    const Vec3* normal, std::vector<double>& kept) {
  std::vector<double> inside;
  for (const Photon& ph : photons) {
    const Vec3 v = ph.point - p;
    double d = glm::dot(v, v);
    if (normal) d += std::abs(glm::dot(*normal, v)) * d * 16.0;
    if (d < radius * radius) inside.push_back(d);
  }
  std::sort(inside.begin(), inside.end());
  if (int(inside.size()) <= max_count) {
    kept = inside;
    return radius;
  }
  kept.assign(inside.begin(), inside.begin() + max_count);
  return std::sqrt(kept.back());
}

SceneDesc parse_text(const std::string& text) {
  ParseResult r = parse_scene_text(text, "photons_test.pov", ParseOptions{});
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  return std::move(*r.scene);
}

}  // namespace

TEST_CASE("photon map: gathers the same photons and radius as a brute-force search", "[render][photons]") {
  const uint32_t seed = 12345;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Photon> photons;
  for (int i = 0; i < 3000; i++) {
    Photon ph;
    // Half on a plane (as on a floor), half in a cube.
    ph.point = i % 2 ? Vec3(u(rng), 0.0, u(rng)) : Vec3(u(rng), u(rng), u(rng));
    photons.push_back(ph);
  }
  const PhotonMap map(photons);
  REQUIRE(map.size() == photons.size());
  std::vector<GatheredPhoton> got;
  std::vector<double> want;
  const Vec3 up(0.0, 1.0, 0.0);
  for (int q = 0; q < 300; q++) {
    INFO("seed " << seed << " query " << q);
    const Vec3 p(u(rng), q % 3 == 0 ? 0.0 : u(rng), u(rng));
    const double radius = 0.05 + 0.4 * (u(rng) + 1.0);
    const int max_count = 1 + q % 120;
    const Vec3* normal = q % 2 ? &up : nullptr;
    const double r = map.gather(p, radius, max_count, normal, got);
    const double r_want = brute_gather(photons, p, radius, max_count, normal, want);
    std::vector<double> got_d;
    for (const GatheredPhoton& g : got) got_d.push_back(g.first);
    std::sort(got_d.begin(), got_d.end());
    REQUIRE(got_d == want);
    CHECK(r == r_want);
    // The indices name photons at the distances reported.
    for (const GatheredPhoton& g : got) {
      const Vec3 v = map[g.second].point - p;
      double d = glm::dot(v, v);
      if (normal) d += std::abs(glm::dot(*normal, v)) * d * 16.0;
      CHECK(d == g.first);
    }
  }
}

TEST_CASE("photon map: an empty map gathers nothing", "[render][photons]") {
  const PhotonMap map;
  std::vector<GatheredPhoton> got{{1.0, 2}};
  CHECK(map.gather(Vec3(0.0), 1.0, 10, nullptr, got) == 1.0);
  CHECK(got.empty());
}

TEST_CASE("photons: a parallel light shoots POV-Ray's grid of rings over the target's bounding circle",
          "[render][photons]") {
  // A parallel light straight down onto a glass sphere: the rings run from theta 0 to the
  // bounding sphere's radius sqrt(3) (of the box around it) in steps of the spacing; each ring
  // of radius theta has about 2*pi*theta/spacing photons, and the centre one photon.
  const std::string head =
      "global_settings { photons { spacing 0.1 jitter 0 autostop 1 } }\n"
      "light_source { <0, 10, 0> color rgb 1 parallel point_at <0, 0, 0> }\n"
      "plane { y, -2 }\n";
  const std::string glass =
      "sphere { 0, 1 pigment { rgbf 1 } finish { diffuse 0 } interior { ior 1.5 } photons { target refraction on } }\n";
  RenderScene scene = make_render_scene(parse_text(head + glass));
  REQUIRE(scene.photons);
  const double rad = std::sqrt(3.0), spacing = 0.1;
  int64_t expected = 0;
  for (double theta = 0.0; theta < rad; theta += spacing) {
    const double dphi = theta < 1e-10 ? 2.0 * 3.14159265358979323846 : spacing / theta;
    // phi runs over one full turn from a start offset, in steps of dphi.
    const double span = 2.0 * 3.14159265358979323846 - dphi / 2.0;
    expected += int64_t(std::ceil(span / dphi - 1e-9));
  }
  INFO("shot " << scene.photons->shot << " expected " << expected);
  CHECK(std::llabs(scene.photons->shot - expected) <= 20);  // the random start offset may add a step per ring
  // Every photon that went through the sphere lands on the floor or on the sphere's far side.
  REQUIRE(scene.photons->surface.size() > 0);
  for (size_t i = 0; i < scene.photons->surface.size(); i++) {
    const Vec3 p = scene.photons->surface[int(i)].point;
    const bool on_floor = std::abs(p.y + 2.0) < 1e-6;
    const bool on_sphere = std::abs(glm::length(p) - 1.0) < 1e-6;
    CHECK((on_floor || on_sphere));
  }
  // Without `refraction on` nothing is shot at the target.
  const std::string dull = "sphere { 0, 1 pigment { rgbf 1 } interior { ior 1.5 } photons { target } }\n";
  RenderScene none = make_render_scene(parse_text(head + dull));
  REQUIRE(none.photons);
  CHECK(none.photons->shot == 0);
  CHECK(none.photons->surface.size() == 0);
}

TEST_CASE("photons: the same scene stores the same photons every time", "[render][photons]") {
  const std::string text =
      "global_settings { photons { spacing 0.05 } }\n"
      "light_source { <2, 6, -3> color rgb 1 }\n"
      "plane { y, 0 }\n"
      "sphere { <0, 1, 0>, 1 pigment { rgbf 1 } finish { reflection 0.2 } interior { ior 1.5 }\n"
      "  photons { target refraction on reflection on } }\n";
  RenderScene a = make_render_scene(parse_text(text));
  RenderScene b = make_render_scene(parse_text(text));
  REQUIRE(a.photons->surface.size() == b.photons->surface.size());
  REQUIRE(a.photons->surface.size() > 100);
  for (size_t i = 0; i < a.photons->surface.size(); i++) {
    CHECK(a.photons->surface[int(i)].point == b.photons->surface[int(i)].point);
    CHECK(a.photons->surface[int(i)].color == b.photons->surface[int(i)].color);
  }
  CHECK(a.photons->min_radius == b.photons->min_radius);
  CHECK(a.photons->min_radius > 0.0);
}

TEST_CASE("photons: autostop ends the rings once they miss the target", "[render][photons]") {
  auto shot = [](const char* autostop) {
    const std::string text = std::string("global_settings { photons { spacing 0.1 jitter 0 autostop ") + autostop +
                             " } }\nlight_source { <0, 10, 0> color rgb 1 parallel point_at <0, 0, 0> }\n"
                             "plane { y, -2 }\nsphere { 0, 1 pigment { rgbf 1 } interior { ior 1.5 }\n"
                             "  photons { target refraction on } }\n";
    return make_render_scene(parse_text(text)).photons->shot;
  };
  // The rings past radius 1 of the sqrt(3) bounding circle miss the sphere.
  CHECK(shot("0") < shot("1"));
  CHECK(shot("0") > 0);
}

TEST_CASE("photons: the blocks' settings, flags and defaults", "[lang][photons]") {
  const SceneDesc d = parse_text(
      "global_settings { photons { count 5000 gather 10, 50 jitter 0.2 autostop 0.3 adc_bailout 0.1\n"
      "  max_trace_level 4 expand_thresholds 0.5, 20 radius 0.2, 2 } }\n"
      "light_source { <0, 10, 0> color rgb 1 photons { refraction off reflection on area_light } }\n"
      "sphere { 0, 1 photons { target 0.5 refraction on reflection off collect off pass_through } }\n"
      "union { box { 0, 1 } sphere { 2, 1 } photons { target } }\n");
  const PhotonSettings& p = d.settings.photons;
  CHECK(p.enabled);
  CHECK(p.count == 5000);
  CHECK(p.gather_min == 10);
  CHECK(p.gather_max == 50);
  CHECK(p.jitter == 0.2);
  CHECK(p.autostop == 0.3);
  CHECK(p.adc_bailout == 0.1);
  CHECK(p.max_trace_level == 4);
  CHECK(p.expand_tolerance == 0.5);
  CHECK(p.expand_min == 20);
  CHECK(p.radius == 0.2);
  CHECK(p.radius_multiplier == 2.0);
  REQUIRE(d.lights.size() == 1);
  CHECK(d.lights[0].photon_flags == (kLightPhotonRefractOff | kLightPhotonReflectOn | kLightPhotonAreaLight));
  REQUIRE(d.photon_targets.size() == 2);
  CHECK(d.photon_targets[0].sphere);
  CHECK(d.photon_targets[0].spacing == 0.5);
  CHECK(d.shapes.spheres[0].flags ==
        (kPhotonTarget | kPhotonRefractOn | kPhotonReflectOff | kPhotonIgnore | kPhotonPassThrough));
  CHECK_FALSE(d.photon_targets[1].sphere);
  // The defaults of a bare block (POV-Ray's parse.cpp).
  const PhotonSettings q = parse_text("global_settings { photons { spacing 0.02 } }\n").settings.photons;
  CHECK(q.gather_min == 20);
  CHECK(q.gather_max == 100);
  CHECK(q.jitter == 0.4);
  CHECK(q.autostop == 0.5);
  CHECK(q.expand_tolerance == 0.2);
  CHECK(q.expand_min == 35);
  // gather 0, 0 turns photons off; a minimum above the maximum is an error.
  CHECK_FALSE(parse_text("global_settings { photons { gather 0, 0 } }\n").settings.photons.enabled);
  const ParseResult bad = parse_scene_text("global_settings { photons { gather 30, 20 } }\n", "b.pov", ParseOptions{});
  CHECK(bad.error_count == 1);
  CHECK(bad.diagnostics.find("b.pov:1:19: error: photons gather minimum must be less than its maximum") !=
        std::string::npos);
}

TEST_CASE("photons: the picture is the same for any thread count", "[render][photons]") {
  const RenderScene scene = make_render_scene(parse_text(
      "global_settings { photons { spacing 0.02 } }\n"
      "camera { location <0, 3, -4> look_at <0, 0.5, 0> }\n"
      "light_source { <-2, 6, 1> color rgb 1 }\n"
      "plane { y, 0 pigment { color rgb 0.8 } }\n"
      "sphere { <0, 1, 0>, 1 pigment { rgbf 1 } finish { diffuse 0 } interior { ior 1.5 }\n"
      "  photons { target refraction on } }\n"));
  REQUIRE(scene.photons->surface.size() > 1000);
  RenderOptions options;
  options.width = 48;
  options.height = 36;
  RenderStats stats;
  options.threads = 1;
  const Image one = render_image(scene, options, stats);
  options.threads = 3;
  const Image three = render_image(scene, options, stats);
  REQUIRE(one.pixels.size() == three.pixels.size());
  CHECK(one.pixels == three.pixels);
  // The caustic is there: some floor pixel is brighter than the directly lit floor can be.
  float brightest = 0.0f;
  for (const glm::vec3& p : one.pixels) brightest = std::max(brightest, p.g);
  CHECK(brightest > 0.7f);  // the floor lit directly is at most 0.8 * (0.6 + 0.1)
}
