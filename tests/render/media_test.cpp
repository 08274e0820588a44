// The media integrator (render/media.cpp) against closed forms: Beer-Lambert for constant
// absorption, linear growth for constant emission and scattering, the emission-absorption
// integral for fine sampling, densities multiplied, media added, shadow rays.
#include "render/media.h"
#include "render/chi_square.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace solidray;

namespace {

// A light source that reaches every point with the same colour from straight ahead.
class ConstantLight final : public MediaLights {
 public:
  explicit ConstantLight(Vec3 colour) : colour_(colour) {}
  bool light_at(int, const Vec3&, Vec3& to_light, Vec3& colour) override {
    to_light = Vec3(0.0, 0.0, 1.0);
    colour = colour_;
    calls++;
    return true;
  }
  int calls = 0;

 private:
  Vec3 colour_;
};

struct Run {
  Vec3 colour;
  double transmittance = 1.0;
};

Run run(const std::vector<MediaDesc>& media, double depth, const Vec3& behind, bool shadow = false,
        const SceneDesc& scene = SceneDesc{}, MediaLights* lights = nullptr) {
  std::vector<const MediaDesc*> list;
  for (const MediaDesc& m : media) list.push_back(&m);
  MediaScratch scratch;
  Run r;
  r.colour = apply_media(list, MediaSegment{Vec3(0.0), Vec3(0.0, 0.0, 1.0), depth, shadow}, scene, lights, scratch,
                         behind, r.transmittance);
  return r;
}

void check_close(const Vec3& a, const Vec3& b, double eps) {
  INFO("got " << a.r << " " << a.g << " " << a.b << ", expected " << b.r << " " << b.g << " " << b.b);
  CHECK(std::abs(a.r - b.r) <= eps);
  CHECK(std::abs(a.g - b.g) <= eps);
  CHECK(std::abs(a.b - b.b) <= eps);
}

}  // namespace

TEST_CASE("media: constant absorption follows Beer-Lambert with every method", "[render][media]") {
  for (int method : {1, 2, 3}) {
    MediaDesc m;
    m.method = method;
    m.absorption = Vec3(0.5, 1.0, 2.0);
    const Run r = run({m}, 1.5, Vec3(1.0, 0.5, 0.25));
    INFO("method " << method);
    check_close(r.colour, Vec3(std::exp(-0.75), 0.5 * std::exp(-1.5), 0.25 * std::exp(-3.0)), 1e-12);
    const double grey = 0.297 * std::exp(-0.75) + 0.589 * std::exp(-1.5) + 0.114 * std::exp(-3.0);
    CHECK(r.transmittance == Approx(grey).epsilon(1e-12));
  }
}

TEST_CASE("media: constant emission adds emission times length", "[render][media]") {
  MediaDesc m;
  m.emission = Vec3(0.2, 0.4, 0.1);
  const Run r = run({m}, 2.5, Vec3(0.3));
  check_close(r.colour, Vec3(0.3) + Vec3(0.5, 1.0, 0.25), 1e-12);
  CHECK(r.transmittance == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("media: fine sampling converges to the emission-absorption integral", "[render][media]") {
  // Behind-colour 0: what remains is e/σ (1 - exp(-σL)). A density (even a plain one) makes
  // POV-Ray use all the intervals; without one an unlit constant medium gets a single interval.
  PigmentDesc one;
  one.color.rgb = Vec3(1.0);
  MediaDesc m;
  m.method = 2;
  m.intervals = 200;
  m.min_samples = m.max_samples = 2;
  m.absorption = Vec3(1.0);
  m.emission = Vec3(0.6);
  m.density = {one};
  const double expected = 0.6 * (1.0 - std::exp(-3.0));
  CHECK(run({m}, 3.0, Vec3(0.0)).colour.r == Approx(expected).epsilon(1e-4));
  MediaDesc adaptive = m;
  adaptive.method = 3;
  adaptive.intervals = 100;
  CHECK(run({adaptive}, 3.0, Vec3(0.0)).colour.r == Approx(expected).epsilon(0.02));
  // No density: one interval, its two samples at 1/4 and 3/4 of it, each attenuated from the
  // interval's start (POV-Ray's estimate, far from the integral).
  m.density.clear();
  const double single = 0.6 * 3.0 * (std::exp(-0.75) + std::exp(-2.25)) / 2.0;
  CHECK(run({m}, 3.0, Vec3(0.0)).colour.r == Approx(single).epsilon(1e-12));
}

TEST_CASE("media: densities multiply and media add", "[render][media]") {
  MediaDesc a;
  a.absorption = Vec3(1.0);
  PigmentDesc half, fifth;
  half.color.rgb = Vec3(0.5);
  fifth.color.rgb = Vec3(0.4);
  a.density = {half, fifth};  // 0.2 in all
  MediaDesc b;
  b.absorption = Vec3(0.3, 0.0, 0.0);
  const Run r = run({a, b}, 2.0, Vec3(1.0));
  check_close(r.colour, Vec3(std::exp(-(0.2 + 0.3) * 2.0), std::exp(-0.4), std::exp(-0.4)), 1e-12);
}

TEST_CASE("media: shadow rays lose light to extinction but gain no emission", "[render][media]") {
  MediaDesc m;
  m.absorption = Vec3(0.5);
  m.emission = Vec3(1.0);
  m.scattering = Vec3(0.25);
  m.extinction = 2.0;  // scattering dims twice its amount
  const Run r = run({m}, 1.0, Vec3(1.0), true);
  check_close(r.colour, Vec3(std::exp(-1.0)), 1e-12);
  MediaDesc emit_only;
  emit_only.emission = Vec3(1.0);
  check_close(run({emit_only}, 1.0, Vec3(0.5), true).colour, Vec3(0.5), 0.0);
}

TEST_CASE("media: isotropic scattering of a light adds scattering times light times length", "[render][media]") {
  SceneDesc scene;
  scene.lights.push_back(LightDesc{});  // a point light lights the whole segment
  MediaDesc m;
  m.scattering = Vec3(0.1, 0.2, 0.3);
  m.extinction = 0.0;
  ConstantLight light(Vec3(2.0));
  const Run r = run({m}, 3.0, Vec3(0.0), false, scene, &light);
  check_close(r.colour, Vec3(0.6, 1.2, 1.8), 1e-12);
  CHECK(light.calls > 0);
  // media_interaction off: the light does not scatter.
  scene.lights[0].media_interaction = false;
  ConstantLight unused(Vec3(2.0));
  check_close(run({m}, 3.0, Vec3(0.0), false, scene, &unused).colour, Vec3(0.0), 0.0);
  CHECK(unused.calls == 0);
}

TEST_CASE("media: Henyey-Greenstein with eccentricity 0 is isotropic - Mie murky peaks forward", "[render][media]") {
  SceneDesc scene;
  scene.lights.push_back(LightDesc{});
  MediaDesc iso;
  iso.scattering = Vec3(0.1);
  iso.extinction = 0.0;
  MediaDesc hg = iso;
  hg.type = ScatteringType::henyey_greenstein;
  ConstantLight light(Vec3(1.0));
  const double a = run({iso}, 1.0, Vec3(0.0), false, scene, &light).colour.r;
  const double b = run({hg}, 1.0, Vec3(0.0), false, scene, &light).colour.r;
  CHECK(b == Approx(a).epsilon(1e-12));
  MediaDesc murky = iso;
  murky.type = ScatteringType::mie_murky;  // light straight ahead: the forward peak, 51 × 0.4957
  CHECK(run({murky}, 1.0, Vec3(0.0), false, scene, &light).colour.r == Approx(0.1 * 51.0 * 0.495714547));
}

TEST_CASE("media: inverse chi-square matches known quantiles", "[render][media]") {
  CHECK(inverse_chi_square_complement(2.0, 0.5) == Approx(2.0 * std::log(2.0)).epsilon(1e-9));
  CHECK(inverse_chi_square_complement(1.0, 0.9) == Approx(0.0157907740).epsilon(1e-6));
  CHECK(inverse_chi_square_complement(10.0, 0.05) == Approx(18.307038).epsilon(1e-6));
  MediaDesc m;
  m.min_samples = 2;
  m.max_samples = 5;
  const std::vector<double> t = media_sample_thresholds(m);
  REQUIRE(t.size() == 5);
  CHECK(t[3] == Approx(m.variance));  // the last threshold is the variance itself
  CHECK(t[0] < t[1]);
}

TEST_CASE("media: density_file voxels, trilinear and tricubic interpolation", "[render][media]") {
  DensityFile f;
  f.nx = 2, f.ny = 1, f.nz = 1;
  f.values = {0.25, 0.75};
  // No interpolation: the voxel the point falls in.
  CHECK(density_file_value(f, 0, Vec3(0.1, 0.5, 0.5)) == 0.25);
  CHECK(density_file_value(f, 0, Vec3(0.6, 0.5, 0.5)) == 0.75);
  // Outside the unit cube: nothing (1 itself is outside).
  CHECK(density_file_value(f, 1, Vec3(1.0, 0.5, 0.5)) == 0.0);
  CHECK(density_file_value(f, 2, Vec3(-0.01, 0.5, 0.5)) == 0.0);
  // Trilinear: a quarter of the way from voxel 0 to voxel 1 (cell corners at i / n).
  CHECK(density_file_value(f, 1, Vec3(0.125, 0.0, 0.0)) == Approx(0.25 + 0.25 * 0.5));
  // It wraps around the grid: past the last voxel it blends toward the first.
  CHECK(density_file_value(f, 1, Vec3(0.75, 0.0, 0.0)) == Approx(0.5));
  // Tricubic at a cell corner is the voxel value; `interpolate 12` counts as 2 (mod 10).
  CHECK(density_file_value(f, 2, Vec3(0.5, 0.0, 0.0)) == Approx(0.75));
  CHECK(density_file_value(f, 12, Vec3(0.5, 0.0, 0.0)) == Approx(0.75));
}
