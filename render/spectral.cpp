#include "render/spectral.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

constexpr double kViolet = 380.0;
constexpr double kRed = 730.0;
constexpr double kBandwidth = kRed - kViolet;
constexpr double kCentre = (kViolet + kRed) / 2.0;

// The cumulative hue H(380 + 5k nm), k = 0..70, relative to H(380): measured from povray by
// tools/dispersion/measure_hue.py (POV-Ray interpolates its curve linearly between 5 nm steps).
constexpr double kHueStep = 5.0;
constexpr int kHuePoints = 71;
constexpr double kHue[kHuePoints][3] = {
#include "render/spectral_hue.inc"
};

Vec3 hue_integral(double wavelength) {
  const double at = std::clamp((wavelength - kViolet) / kHueStep, 0.0, double(kHuePoints - 1));
  const int i = std::min(int(at), kHuePoints - 2);
  const double f = at - i;
  return (1.0 - f) * Vec3(kHue[i][0], kHue[i][1], kHue[i][2]) + f * Vec3(kHue[i + 1][0], kHue[i + 1][1], kHue[i + 1][2]);
}

}  // namespace

SpectralBand spectral_band(int i, int n) {
  SpectralBand b;
  b.wavelength = float(kViolet + kBandwidth * ((float(i) + 0.5) / float(n)));
  b.bandwidth = float(kBandwidth / float(n));
  b.monochromatic = true;
  return b;
}

double dispersion_ior(const SpectralBand& band, double ior, double dispersion) {
  return ior * std::pow(dispersion, -(double(band.wavelength) - kCentre) / kBandwidth);
}

Vec3 spectral_hue(const SpectralBand& band) {
  const double w = band.wavelength, half = double(band.bandwidth) / 2.0;
  return (hue_integral(w + half) - hue_integral(w - half)) * (kBandwidth / double(band.bandwidth));
}

}  // namespace solidray
