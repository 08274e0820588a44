// The scene language's spline objects (func/spline.h): the `spline { }` block and its calls.
#pragma once

#include "lang/parser_impl.h"

namespace solidray {

// spline { [SPLINE_ID] [kind] { float [","] vector [","] } } (after the keyword `keyword`).
Value parse_spline_block(Parser& p, const PToken& keyword);

// S "(" float [ "," kind ] ")" after the spline identifier `name`: the vector at that parameter,
// of as many components as the spline's points have (2 to 5); a kind evaluates a copy of another kind.
Value call_spline(Parser& p, const PToken& name, const Spline& s);

}  // namespace solidray
