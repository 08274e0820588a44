// Patterns, pigments and noise as functions of a point (func/function.h's FnExternal), for the
// language's `function { pattern {...} }`, `function { pigment {...} }` and f_noise3d.
#pragma once

#include <memory>

#include "lang/parser.h"

namespace solidray {

// The renderer's PatternFunctions, to put in ParseOptions::pattern_functions.
std::shared_ptr<const PatternFunctions> render_pattern_functions();

// `options` with render_pattern_functions() set when it has none.
ParseOptions with_pattern_functions(ParseOptions options);

}  // namespace solidray
