// Parsing of POV-Ray patterns shared by pigment and normal blocks (lang/patterns.cpp).
#pragma once

#include "lang/parser_impl.h"

#include <string_view>
#include <vector>

namespace solidray {

// True when the token can start a colour: a colour keyword, '<', a number, or a float or
// vector identifier.
bool starts_colour(const PToken& t);
// An array whose (first set) elements are floats or vectors: read as colours where a colour fits.
bool array_of_numbers(const ArrayValue& a);
// True for the pattern keywords solidray evaluates.
bool is_supported_pattern(std::string_view keyword);
// True for the pattern keywords, maps and pattern items POV-Ray has that solidray does not
// evaluate yet (image_map, function, material_map, ...).
bool is_unrendered_pattern_item(std::string_view keyword);
// True when the token is a pattern keyword solidray evaluates (`square` is not a lexer keyword, so an
// undeclared identifier of that name counts too).
bool is_pattern_keyword(const PToken& t);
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
// The texture under uv_mapping (texture { uv_mapping ... } or the object's uv_mapping): each
// layer's pigment and normal, or a patterned texture's own pattern, evaluated at the surface's uv.
std::shared_ptr<const TextureValue> uv_mapped(const std::shared_ptr<const TextureValue>& texture);
// pigment_map { [value PIGMENT_BODY] ... } (the '{' follows `keyword`): each entry's pigment is
// appended to the scene's pigment pool; entries sorted by value. With the `average` pattern `kind`
// the values are weights and may be left out (1).
std::vector<PigmentMapEntry> parse_pigment_map(Parser& p, const PToken& keyword, PatternKind kind);
// normal_map { [value NORMAL_BODY] ... }: the same with the scene's normal pool.
std::vector<NormalMapEntry> parse_normal_map(Parser& p, const PToken& keyword, PatternKind kind);
// slope_map { [value, <height, slope>] ... }, sorted by value.
std::vector<SlopeMapEntry> parse_slope_map(Parser& p, const PToken& keyword);
// `checker pigment{A}, pigment{B}` (after the pattern keyword `keyword`): fills pigment_map with
// values 0, 1, ... from the pool; does nothing when no pigment follows.
void parse_pigment_list(Parser& p, const PToken& keyword, PigmentDesc& pigment);
// `checker normal{A}, normal{B}`: fills normal_map the same way. Returns true when a list was read.
bool parse_normal_list(Parser& p, const PToken& keyword, NormalDesc& normal);
// A pattern keyword in a pigment or normal that modifies an earlier one (a texture's, the
// #default's) changes the pattern but, as in POV-Ray, keeps the earlier transforms, warps and
// turbulence: copies those from `old` into the freshly started `pattern`.
void keep_pattern_frame(PatternDesc& pattern, const PatternDesc& old);
// How many entries the list after a pattern keyword may have (checker 2, hexagon 3, ...); 0: none.
int pattern_list_size(PatternKind kind);
// The SDL keyword of a pattern kind ("checker").
std::string_view pattern_name(PatternKind kind);
// texture_map { [value TEXTURE_BODY] ... }: each entry's texture is appended to the scene's
// texture pool; entries sorted by value.
std::vector<TextureMapEntry> parse_texture_map(Parser& p, const PToken& keyword, PatternKind kind);
// `checker texture{A} texture{B}` (after the pattern keyword `keyword`): fills the texture's map
// with values 0, 1, ...; entries not written get the default texture, as in POV-Ray.
void parse_texture_list(Parser& p, const PToken& keyword, TextureValue& texture);
// tiles { texture{A}... tile2 texture{B}... } (the old form of a checker of textures).
void parse_tiles(Parser& p, const PToken& keyword, TextureValue& texture);
// global_settings' noise_generator (unless the pattern names its own) and number_of_waves, given
// to a pattern and to the pigments inside it (pigment_pattern), as POV-Ray applies them.
void apply_global_settings(PatternDesc& pattern, int noise_generator, int number_of_waves);
// material_map { image_spec [image items] texture { } ... }: the texture becomes a pattern of
// texture numbers read from the image, each number picking one texture (POV-Ray's BITMAP_PATTERN).
void parse_material_map(Parser& p, const PToken& keyword, TextureValue& texture);
// color_map { [value colour] ... } (the '{' follows `keyword`), sorted by value.
std::vector<ColorMapEntry> parse_color_map(Parser& p, const PToken& keyword);

}  // namespace solidray
