// POV-Ray 3.7's noise, equal to povray's to the last bits: lattice noise with smoothstep-weighted
// linear corner terms (noise_generator 1 and 2), Perlin's gradient noise (noise_generator 3), the
// vector noise for normals and warps, fractal turbulence, and the hashed random numbers that
// cells and crackle use. The one measured table (render/noise_table.inc) comes from povray by
// tools/noise/derive.py; the rest is built from POV's generators on first use.
#pragma once

#include <cstdint>

#include "geometry/math.h"
#include "lang/pattern.h"

namespace solidray {

// Scalar noise at p in [0,1] for noise_generator 1, 2 (POV's default) or 3.
double noise(const Vec3& p, int generator = 2);
// Vector noise at p (POV's DNoise), each component roughly in [-1,1]; drives bumps and turbulence.
Vec3 dnoise(const Vec3& p);
// Fractal sum of noise over t.octaves octaves (POV's Turbulence); 0..~2 for generator 2.
double turbulence(const Vec3& p, const Turbulence& t, int generator = 2);
// Fractal sum of vector noise (POV's DTurbulence), used as the turbulence warp displacement.
Vec3 dturbulence(const Vec3& p, const Turbulence& t);

// sin(2*pi*v), POV's `cycloidal` helper.
double cycloidal(double v);
// Triangle wave of period 1 rising 0..1 on [0,0.5) and falling back on [0.5,1).
double triangle_wave(double v);

// POV-Ray's 12-bit lattice hash of an integer cell (each coordinate taken modulo 4096): 0..4095.
int hash3d(int x, int y, int z);
// The i-th value (modulo 32768) of POV's pattern random sequence, uniform in [0,1).
double pattern_random(std::uint32_t i);

// Centre of the i-th wave source used by `waves` and `ripples` (a unit vector).
Vec3 wave_source(int i);
// Relative frequency of the i-th wave source, in [0.01, 1.01].
double wave_frequency(int i);

}  // namespace solidray
