// POV-Ray patterns in pigment and normal blocks: the pattern keyword with its own parameters,
// the pattern modifiers (turbulence, waves, frequency, warps, transforms) and colour maps.
#include "lang/patterns.h"

#include "lang/media_parser.h"

#include "func/function.h"
#include "lang/compiled_object.h"
#include "lang/images.h"

#include <algorithm>
#include <cstdlib>

namespace solidray {

namespace {

// The colour map POV-Ray gives a pattern used without `color_map`.
enum class DefaultMap { gray, bozo, wood, marble, agate, radial, checker, hexagon, brick, four, six, mandel };

std::vector<ColorMapEntry> colour_map_of(DefaultMap map) {
  auto c = [](double v, double r, double g, double b) { return ColorMapEntry{v, Color{Vec3(r, g, b)}}; };
  switch (map) {
    case DefaultMap::gray:
      return {c(0.0, 0, 0, 0), c(1.0, 1, 1, 1)};
    case DefaultMap::bozo:
      return {c(0.4, 1, 1, 1), c(0.4, 0, 1, 0), c(0.6, 0, 1, 0), c(0.6, 0, 0, 1), c(0.8, 0, 0, 1), c(0.8, 1, 0, 0)};
    case DefaultMap::wood:
      return {c(0.6, 0.666, 0.312, 0.2), c(0.6, 0.4, 0.1333, 0.066)};
    case DefaultMap::marble:
      return {c(0.0, 0.9, 0.8, 0.8), c(0.9, 0.9, 0.08, 0.08), c(0.9, 0, 0, 0)};
    case DefaultMap::agate:
      return {c(0.0, 1, 1, 1),       c(0.5, 0.95, 0.75, 0.5), c(0.5, 0.9, 0.7, 0.5),
              c(0.6, 0.9, 0.7, 0.4), c(0.6, 1.0, 0.7, 0.4),   c(1.0, 0.6, 0.3, 0.0)};
    case DefaultMap::radial:
      return {c(0.0, 0, 1, 1), c(0.333, 1, 1, 0), c(0.666, 1, 0, 1), c(1.0, 0, 1, 1)};
    case DefaultMap::checker:
      return {c(0.0, 0, 0, 1), c(1.0, 0, 1, 0)};
    case DefaultMap::hexagon:
      return {c(0.0, 0, 0, 1), c(1.0, 0, 1, 0), c(2.0, 1, 0, 0)};
    case DefaultMap::brick:
      return {c(0.0, 0.5, 0.5, 0.5), c(1.0, 0.6, 0.15, 0.15)};
    case DefaultMap::four:
      return {c(0, 1, 0, 0), c(1, 0, 1, 0), c(2, 0, 0, 1), c(3, 1, 1, 0)};
    case DefaultMap::six:
      return {c(0, 1, 0, 0), c(1, 0, 1, 0), c(2, 0, 0, 1), c(3, 1, 1, 0), c(4, 0, 1, 1), c(5, 1, 0, 1)};
    case DefaultMap::mandel:
      // Measured from povray by tools/fractals/probe_default_map.sh and derive_default_map.py.
      return {c(0.0, 0, 0, 0), c(0.001, 0, 0, 0), c(0.001, 0, 1, 1), c(0.012, 1, 1, 0), c(0.015, 1, 0, 1),
              c(0.1, 0, 1, 1)};
  }
  return {};
}

// gradient = "gradient" vector ;  the direction, normalised (POV-Ray)
void start_gradient(Parser& p, PatternDesc& pat) {
  const PToken at = p.peek();
  const Vec3 v = p.parse_vector();
  if (glm::dot(v, v) == 0.0) p.fail(at.tok, "the direction of 'gradient' is the zero vector");
  pat.gradient = glm::normalize(v);
}

// spiral = ( "spiral1" | "spiral2" ) float ;  the number of arms, truncated
void start_spiral(Parser& p, PatternDesc& pat) { pat.arms = int(p.parse_float()); }

// crackle_item = "form" vector | "metric" float | "offset" float | "solid" ;
bool crackle_item(Parser& p, std::string_view w, PatternDesc& pat) {
  if (w == "form") pat.crackle_form = p.parse_vector();
  else if (w == "metric") pat.crackle_metric = p.parse_float();
  else if (w == "offset") pat.crackle_offset = p.parse_float();
  else if (w == "solid") pat.crackle_solid = true;
  else return false;
  return true;
}

// quilted_item = "control0" float | "control1" float ;
bool quilted_item(Parser& p, std::string_view w, PatternDesc& pat) {
  if (w == "control0") pat.quilt_control0 = p.parse_float();
  else if (w == "control1") pat.quilt_control1 = p.parse_float();
  else return false;
  return true;
}

// facets_item = "size" float | "coords" float | "metric" float ;
bool facets_item(Parser& p, std::string_view w, PatternDesc& pat) {
  if (w == "size") pat.facets_size = p.parse_float();
  else if (w == "coords") pat.facets_coords = p.parse_float();
  else if (w == "metric") pat.facets_metric = p.parse_float();
  else return false;
  return true;
}

// function = "function" "{" body "}" ;  a function of x, y, z (lang/function_compiler.cpp)
void start_function(Parser& p, PatternDesc& pat) {
  const PToken at = p.peek();
  const Value v = p.parse_function(at);
  const FunctionDef& def = **std::get_if<std::shared_ptr<const FunctionDef>>(&v.data);
  if (!def.compiled) p.fail_unsupported(at.tok, Unsupported{"function", def.loc, def.not_computed + " function in a pattern"});
  if (def.compiled->vector_body || def.compiled->param_count() != 3)
    p.fail(at.tok, "a function pattern needs a float function of x, y, z");
  pat.function = def.compiled;
}

// density_file df3 "name": the file is found like an include file (lang/media.cpp reads it).
void start_density_file(Parser& p, PatternDesc& pat) {
  const PToken k = p.next();
  if (!is_text(k, "df3")) p.fail(k.tok, "expected 'df3' after 'density_file', found " + p.describe(k.tok));
  const PToken at = p.peek();
  pat.density_file = read_density_file(p, p.parse_string(), at.tok);
}

bool density_file_item(Parser& p, std::string_view w, PatternDesc& pat) {
  if (w != "interpolate") return false;
  pat.density_interpolate = int(p.parse_float());
  return true;
}

// pigment_pattern = "pigment_pattern" "{" pigment_body "}" ;  its greyscale is the value
void start_pigment_pattern(Parser& p, PatternDesc& pat) {
  PToken keyword;
  keyword.tok = p.peek().tok;
  keyword.tok.text = "pigment_pattern";
  const std::shared_ptr<const PigmentValue> v = p.parse_pigment(keyword);
  if (v->unsupported) p.fail_unsupported(keyword.tok, *v->unsupported);
  pat.pigment = std::make_shared<const PigmentPatternDesc>(PigmentPatternDesc{v->pigment, p.pigment_pool()});
}

// mandel = "mandel" float ;  the number of iterations
void start_mandel(Parser& p, PatternDesc& pat) { pat.fractal.iterations = int(p.parse_float()); }

// The complex constant of a julia form: uv [","].
void parse_julia_constant(Parser& p, FractalDesc& f) {
  const Vec3 c = p.parse_vector();
  f.julia_form = true;
  f.c_re = c.x;
  f.c_im = c.y;
  p.accept_symbol(",");
}

// julia = "julia" uv [","] float ;  the complex constant, then the number of iterations
void start_julia(Parser& p, PatternDesc& pat) {
  parse_julia_constant(p, pat.fractal);
  pat.fractal.iterations = int(p.parse_float());
}

// tiling N: POV-Ray 3.7 has tilings 1 to 27; solidray evaluates 1 (squares), 2 (hexagons),
// 3 (triangles), 4 (lozenges) and 5 (rhombi, three kinds) so far (render/tiling.cpp).
constexpr int kTilingCount = 27;
constexpr int kTilingsSupported = 5;

// tiling = "tiling" float ;  POV-Ray 3.7 truncates the number and fails on one outside 1..27
// (its parser says only "Cannot parse input"); solidray evaluates the first kTilingsSupported.
void start_tiling(Parser& p, PatternDesc& pat) {
  const PToken at = p.peek();
  const int n = int(p.parse_float());
  if (n < 1 || n > kTilingCount)
    p.fail(at.tok, "the tiling number must be 1 to " + std::to_string(kTilingCount) + ", found " + std::to_string(n));
  if (n > kTilingsSupported)
    p.fail_unsupported(at.tok, Unsupported{"tiling " + std::to_string(n), at.tok.loc, "pattern"});
  pat.tiling = n;
}

// magnet = "magnet" float ( "mandel" | "julia" uv [","] ) float ;  type 1 or 2, then iterations
void start_magnet(Parser& p, PatternDesc& pat) {
  const PToken at = p.peek();
  const int type = int(p.parse_float());
  const PToken form = p.next();
  const bool julia = is_text(form, "julia");
  if (!julia && !is_text(form, "mandel"))
    p.fail(form.tok, "expected 'mandel' or 'julia' after 'magnet " + std::to_string(type) + "', found " + p.describe(form.tok));
  if (type != 1 && type != 2)
    p.fail(at.tok, std::string("the magnet-") + (julia ? "julia" : "mandel") + " type must be 1 or 2, found " + std::to_string(type));
  pat.fractal.magnet_type = type;
  pat.fractal.exponent = 0;
  if (julia) parse_julia_constant(p, pat.fractal);
  pat.fractal.iterations = int(p.parse_float());
}

// fractal_item = "exponent" float | "exterior" float [","] float | "interior" float [","] float ;
// (exponent for mandel and julia only; POV-Ray keeps 2 for an exponent outside 2..33, with a warning)
bool fractal_item(Parser& p, std::string_view w, PatternDesc& pat) {
  FractalDesc& f = pat.fractal;
  const PToken at = p.peek();
  if (w == "exponent") {
    const int e = int(p.parse_float());
    if (pat.kind == PatternKind::magnet) p.fail(at.tok, "'exponent' can be used only with mandel or julia, not magnet");
    if (e < 2 || e > 33) {
      p.warn(at.tok, "invalid " + std::string(pattern_name(pat.kind)) +
                         " pattern exponent " + std::to_string(e) + ": POV-Ray supports 2 to 33 and uses 2");
      f.exponent = 2;
    } else {
      f.exponent = e;
    }
    return true;
  }
  const bool exterior = w == "exterior";
  if (!exterior && w != "interior") return false;
  const int type = int(p.parse_float());
  const int top = exterior ? 8 : 6;
  if (type < 0 || type > top)
    p.fail(at.tok, "the fractal " + std::string(w) + " type must be 0 to " + std::to_string(top) + ", found " + std::to_string(type));
  p.accept_symbol(",");
  const PToken factor_at = p.peek();
  const double factor = p.parse_float();
  // Types 7 and 8 take the iteration count modulo the factor (POV-Ray divides by zero below 1).
  if (exterior && (type == 7 || type == 8) && static_cast<unsigned>(factor + (type == 8 ? 1 : 0)) == 0)
    p.fail(factor_at.tok, "exterior type " + std::to_string(type) + " needs a factor of at least 1");
  if (exterior && type == 8 && factor == 0.0)
    p.fail(factor_at.tok, "exterior type 8 needs a factor other than 0");
  (exterior ? f.exterior_type : f.interior_type) = type;
  (exterior ? f.exterior_factor : f.interior_factor) = factor;
  return true;
}

// slope_range = [ "," ] [ float [ "," ] [ float ] ] ;  POV-Ray's (low, high) as (low, high - low),
// both 0 when high equals low (with its warning)
void slope_range(Parser& p, double& low, double& range, const char* what) {
  p.accept_symbol(",");
  low = p.starts_value(p.peek()) ? p.parse_float() : 0.0;
  p.accept_symbol(",");
  const PToken at = p.peek();
  const double high = p.starts_value(at) ? p.parse_float() : 0.0;
  if (high != 0.0 && high == low) {
    p.warn(at.tok, std::string("zero ") + what + " range, ignored (as POV-Ray does)");
    low = range = 0.0;
  } else {
    range = high - low;
  }
}

// slope = "slope" ( vector | "{" [ "point_at" ] vector slope_range [ "altitude" vector slope_range ] "}" ) ;
// (POV-Ray 3.7: the slope of the surface normal against the direction, 0 facing away to 1 facing
// along it, mixed with the altitude along the second direction by the two vectors' lengths)
void start_slope(Parser& p, PatternDesc& pat) {
  SlopeDesc& s = pat.slope;
  const PToken open = p.peek();
  if (!is_text(open, "{")) {
    s.direction = p.parse_vector();
  } else {
    p.next();
    s.point_at = p.accept_keyword("point_at");
    s.direction = p.parse_vector();
    slope_range(p, s.low, s.range, "slope");
    const PToken alt = p.peek();
    if (is_text(alt, "altitude")) {
      p.next();
      if (s.point_at) p.fail(alt.tok, "'altitude' cannot be used with 'point_at' in the slope pattern");
      s.altitude = p.parse_vector();
      slope_range(p, s.altitude_low, s.altitude_range, "gradient");
    }
    p.expect_symbol("}", "to close 'slope'");
  }
  if (s.point_at) return;  // weights 1 and 0
  const double slope_len = glm::length(s.direction), altitude_len = glm::length(s.altitude);
  if (slope_len + altitude_len == 0.0) p.fail(open.tok, "zero length for both slope and altitude directions");
  if (slope_len != 0.0) s.direction /= slope_len;
  if (altitude_len != 0.0) s.altitude /= altitude_len;
  s.slope_weight = slope_len / (slope_len + altitude_len);
  s.altitude_weight = 1.0 - s.slope_weight;
}

// True when an object or an object identifier has a part solidray cannot render.
bool has_unsupported(const ObjectNode& n, Unsupported& found) {
  if (n.unsupported) return found = *n.unsupported, true;
  for (const auto* list : {&n.children, &n.clipped_by, &n.bounded_by})
    for (const ObjectPtr& c : *list)
      if (has_unsupported(*c, found)) return true;
  return false;
}

// object_pattern = "object" "{" ( object | IDENT ) [ list ] "}" ;  1 inside the object, 0 outside.
// The list (two colours, pigments, normals or textures) and the closing brace are read by the
// list readers below (close_object_pattern).
void start_object(Parser& p, PatternDesc& pat) {
  const PToken open = p.next();
  if (!is_text(open, "{")) p.fail(open.tok, "expected '{' after 'object' in a pattern, found " + p.describe(open.tok));
  const PToken k = p.next();
  ObjectPtr object;
  if (k.sym && std::holds_alternative<ObjectPtr>(k.sym->data)) object = std::get<ObjectPtr>(k.sym->data);
  else if (k.tok.kind == TokenKind::keyword && p.is_object_keyword(k.tok.text)) object = p.parse_object(k);
  else p.fail(k.tok, "expected an object or an object identifier in the object pattern, found " + p.describe(k.tok));
  if (Unsupported u; has_unsupported(*object, u)) p.fail_unsupported(k.tok, u);
  pat.object = compile_object(*object);
}

// One pattern: its keyword, POV-Ray's defaults for it, and the syntax of its own parameters.
struct PatternRow {
  PatternKind kind;
  std::string_view name;  // the SDL keyword
  int list_size;          // colours (or pigments, normals, textures) a list after the keyword holds
  WaveType wave;          // default wave type
  double frequency;       // default frequency (0: the values index a list and are not wrapped)
  DefaultMap map;         // default colour map
  void (*start)(Parser& p, PatternDesc& pat);  // what follows the keyword, or null
  bool (*item)(Parser& p, std::string_view w, PatternDesc& pat);  // its own modifiers, or null
};

using PK = PatternKind;
using WT = WaveType;
using DM = DefaultMap;

// Every pattern kind, in PatternKind's order (checked below).
constexpr PatternRow kPatternRows[] = {
    {PK::solid, "solid", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::agate, "agate", 0, WT::ramp, 1.0, DM::agate, nullptr, nullptr},
    {PK::bozo, "bozo", 0, WT::ramp, 1.0, DM::bozo, nullptr, nullptr},
    {PK::brick, "brick", 2, WT::ramp, 0.0, DM::brick, nullptr, nullptr},
    {PK::bumps, "bumps", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::cells, "cells", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::checker, "checker", 2, WT::ramp, 0.0, DM::checker, nullptr, nullptr},
    {PK::crackle, "crackle", 0, WT::ramp, 1.0, DM::gray, nullptr, crackle_item},
    {PK::dents, "dents", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::gradient, "gradient", 0, WT::ramp, 1.0, DM::gray, start_gradient, nullptr},
    {PK::granite, "granite", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::hexagon, "hexagon", 3, WT::ramp, 0.0, DM::hexagon, nullptr, nullptr},
    {PK::leopard, "leopard", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::marble, "marble", 0, WT::triangle, 1.0, DM::marble, nullptr, nullptr},
    {PK::onion, "onion", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::radial, "radial", 0, WT::ramp, 1.0, DM::radial, nullptr, nullptr},
    {PK::ripples, "ripples", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::spiral1, "spiral1", 0, WT::triangle, 1.0, DM::gray, start_spiral, nullptr},
    {PK::spiral2, "spiral2", 0, WT::triangle, 1.0, DM::gray, start_spiral, nullptr},
    {PK::spotted, "spotted", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::waves, "waves", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::wood, "wood", 0, WT::triangle, 1.0, DM::wood, nullptr, nullptr},
    {PK::wrinkles, "wrinkles", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::planar, "planar", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::spherical, "spherical", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::cylindrical, "cylindrical", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::boxed, "boxed", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::quilted, "quilted", 0, WT::ramp, 0.0, DM::gray, nullptr, quilted_item},
    {PK::average, "average", 0, WT::ramp, 1.0, DM::gray, nullptr, nullptr},
    {PK::facets, "facets", 0, WT::ramp, 1.0, DM::gray, nullptr, facets_item},
    {PK::square, "square", 4, WT::ramp, 0.0, DM::four, nullptr, nullptr},
    {PK::triangular, "triangular", 6, WT::ramp, 0.0, DM::six, nullptr, nullptr},
    {PK::cubic, "cubic", 6, WT::ramp, 0.0, DM::six, nullptr, nullptr},
    {PK::function, "function", 0, WT::ramp, 1.0, DM::gray, start_function, nullptr},
    {PK::image_map, "image_map", 0, WT::ramp, 1.0, DM::gray, parse_image_map_block, nullptr},
    {PK::bump_map, "bump_map", 0, WT::ramp, 1.0, DM::gray, parse_bump_map_block, nullptr},
    {PK::image_pattern, "image_pattern", 0, WT::ramp, 1.0, DM::gray, parse_image_pattern_block, nullptr},
    {PK::density_file, "density_file", 0, WT::ramp, 1.0, DM::gray, start_density_file, density_file_item},
    {PK::pigment_pattern, "pigment_pattern", 0, WT::ramp, 1.0, DM::gray, start_pigment_pattern, nullptr},
    {PK::mandel, "mandel", 0, WT::ramp, 1.0, DM::mandel, start_mandel, fractal_item},
    {PK::julia, "julia", 0, WT::ramp, 1.0, DM::gray, start_julia, fractal_item},
    {PK::magnet, "magnet", 0, WT::ramp, 1.0, DM::gray, start_magnet, fractal_item},
    {PK::slope, "slope", 0, WT::ramp, 1.0, DM::gray, start_slope, nullptr},
    {PK::object, "object", 2, WT::ramp, 0.0, DM::gray, start_object, nullptr},
    {PK::tiling, "tiling", 0, WT::ramp, 1.0, DM::gray, start_tiling, nullptr},
};
static_assert(std::size(kPatternRows) == kPatternKindCount, "one row per PatternKind");
constexpr bool rows_in_kind_order() {
  for (size_t i = 0; i < std::size(kPatternRows); i++)
    if (kPatternRows[i].kind != static_cast<PatternKind>(i)) return false;
  return true;
}
static_assert(rows_in_kind_order(), "kPatternRows must follow PatternKind's order");

const PatternRow& row_of(PatternKind kind) { return kPatternRows[static_cast<size_t>(kind)]; }

// The pattern a keyword names (solid for none).
PatternKind kind_named(std::string_view w) {
  for (size_t i = 1; i < std::size(kPatternRows); i++)
    if (kPatternRows[i].name == w) return kPatternRows[i].kind;
  return PatternKind::solid;
}

// How many entries a colour (or pigment/normal) list after the pattern keyword may have; 0: none.
int list_size(PatternKind kind) { return row_of(kind).list_size; }

// Pattern keywords, maps and pattern items POV-Ray has that solidray recognises but does not
// evaluate yet: a pigment or normal using one is unsupported.
constexpr std::string_view kUnrenderedPatternItems[] = {
    "aoi", "pavement",
    "color_map", "colour_map", "pigment_map", "normal_map",
    "slope_map", "texture_map", "tiles", "fractal"};

Color colour_of(const VecValue& v) { return Color{{v.c[0], v.c[1], v.c[2]}, v.c[3], v.c[4]}; }

// The POV wave keyword's type, or false.
bool wave_type(std::string_view w, WaveType& type) {
  if (w == "ramp_wave") type = WaveType::ramp;
  else if (w == "triangle_wave") type = WaveType::triangle;
  else if (w == "sine_wave") type = WaveType::sine;
  else if (w == "scallop_wave") type = WaveType::scallop;
  else if (w == "cubic_wave") type = WaveType::cubic;
  else if (w == "poly_wave") type = WaveType::poly;
  else return false;
  return true;
}

// turbulence/octaves/omega/lambda inside a warp block or a pattern.
bool turbulence_item(Parser& p, std::string_view w, Turbulence& t) {
  if (w == "turbulence") t.amount = p.parse_vector();
  else if (w == "octaves") t.octaves = std::clamp(int(p.parse_float()), 1, 10);
  else if (w == "omega") t.omega = p.parse_float();
  else if (w == "lambda") t.lambda = p.parse_float();
  else return false;
  return true;
}


// warp = "warp" "{" ( "turbulence" vector { turb_item } | "repeat" vector [ "offset" vector ] [ "flip" vector ]
//        | "black_hole" vector "," float { hole_item } | ( "cylindrical" | "spherical" | "toroidal" )
//        { map_item } | "planar" [ vector "," float ] | "cubic" ) "}" ;
void parse_warp(Parser& p, const PToken& keyword, PatternDesc& pat) {
  p.expect_open(keyword);
  WarpDesc warp;
  bool mapping = false;  // a mapping warp: orientation/dist_exp/major_radius follow
  for (;;) {
    PToken k = p.next();
    const std::string_view w = k.tok.text;
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (warp.kind == WarpKind::black_hole) {
      // Inside a black hole, repeat and turbulence shape the hole, not a warp of their own.
      if (w == "strength") { warp.hole_strength = p.parse_float(); continue; }
      if (w == "falloff") { warp.hole_falloff = p.parse_float(); continue; }
      if (w == "inverse") { warp.hole_inverse = true; continue; }
      if (w == "repeat") { warp.hole_repeat = p.parse_vector(); fix_black_hole(warp); continue; }
      if (w == "turbulence") { warp.hole_uncertainty = p.parse_vector(); fix_black_hole(warp); continue; }
    }
    if (mapping) {
      if (w == "orientation") {
        const Vec3 v = p.parse_vector();
        if (glm::dot(v, v) > 0.0) warp.map_orientation = glm::normalize(v);
        continue;
      }
      if (w == "dist_exp") { warp.map_dist_exp = p.parse_float(); continue; }
      if (w == "major_radius") { warp.map_major_radius = p.parse_float(); continue; }
    }
    if (w == "black_hole") {
      warp.kind = WarpKind::black_hole;
      warp.hole_center = p.parse_vector();
      p.accept_symbol(",");
      warp.hole_radius = p.parse_float();
      continue;
    }
    if (w == "cylindrical" || w == "spherical" || w == "toroidal") {
      warp.kind = w == "cylindrical" ? WarpKind::cylindrical : w == "spherical" ? WarpKind::spherical : WarpKind::toroidal;
      mapping = true;
      continue;
    }
    if (w == "planar") {
      warp.kind = WarpKind::planar;
      const PToken next = p.peek();
      if (!is_text(next, "}") && !(next.tok.kind == TokenKind::keyword && next.tok.text != "x" &&
                                   next.tok.text != "y" && next.tok.text != "z")) {
        const Vec3 v = p.parse_vector();
        if (glm::dot(v, v) > 0.0) warp.map_orientation = glm::normalize(v);
        p.accept_symbol(",");
        warp.map_offset = p.parse_float();
      }
      continue;
    }
    if (w == "cubic") { warp.kind = WarpKind::cubic; continue; }
    if (turbulence_item(p, w, warp.turbulence)) {
      warp.kind = WarpKind::turbulence;
      continue;
    }
    if (w == "repeat") {
      warp.kind = WarpKind::repeat;
      const Vec3 v = p.parse_vector();
      for (int axis = 0; axis < 3; axis++)
        if (v[axis] != 0.0) warp.repeat_axis = axis, warp.repeat_width = v[axis];
      continue;
    }
    if (w == "offset") { warp.repeat_offset = p.parse_vector(); continue; }
    if (w == "flip") {
      const Vec3 v = p.parse_vector();
      for (int axis = 0; axis < 3; axis++) warp.repeat_flip[axis] = v[axis] != 0.0 ? -1.0 : 1.0;
      continue;
    }
    p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in 'warp'");
  }
  if (warp.kind == WarpKind::black_hole) fix_black_hole(warp);
  add_warp(pat, warp);
}

}  // namespace

bool starts_colour(const PToken& t) {
  const std::string_view w = t.tok.text;
  if (t.tok.kind == TokenKind::keyword)
    return w == "color" || w == "colour" || w == "rgb" || w == "rgbf" || w == "rgbt" || w == "rgbft" ||
           w == "srgb" || w == "srgbf" || w == "srgbt" || w == "srgbft" || w == "red" || w == "green" ||
           w == "blue" || w == "filter" || w == "transmit";
  if (t.tok.kind == TokenKind::symbol) return w == "<";
  if (t.tok.kind == TokenKind::number) return true;
  if (!t.sym) return false;
  if (auto* a = std::get_if<std::shared_ptr<ArrayValue>>(&t.sym->data)) return array_of_numbers(**a);
  return std::holds_alternative<VecValue>(t.sym->data) || std::holds_alternative<double>(t.sym->data);
}

bool array_of_numbers(const ArrayValue& a) {
  for (const auto& e : a.elems)
    if (e) return std::holds_alternative<double>(e->data) || std::holds_alternative<VecValue>(e->data);
  return false;
}

bool is_supported_pattern(std::string_view w) { return kind_named(w) != PatternKind::solid; }

bool is_unrendered_pattern_item(std::string_view w) {
  return std::find(std::begin(kUnrenderedPatternItems), std::end(kUnrenderedPatternItems), w) !=
         std::end(kUnrenderedPatternItems);
}

std::vector<ColorMapEntry> default_color_map(PatternKind kind) { return colour_map_of(row_of(kind).map); }

std::vector<ColorMapEntry> color_list_map(PatternKind kind, const std::vector<Color>& colors) {
  std::vector<ColorMapEntry> map = default_color_map(kind);
  for (size_t i = 0; i < colors.size() && i < map.size(); i++) map[i].color = colors[i];
  return map;
}

WaveType default_wave(PatternKind kind) { return row_of(kind).wave; }
double default_frequency(PatternKind kind) { return row_of(kind).frequency; }

PatternDesc make_pattern(PatternKind kind) {
  PatternDesc p;
  p.kind = kind;
  p.wave = default_wave(kind);
  p.frequency = default_frequency(kind);
  // agate always carries a turbulence record (zero amount) for its octaves/omega/lambda.
  p.has_turbulence = kind == PatternKind::agate;
  return p;
}

bool is_pattern_keyword(const PToken& t) {
  if (t.tok.kind == TokenKind::identifier) return !t.sym && t.tok.text == "square";
  return t.tok.kind == TokenKind::keyword && is_supported_pattern(t.tok.text);
}

void parse_pattern_start(Parser& p, const PToken& keyword, PatternDesc& pat, std::vector<ColorMapEntry>* list) {
  const std::string_view w = keyword.tok.text;
  pat = make_pattern(kind_named(w));
  if (const auto start = row_of(pat.kind).start) start(p, pat);
  // checker / hexagon / brick / square / triangular / cubic take an optional list of colours.
  const int count = list_size(pat.kind);
  if (!list || count == 0) return;
  std::vector<Color> colours;
  for (int i = 0; i < count; i++) {
    // The comma between the colours is optional.
    if (i > 0 && !p.accept_symbol(",") && !starts_colour(p.peek())) break;
    const PToken t = p.peek();
    if (!starts_colour(t)) {
      if (is_text(t, "pigment") || is_text(t, "normal") || is_text(t, "texture")) {
        if (i == 0) break;  // a pigment list: the caller reads it
        p.fail(t.tok, "a list after '" + std::string(w) + "' mixes colours and " + std::string(t.tok.text) + "s");
      }
      if (i == 0) break;
    }
    colours.push_back(colour_of(p.parse_color()));
  }
  if (!colours.empty()) *list = color_list_map(pat.kind, colours);
}

int pattern_list_size(PatternKind kind) { return list_size(kind); }

void keep_pattern_frame(PatternDesc& pattern, const PatternDesc& old) {
  pattern.transform = old.transform;
  pattern.warps = old.warps;
  if (old.has_turbulence) {
    pattern.has_turbulence = true;
    pattern.turbulence = old.turbulence;
  }
}

bool parse_pattern_modifier(Parser& p, const PToken& k, PatternDesc& pat, std::vector<ColorMapEntry>* map) {
  const std::string_view w = k.tok.text;
  if (k.tok.kind != TokenKind::keyword) {
    // transforms are keywords too; anything else is not a modifier
    return false;
  }
  if (turbulence_item(p, w, pat.turbulence)) {
    pat.has_turbulence = true;
    return true;
  }
  WaveType type;
  if (wave_type(w, type)) {
    pat.wave = type;
    if (type == WaveType::poly) {
      const PToken next = p.peek();
      if (next.tok.kind == TokenKind::number || next.sym || is_text(next, "(") || is_text(next, "-"))
        pat.exponent = p.parse_float();
    }
    return true;
  }
  if (w == "frequency") { pat.frequency = p.parse_float(); return true; }
  if (w == "phase") { pat.phase = p.parse_float(); return true; }
  if (w == "noise_generator") {
    pat.noise_generator = std::clamp(int(p.parse_float()), 1, 3);
    pat.noise_generator_set = true;
    return true;
  }
  if (w == "agate_turb") { pat.agate_turb = p.parse_float(); return true; }
  if (w == "brick_size") { pat.brick_size = p.parse_vector(); return true; }
  if (w == "mortar") { pat.mortar = p.parse_float(); return true; }
  if (const auto item = row_of(pat.kind).item; item && item(p, w, pat)) return true;
  if (w == "warp") {
    parse_warp(p, k, pat);
    return true;
  }
  if (map && (w == "color_map" || w == "colour_map")) {
    *map = parse_color_map(p, k);
    return true;
  }
  p.unget(k);
  Transform t;
  if (p.parse_transform_item(&t)) {
    add_transform(pat, t);
    return true;
  }
  p.next();
  return false;
}

std::shared_ptr<const TextureValue> transform_texture(const std::shared_ptr<const TextureValue>& texture,
                                                      const Transform& t) {
  if (!texture || is_identity(t)) return texture;
  if (texture->patterned()) {
    // Only the texture's own pattern moves: its entries are evaluated in its pattern space.
    if (texture->pattern.uv_mapping) return texture;  // uv space does not move
    auto moved = std::make_shared<TextureValue>(*texture);
    add_transform(moved->pattern, t);
    return moved;
  }
  const bool patterned = std::any_of(texture->layers.begin(), texture->layers.end(), [](const Texture& l) {
    return (l.pigment.pattern.kind != PatternKind::solid && !l.pigment.pattern.uv_mapping) ||
           (l.normal && !l.normal->pattern.uv_mapping);
  });
  if (!patterned || is_identity(t)) return texture;
  // Only the top patterns move: pigment_map / normal_map entries are evaluated in their parent's
  // pattern space (render/pattern.cpp), so they follow the outer transform already, as in POV.
  auto moved = std::make_shared<TextureValue>(*texture);
  for (Texture& layer : moved->layers) {
    if (layer.pigment.pattern.kind != PatternKind::solid && !layer.pigment.pattern.uv_mapping)
      add_transform(layer.pigment.pattern, t);
    if (layer.normal && !layer.normal->pattern.uv_mapping) {
      auto normal = std::make_shared<NormalDesc>(*layer.normal);
      add_transform(normal->pattern, t);
      layer.normal = normal;
    }
  }
  return moved;
}

std::shared_ptr<const TextureValue> uv_mapped(const std::shared_ptr<const TextureValue>& texture) {
  if (!texture) return texture;
  auto mapped = std::make_shared<TextureValue>(*texture);  // a new texture: its own Material
  if (mapped->patterned()) {
    mapped->pattern.uv_mapping = true;
    return mapped;
  }
  for (Texture& layer : mapped->layers) {
    layer.pigment.pattern.uv_mapping = true;
    if (layer.normal) {
      auto normal = std::make_shared<NormalDesc>(*layer.normal);
      normal->pattern.uv_mapping = true;
      layer.normal = normal;
    }
  }
  return mapped;
}

std::vector<ColorMapEntry> parse_color_map(Parser& p, const PToken& keyword) {
  p.expect_open(keyword);
  std::vector<ColorMapEntry> map;
  for (;;) {
    PToken k = p.next();
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (!is_text(k, "[")) {
      // color_map { IDENT } names a declared map.
      if (k.sym) {
        if (auto* m = std::get_if<std::shared_ptr<const ColorMapValue>>(&k.sym->data)) {
          map = (*m)->entries;
          continue;
        }
        if (auto* u = std::get_if<Unsupported>(&k.sym->data)) { p.unsupported(k.tok, *u); continue; }
        p.fail(k.tok, "'" + std::string(k.tok.text) + "' is a " + type_name(*k.sym) + ", not a colour map");
      }
      p.fail(k.tok, "expected '[' to start a colour map entry, found " + p.describe(k.tok));
    }
    // [ value [,] colour ]  or the old  [ value1, value2 colour1 colour2 ]
    const double v1 = p.parse_float();
    p.accept_symbol(",");
    const PToken second = p.peek();
    if (second.tok.kind == TokenKind::number || (second.sym && std::holds_alternative<double>(second.sym->data))) {
      const double v2 = p.parse_float();
      const Color c1 = colour_of(p.parse_color());
      p.accept_symbol(",");
      const Color c2 = colour_of(p.parse_color());
      map.push_back({v1, c1});
      map.push_back({v2, c2});
    } else {
      map.push_back({v1, colour_of(p.parse_color())});
    }
    p.expect_symbol("]", "to close the colour map entry");
  }
  if (map.size() > 256) p.fail(keyword.tok, "a colour map has at most 256 entries");
  // Kept in the written order, unsorted, as POV-Ray keeps it (woods.inc's T_Wood32 has an entry
  // out of order, and POV's search takes the first entry above the value).
  return map;
}

namespace {

// Reads `[` value [,] then the body with `read(bracket)`, which consumes up to and including ']'.
// A map entry's value. POV-Ray's Parse_Float reads no comparison at the top level, so in
// `[0 <0, 1>]` (a slope map) the '<' starts the vector: a plain number before '<' is the value.
double entry_value(Parser& p) {
  const PToken first = p.peek();
  if (first.tok.kind == TokenKind::number) {
    PToken number = p.next();
    if (is_text(p.peek(), "<")) return std::strtod(std::string(number.tok.text).c_str(), nullptr);
    p.unget(number);
  }
  return p.parse_float();
}

// With `average` the entry value is a weight that may be left out (POV's Allow_Float(1.0)).
template <class Entry, class Read>
std::vector<Entry> parse_blend_map(Parser& p, const PToken& keyword, const char* what, Read read,
                                   PatternKind kind = PatternKind::solid) {
  p.expect_open(keyword);
  std::vector<Entry> map;
  for (;;) {
    PToken k = p.next();
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (!is_text(k, "["))
      p.fail(k.tok, std::string("expected '[' to start a ") + what + " entry, found " + p.describe(k.tok));
    Entry e;
    const PToken& first = p.peek();
    const bool has_value = kind != PatternKind::average || first.tok.kind == TokenKind::number ||
                           is_text(first, "-") || is_text(first, "+") || is_text(first, "(") ||
                           (first.sym && std::holds_alternative<double>(first.sym->data));
    e.value = has_value ? entry_value(p) : 1.0;
    p.accept_symbol(",");
    read(k, e);
    map.push_back(e);
  }
  if (map.size() > 256) p.fail(keyword.tok, std::string("a ") + what + " has at most 256 entries");
  return map;
}

// A pigment read by the pigment rule, added to the pool; an unsupported feature in it is reported.
int pool_pigment(Parser& p, const PToken& opener) {
  auto pg = p.parse_pigment(opener);
  if (pg->unsupported) p.unsupported(opener.tok, *pg->unsupported);
  return p.add_pool_pigment(pg->pigment);
}

// A normal read by the normal rule, added to the pool (no pattern: a flat normal).
int pool_normal(Parser& p, const PToken& opener) {
  // Like POV-Ray, an entry starts as a copy of the #default normal.
  const std::vector<Texture>& defaults = p.default_texture()->layers;
  NormalValue n = p.parse_normal(opener, defaults.empty() ? nullptr : defaults.front().normal.get());
  if (n.unsupported) p.unsupported(opener.tok, *n.unsupported);
  NormalDesc d = n.normal;
  if (!n.has_normal) d = NormalDesc{}, d.amount = 0.0;
  return p.add_pool_normal(d);
}

}  // namespace

namespace {

// A texture read by the texture rule, added to the pool; an unsupported feature in it is reported.
int pool_texture(Parser& p, const std::shared_ptr<const TextureValue>& tex, const PToken& opener) {
  if (tex->unsupported) p.unsupported(opener.tok, *tex->unsupported);
  const int index = p.add_pool_texture(material_of(*tex));
  // The entry nests inside the map being read: with it, the nesting must stay within the limit.
  constexpr int kMostPatterned = kMaxTextureNesting - 1;
  if (p.pool_texture_nesting(index) + 1 > kMostPatterned)
    p.fail(opener.tok, "patterned textures (texture_map, texture lists) nested more than " +
                           std::to_string(kMostPatterned) + " deep; solidray shades at most " +
                           std::to_string(kMostPatterned) + " levels");
  return index;
}

}  // namespace

std::vector<TextureMapEntry> parse_texture_map(Parser& p, const PToken& keyword, PatternKind kind) {
  return parse_blend_map<TextureMapEntry>(p, keyword, "texture map", [&](const PToken& bracket, TextureMapEntry& e) {
    e.texture = pool_texture(p, p.parse_texture(bracket), bracket);
  }, kind);
}

namespace {

// The object pattern's list sits inside its braces: after the list, its closing brace.
void close_object_pattern(Parser& p, const PatternDesc& pat) {
  if (pat.kind == PatternKind::object) p.expect_symbol("}", "to close the object pattern");
}

void read_texture_list(Parser& p, const PToken& keyword, TextureValue& tex);
void read_pigment_list(Parser& p, const PToken& keyword, PigmentDesc& pig);
bool read_normal_list(Parser& p, const PToken& keyword, NormalDesc& normal);

}  // namespace

void parse_texture_list(Parser& p, const PToken& keyword, TextureValue& tex) {
  read_texture_list(p, keyword, tex);
  close_object_pattern(p, tex.pattern);
}

void parse_pigment_list(Parser& p, const PToken& keyword, PigmentDesc& pig) {
  read_pigment_list(p, keyword, pig);
  close_object_pattern(p, pig.pattern);
}

bool parse_normal_list(Parser& p, const PToken& keyword, NormalDesc& normal) {
  const bool read = read_normal_list(p, keyword, normal);
  close_object_pattern(p, normal.pattern);
  return read;
}

namespace {

void read_texture_list(Parser& p, const PToken& keyword, TextureValue& tex) {
  const int count = list_size(tex.pattern.kind);
  if (count == 0) return;
  for (int i = 0; i < count; i++) {
    if (i > 0) p.accept_symbol(",");
    if (!is_text(p.peek(), "texture")) {
      // Missing entries are the default texture.
      tex.texture_map.push_back({double(i), pool_texture(p, p.default_texture(), keyword)});
      continue;
    }
    const PToken k = p.next();
    tex.texture_map.push_back({double(i), pool_texture(p, p.parse_texture(k), k)});
  }
}

}  // namespace

void parse_tiles(Parser& p, const PToken& keyword, TextureValue& tex) {
  p.expect_open(keyword);
  tex.pattern = make_pattern(PatternKind::checker);
  // The first tile is checker entry 1 and tile2 entry 0 (POV-Ray keeps the old tiles order).
  std::shared_ptr<const TextureValue> tiles[2];
  int tile = 1;
  for (;;) {
    const PToken k = p.next();
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (is_text(k, "tile2") && tile == 1) {
      tile = 0;
      continue;
    }
    if (!is_text(k, "texture"))
      p.fail(k.tok, "expected 'texture' or 'tile2' in 'tiles', found " + p.describe(k.tok));
    auto t = p.parse_texture(k);
    if (t->patterned()) p.fail(k.tok, "cannot layer a patterned texture in 'tiles'");
    if (tiles[tile]) {
      // Further textures of a tile are layered on top, as on an object.
      auto layered = std::make_shared<TextureValue>(*t);
      for (const Texture& layer : tiles[tile]->layers) layered->layers.push_back(layer);
      t = layered;
    }
    tiles[tile] = t;
  }
  if (!tiles[1]) p.fail(keyword.tok, "the first texture is missing from 'tiles'");
  for (int i = 0; i < 2; i++)
    tex.texture_map.push_back({double(i), pool_texture(p, tiles[i] ? tiles[i] : p.default_texture(), keyword)});
}

void parse_material_map(Parser& p, const PToken& keyword, TextureValue& tex) {
  auto image = parse_material_map_image(p, keyword);
  std::vector<std::shared_ptr<const TextureValue>> textures;
  for (;;) {
    const PToken k = p.next();
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (!is_text(k, "texture")) p.fail(k.tok, "expected 'texture' in 'material_map', found " + p.describe(k.tok));
    textures.push_back(p.parse_texture(k));
  }
  if (textures.empty()) p.fail(keyword.tok, "'material_map' needs at least one texture");
  image->material_count = int(textures.size());
  // The image gives whole texture numbers; entry i at value i picks texture i exactly, and a
  // number past the last picks the last (POV-Ray's walk down its list stops there).
  tex.pattern = make_pattern(PatternKind::image_pattern);
  tex.pattern.frequency = 0.0;
  tex.pattern.image = image;
  for (size_t i = 0; i < textures.size(); i++)
    tex.texture_map.push_back({double(i), pool_texture(p, textures[i], keyword)});
}

void apply_global_settings(PatternDesc& pattern, int noise_generator, int number_of_waves) {
  if (!pattern.noise_generator_set) pattern.noise_generator = noise_generator;
  pattern.number_of_waves = number_of_waves;
  if (!pattern.pigment) return;
  // The inner pigment may be shared with other patterns: the settings go to a copy.
  auto inner = std::make_shared<PigmentPatternDesc>(*pattern.pigment);
  apply_global_settings(inner->pigment.pattern, noise_generator, number_of_waves);
  for (PigmentDesc& p : inner->pool) apply_global_settings(p.pattern, noise_generator, number_of_waves);
  pattern.pigment = inner;
}

std::string_view pattern_name(PatternKind kind) { return row_of(kind).name; }

std::vector<PigmentMapEntry> parse_pigment_map(Parser& p, const PToken& keyword, PatternKind kind) {
  return parse_blend_map<PigmentMapEntry>(p, keyword, "pigment map", [&](const PToken& bracket, PigmentMapEntry& e) {
    e.pigment = pool_pigment(p, bracket);
  }, kind);
}

std::vector<NormalMapEntry> parse_normal_map(Parser& p, const PToken& keyword, PatternKind kind) {
  return parse_blend_map<NormalMapEntry>(p, keyword, "normal map", [&](const PToken& bracket, NormalMapEntry& e) {
    e.normal = pool_normal(p, bracket);
  }, kind);
}

std::vector<SlopeMapEntry> parse_slope_map(Parser& p, const PToken& keyword) {
  return parse_blend_map<SlopeMapEntry>(p, keyword, "slope map", [&](const PToken&, SlopeMapEntry& e) {
    const Vec3 v = p.parse_vector();  // <height, slope>; a 2-vector is promoted
    e.height = v[0];
    e.slope = v[1];
    p.expect_symbol("]", "to close the slope map entry");
  });
}

namespace {

void read_pigment_list(Parser& p, const PToken& keyword, PigmentDesc& pig) {
  const int count = list_size(pig.pattern.kind);
  if (count == 0 || !is_text(p.peek(), "pigment")) return;
  for (int i = 0; i < count; i++) {
    if (i > 0 && !p.accept_symbol(",") && !is_text(p.peek(), "pigment")) break;
    const PToken k = p.next();
    if (!is_text(k, "pigment"))
      p.fail(k.tok, "expected 'pigment' in the list after '" + std::string(keyword.tok.text) + "', found " +
                        p.describe(k.tok));
    pig.pigment_map.push_back({double(i), pool_pigment(p, k)});
  }
}

bool read_normal_list(Parser& p, const PToken& keyword, NormalDesc& normal) {
  const int count = list_size(normal.pattern.kind);
  if (count == 0 || !is_text(p.peek(), "normal")) return false;
  for (int i = 0; i < count; i++) {
    if (i > 0 && !p.accept_symbol(",") && !is_text(p.peek(), "normal")) break;
    const PToken k = p.next();
    if (!is_text(k, "normal"))
      p.fail(k.tok, "expected 'normal' in the list after '" + std::string(keyword.tok.text) + "', found " +
                        p.describe(k.tok));
    normal.normal_map.push_back({double(i), pool_normal(p, k)});
  }
  return true;
}

}  // namespace

}  // namespace solidray
