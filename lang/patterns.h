// Parsing of POV-Ray patterns shared by pigment and normal blocks (lang/patterns.cpp).
#pragma once

#include "lang/parser_impl.h"

#include <string_view>
#include <vector>

namespace solidray {

// True for the pattern keywords solidray evaluates.
bool is_supported_pattern(std::string_view keyword);
// Reads what follows a pattern keyword (gradient's vector, spiral's arms, checker's colours
// into `list` when given) and sets the kind and its default wave type.
void parse_pattern_start(Parser& p, const PToken& keyword, PatternDesc& pattern, std::vector<ColorMapEntry>* list);
// Applies the pattern modifier `k` (already read) to the pattern, reading its arguments: turbulence,
// octaves, omega, lambda, wave types, frequency, phase, warps, transforms, and color_map into `map`.
// Returns false (with `k` consumed) when k is not a pattern modifier.
bool parse_pattern_modifier(Parser& p, const PToken& k, PatternDesc& pattern, std::vector<ColorMapEntry>* map);
// The texture moved by a transform: every layer's pigment and normal pattern follows it, as POV-Ray
// moves a texture with the transforms written after it. Returns `texture` itself when it has no
// pattern (a plain colour does not change).
std::shared_ptr<const TextureValue> transform_texture(const std::shared_ptr<const TextureValue>& texture,
                                                      const Transform& t);
// color_map { [value colour] ... } (the '{' follows `keyword`), sorted by value.
std::vector<ColorMapEntry> parse_color_map(Parser& p, const PToken& keyword);

}  // namespace solidray
