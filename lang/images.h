// Image files in scenes (lang/images.cpp): the file spec POV-Ray's Parse_Image reads and the
// image_map / bump_map / image_pattern blocks, decoded at parse time by imagefile/decode.h.
#pragma once

#include "lang/parser_impl.h"

#include <memory>

namespace solidray {

// image_spec = ( file_type string | string ) { "gamma" ( float | "srgb" ) | "premultiplied" float } ;
// Reads and decodes the file (found like an include file, under the same confinement); fails at
// the spec with the file's name when it cannot. `gamma_correct` is POV-Ray's flag: true for
// image_map and material_map (colours), false for height_field, bump_map and image_pattern (data).
std::shared_ptr<const DecodedImage> parse_image_spec(Parser& p, const PToken& keyword, bool gamma_correct);

// The three pattern rows' readers: image_map { ... }, bump_map { ... }, image_pattern { ... }
// after the keyword (lang/patterns.cpp kPatternRows).
void parse_image_map_block(Parser& p, PatternDesc& pattern);
void parse_bump_map_block(Parser& p, PatternDesc& pattern);
void parse_image_pattern_block(Parser& p, PatternDesc& pattern);
// material_map { image_spec { "once" | "map_type" F | "interpolate" F | "repeat" uv | "offset" uv }
// texture ... }: the block opened and read up to its first texture (which is next); the
// description reads texture numbers (ImageUse::material).
std::shared_ptr<ImageMapDesc> parse_material_map_image(Parser& p, const PToken& keyword);

}  // namespace solidray
