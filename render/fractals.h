// POV-Ray 3.7's fractal patterns: mandel, julia and magnet, iterated in the x-y plane of the
// pattern space and coloured by POV-Ray's exterior and interior types.
#pragma once

#include "geometry/math.h"
#include "lang/pattern.h"

namespace solidray {

// The raw value of the fractal pattern `kind` (mandel, julia or magnet) at p, before frequency
// and wave: the exterior colouring of the step where the point escapes, or the interior colouring
// when it does not escape within f.iterations steps.
double fractal_value(PatternKind kind, const FractalDesc& f, const Vec3& p);

}  // namespace solidray
