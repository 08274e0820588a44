// Lookups in scene images (image_map, bump_map, image_pattern) as POV-Ray 3.7's imageutil does
// them: the projection of a pattern-space point onto the image, `once`, repeats and offsets, and
// the interpolations.
#pragma once

#include "lang/pattern.h"

namespace solidray {

// image_map's colour at a pattern-space point; fully transmitting white outside a `once` image.
Color image_map_color(const ImageMapDesc& image, const Vec3& p);
// image_pattern's value in [0,1]: brightness (use_index too, as in POV-Ray), or transparency with
// `use_alpha` (red without an alpha channel); 0 outside a `once` image.
double image_pattern_value(const ImageMapDesc& image, const Vec3& p);
// bump_map: the pattern-space normal `n` tilted by the slopes of the image's brightness (or
// palette indices with `use_index`) scaled by `amount`; unchanged outside a `once` image.
Vec3 bump_map_normal(const ImageMapDesc& image, double amount, const Vec3& p, const Vec3& n);
// True when image_map can give filter or transmit (POV-Ray's HAS_FILTER for bitmaps).
bool image_map_has_filter(const ImageMapDesc& image);

}  // namespace solidray
