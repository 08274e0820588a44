// Dispersion: POV-Ray 3.7's wavelength bands, their indices of refraction and hues (the hue curve
// measured from povray by tools/dispersion/measure_hue.py), and the interior settings.
#include "lang/parser.h"
#include "render/spectral.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

using namespace solidray;

namespace {
ParseResult parse(const std::string& text) { return parse_scene_text(text, "d.scene", ParseOptions{}); }
}  // namespace

TEST_CASE("spectral: n bands split 380-730 nm evenly, centres and widths in single precision", "[render][spectral]") {
  const SpectralBand b = spectral_band(0, 7);
  CHECK(b.monochromatic);
  CHECK(b.wavelength == 405.0f);
  CHECK(b.bandwidth == 50.0f);
  CHECK(spectral_band(6, 7).wavelength == 705.0f);
  CHECK(spectral_band(2, 3).wavelength == float(380.0 + 350.0 * (2.5 / 3.0)));
  CHECK_FALSE(SpectralBand{}.monochromatic);
}

TEST_CASE("spectral: the middle band keeps the index, violet bends more, red less", "[render][spectral]") {
  // Entering glass: the ratio is 1 / ior and the dispersion ratio 1 / dispersion.
  const double ratio = 1.0 / 1.5, dispersion = 1.0 / 1.2;
  CHECK(dispersion_ior(spectral_band(3, 7), ratio, dispersion) == Approx(ratio).epsilon(1e-12));
  const double violet = dispersion_ior(spectral_band(0, 7), ratio, dispersion);
  const double red = dispersion_ior(spectral_band(6, 7), ratio, dispersion);
  CHECK(violet < ratio);  // a smaller ratio: a larger index inside
  CHECK(red > ratio);
  // The extremes of the spectrum get ior * dispersion^(±1/2).
  CHECK(violet == Approx(ratio * std::pow(dispersion, 300.0 / 700.0 * 1.0)).epsilon(1e-6));
}

TEST_CASE("spectral: the bands' hues add up to the whole curve, about white, for any band count",
          "[render][spectral]") {
  for (int n : {2, 3, 7, 12, 70}) {
    Vec3 sum(0.0);
    for (int i = 0; i < n; i++) sum += spectral_hue(spectral_band(i, n));
    sum /= double(n);
    INFO("bands " << n);
    // povray's measured total: H(730) - H(380).
    CHECK(sum.r == Approx(0.9938).margin(2e-4));
    CHECK(sum.g == Approx(1.0).margin(2e-4));
    CHECK(sum.b == Approx(0.9962).margin(2e-4));
  }
  // Violet is blue with some red, the middle band green, red red.
  const Vec3 violet = spectral_hue(spectral_band(0, 7)), middle = spectral_hue(spectral_band(3, 7)),
             red = spectral_hue(spectral_band(6, 7));
  CHECK(violet.b > violet.r);
  CHECK(violet.g == 0.0);
  CHECK(middle.g > middle.r);
  CHECK(red.r > red.b);
}

TEST_CASE("spectral: interiors read dispersion and dispersion_samples, at least 2 samples", "[render][spectral]") {
  ParseResult r = parse("sphere { 0, 1 interior { ior 1.5 dispersion 1.1 dispersion_samples 12 } }");
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  REQUIRE(r.scene);
  const Material& m = r.scene->materials[r.scene->shapes.spheres.at(0).material];
  CHECK(m.interior.dispersion == 1.1);
  CHECK(m.interior.dispersion_samples == 12);
  ParseResult d = parse("sphere { 0, 1 interior { ior 1.5 } }");
  REQUIRE(d.scene);
  CHECK(d.scene->materials[d.scene->shapes.spheres.at(0).material].interior.dispersion == 1.0);
  CHECK(d.scene->materials[d.scene->shapes.spheres.at(0).material].interior.dispersion_samples == 7);
  ParseResult bad = parse("sphere { 0, 1 interior { dispersion_samples 1 } }");
  CHECK(bad.error_count == 1);
  CHECK(bad.diagnostics.find("d.scene:1:45: error: dispersion_samples minimum is 2") != std::string::npos);
}
