// POV-Ray 3.7's dispersion: a refracted ray split into wavelength bands over 380-730 nm, each
// traced with its own index of refraction and weighed by the band's hue.
#pragma once

#include "geometry/math.h"

namespace solidray {

// One wavelength band; POV-Ray keeps both numbers in single precision. The default band is the
// whole spectrum: a ray that is not (yet) monochromatic.
struct SpectralBand {
  float wavelength = 555.0f;  // nm, the band's centre
  float bandwidth = 350.0f;   // nm
  bool monochromatic = false;
};

// Band i of n equal bands over 380-730 nm.
SpectralBand spectral_band(int i, int n);
// The index-of-refraction ratio `ior` for the band under a dispersion ratio `dispersion`:
// ior · dispersion^(-(λ - 555) / 350).
double dispersion_ior(const SpectralBand& band, double ior, double dispersion);
// The band's colour weight (POV-Ray's hue integral over the band, per unit of band): summed over
// the n bands of spectral_band and divided by n, about white.
Vec3 spectral_hue(const SpectralBand& band);

}  // namespace solidray
