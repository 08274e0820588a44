#include "render/progress.h"
#include "render/renderer.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace solidray;

TEST_CASE("progress: without AA the share is the samples done of pass 1", "[render]") {
  WorkMeter meter(1000, 0, 0.0);
  meter.add_pass1(250, 0, 0);
  CHECK(meter.fraction() == Approx(0.25));
  meter.add_pass1(750, 0, 0);
  CHECK(meter.fraction() == Approx(1.0));
}

TEST_CASE("progress: pass 1 extends the refined share it has seen to the whole AA pass", "[render]") {
  // 100 pixels, R = 3: a refined pixel costs 9 samples. The first tiles decided 20 pixels, 5 of
  // them refined: a quarter of 100 pixels, 25 × 9 = 225 AA samples expected.
  WorkMeter meter(100, 100, 9.0);
  meter.add_pass1(50, 20, 5);
  CHECK(meter.expected() == Approx(100 + 225));
  CHECK(meter.fraction() == Approx(50.0 / 325.0));
  // Not the old half-and-half split, which called the end of pass 1 50 % done.
  meter.add_pass1(50, 20, 5);
  CHECK(meter.fraction() < 0.5);
}

TEST_CASE("progress: after pass 1 the AA pass is counted exactly (method 1)", "[render]") {
  WorkMeter meter(100, 100, 9.0);
  meter.add_pass1(100, 40, 0);  // pass 1 saw no edge in the pixels it could decide
  CHECK(meter.fraction() == Approx(1.0));
  meter.start_pass2(10);  // but 10 pixels need refining: 90 samples to go
  CHECK(meter.expected() == Approx(190));
  CHECK(meter.fraction() == Approx(100.0 / 190.0));
  meter.add_pass2(50, 4, 36);
  CHECK(meter.fraction() == Approx(136.0 / 190.0));
  meter.add_pass2(50, 6, 54);
  CHECK(meter.fraction() == Approx(1.0));
}

TEST_CASE("progress: method 2's cost per refined pixel is measured as the AA pass goes", "[render]") {
  WorkMeter meter(121, 100, 10.0);  // 11 × 11 corners; prior 10 samples per refined pixel
  meter.add_pass1(121, 100, 20);
  meter.start_pass2(20);
  CHECK(meter.expected() == Approx(121 + 20 * 10.0));
  meter.add_pass2(50, 10, 250);  // the refined pixels so far cost 25 samples each
  CHECK(meter.expected() == Approx(121 + 250 + 10 * 25.0));
  meter.add_pass2(50, 10, 200);
  CHECK(meter.expected() == Approx(121 + 450));
  CHECK(meter.fraction() == Approx(1.0));
}

TEST_CASE("progress: the time left follows the share of work done", "[render]") {
  CHECK(eta_seconds(10.0, 0.25) == Approx(30.0));
  CHECK(eta_seconds(10.0, 1.0) == Approx(0.0));
  CHECK(eta_seconds(0.0, 0.0) == 0.0);
}

namespace {

// A grid of small spheres: many edges, so method 1 refines a good share of the pixels.
RenderScene striped_scene() {
  SceneDesc scene;
  scene.camera.location = {0, 0, -6};
  scene.camera.look_at = {0, 0, 0};
  scene.camera.has_look_at = true;
  LightDesc light;
  light.position = {0, 0, -6};
  scene.lights.push_back(light);
  Material material;
  material.layers[0].pigment.color = Color{Vec3(1.0)};
  scene.materials.push_back(material);
  for (int i = -4; i <= 4; i++)
    for (int j = -3; j <= 3; j++) {
      Shape sphere;
      sphere.geom = Sphere{{i * 0.7, j * 0.7, 0}, 0.25};
      sphere.material = 0;
      scene.shapes.roots.push_back(int(scene.shapes.shapes.size()));
      scene.shapes.shapes.push_back(sphere);
    }
  return make_render_scene(std::move(scene));
}

}  // namespace

TEST_CASE("progress: an AA render reports the end of pass 1 as its share of all samples", "[render]") {
  const RenderScene scene = striped_scene();
  for (int method : {1, 2}) {
    RenderOptions options;
    options.width = 64;
    options.height = 48;
    options.threads = 1;
    options.antialias = true;
    options.aa_method = method;
    options.aa_threshold = 0.1;
    std::vector<double> shares;
    RenderStats stats;
    render_image(scene, options, stats, [&](double f) { shares.push_back(f); });
    REQUIRE(!shares.empty());
    CHECK(shares.back() == Approx(1.0));
    // Pass 1 traced one sample per pixel (method 1) or corner (method 2); the rest are the AA pass's.
    const double pass1 = method == 1 ? 64.0 * 48.0 : 65.0 * 49.0;
    REQUIRE(stats.samples > pass1);
    const double end_of_pass1 = pass1 / double(stats.samples);
    INFO("method " << method << ": samples " << stats.samples << ", pass 1 ends at " << end_of_pass1);
    if (method == 1) {
      // Method 1 knows the AA pass's samples exactly once pass 1 is over.
      CHECK(std::any_of(shares.begin(), shares.end(), [&](double f) { return std::abs(f - end_of_pass1) < 1e-12; }));
    }
    // The AA pass is most of the work here: the old split called the end of pass 1 half done.
    CHECK(end_of_pass1 < 0.4);
    // No share reported is above 1 or below 0.
    CHECK(*std::max_element(shares.begin(), shares.end()) <= 1.0);
    CHECK(*std::min_element(shares.begin(), shares.end()) >= 0.0);
  }
}
