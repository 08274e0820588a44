// POV-Ray patterns in pigment and normal blocks: the pattern keyword with its own parameters,
// the pattern modifiers (turbulence, waves, frequency, warps, transforms) and colour maps.
#include "lang/patterns.h"

#include <algorithm>

namespace solidray {

namespace {

struct PatternName {
  std::string_view name;
  PatternKind kind;
};

constexpr PatternName kPatternNames[] = {
    {"agate", PatternKind::agate},       {"boxed", PatternKind::boxed},       {"brick", PatternKind::brick},
    {"bozo", PatternKind::bozo},         {"bumps", PatternKind::bumps},       {"cells", PatternKind::cells},
    {"checker", PatternKind::checker},   {"crackle", PatternKind::crackle},   {"cylindrical", PatternKind::cylindrical},
    {"dents", PatternKind::dents},       {"gradient", PatternKind::gradient}, {"granite", PatternKind::granite},
    {"hexagon", PatternKind::hexagon},   {"leopard", PatternKind::leopard},   {"marble", PatternKind::marble},
    {"onion", PatternKind::onion},       {"planar", PatternKind::planar},     {"radial", PatternKind::radial},
    {"ripples", PatternKind::ripples},   {"spherical", PatternKind::spherical}, {"spiral1", PatternKind::spiral1},
    {"spiral2", PatternKind::spiral2},   {"spotted", PatternKind::spotted},   {"waves", PatternKind::waves},
    {"wood", PatternKind::wood},         {"wrinkles", PatternKind::wrinkles},
};

bool starts_colour(const PToken& t) {
  const std::string_view w = t.tok.text;
  if (t.tok.kind == TokenKind::keyword)
    return w == "color" || w == "colour" || w == "rgb" || w == "rgbf" || w == "rgbt" || w == "rgbft" ||
           w == "srgb" || w == "srgbf" || w == "srgbt" || w == "srgbft" || w == "red" || w == "green" ||
           w == "blue" || w == "filter" || w == "transmit";
  if (t.tok.kind == TokenKind::symbol) return w == "<";
  if (t.tok.kind == TokenKind::number) return true;
  return t.sym && (std::holds_alternative<VecValue>(t.sym->data) || std::holds_alternative<double>(t.sym->data));
}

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

// warp = "warp" "{" ( "turbulence" vector { turb_item } | "repeat" vector [ "offset" vector ] [ "flip" vector ] ) "}" ;
bool parse_warp(Parser& p, const PToken& keyword, PatternDesc& pat) {
  p.expect_open(keyword);
  WarpDesc warp;
  bool known = true;
  for (;;) {
    PToken k = p.next();
    const std::string_view w = k.tok.text;
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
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
    // black_hole, cylindrical, spherical, toroidal, planar warps: not evaluated.
    known = false;
    p.unget(k);
    p.skip_block(keyword, true);
    break;
  }
  if (known) add_warp(pat, warp);
  return known;
}

}  // namespace

bool is_supported_pattern(std::string_view w) {
  return std::any_of(std::begin(kPatternNames), std::end(kPatternNames), [&](const auto& n) { return n.name == w; });
}

void parse_pattern_start(Parser& p, const PToken& keyword, PatternDesc& pat, std::vector<ColorMapEntry>* list) {
  const std::string_view w = keyword.tok.text;
  for (const PatternName& n : kPatternNames)
    if (n.name == w) pat.kind = n.kind;
  pat.wave = (pat.kind == PatternKind::marble || pat.kind == PatternKind::wood || pat.kind == PatternKind::spiral1 ||
              pat.kind == PatternKind::spiral2)
                 ? WaveType::triangle
                 : WaveType::ramp;
  if (pat.kind == PatternKind::checker || pat.kind == PatternKind::hexagon || pat.kind == PatternKind::brick)
    pat.frequency = 0.0;  // POV: no frequency/phase step for the list patterns
  if (pat.kind == PatternKind::gradient) {
    const PToken at = p.peek();
    const Vec3 v = p.parse_vector();
    if (glm::dot(v, v) == 0.0) p.fail(at.tok, "the direction of 'gradient' is the zero vector");
    pat.gradient = glm::normalize(v);
  } else if (pat.kind == PatternKind::spiral1 || pat.kind == PatternKind::spiral2) {
    pat.arms = int(p.parse_float());
  } else if (pat.kind == PatternKind::agate || pat.kind == PatternKind::marble) {
    // nothing: agate_turb and friends come as modifiers
  }
  // checker / hexagon / brick take an optional list of 2 (3 for hexagon) colours.
  const int count = pat.kind == PatternKind::hexagon ? 3 : 2;
  if (list && (pat.kind == PatternKind::checker || pat.kind == PatternKind::hexagon || pat.kind == PatternKind::brick)) {
    for (int i = 0; i < count; i++) {
      // The comma between the colours is optional.
      if (i > 0 && !p.accept_symbol(",") && !starts_colour(p.peek())) break;
      const PToken t = p.peek();
      if (!starts_colour(t)) {
        if (is_text(t, "pigment") || is_text(t, "normal") || is_text(t, "texture"))
          p.fail(t.tok, "a list of " + std::string(t.tok.text) + "s after '" + std::string(w) +
                            "' is not supported by solidray yet");
        if (i == 0) break;
      }
      const Color c = colour_of(p.parse_color());
      list->push_back({double(i), c});
    }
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
  if (w == "noise_generator") { pat.noise_generator = std::clamp(int(p.parse_float()), 1, 3); return true; }
  if (w == "agate_turb") { pat.agate_turb = p.parse_float(); return true; }
  if (w == "brick_size") { pat.brick_size = p.parse_vector(); return true; }
  if (w == "mortar") { pat.mortar = p.parse_float(); return true; }
  if (w == "form" && pat.kind == PatternKind::crackle) { pat.crackle_form = p.parse_vector(); return true; }
  if (w == "metric" && pat.kind == PatternKind::crackle) { pat.crackle_metric = p.parse_float(); return true; }
  if (w == "offset" && pat.kind == PatternKind::crackle) { pat.crackle_offset = p.parse_float(); return true; }
  if (w == "solid" && pat.kind == PatternKind::crackle) { pat.crackle_solid = true; return true; }
  if (w == "warp") {
    if (!parse_warp(p, k, pat)) p.fail(k.tok, "this kind of 'warp' is not supported by solidray yet");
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
  if (!texture) return texture;
  const bool patterned = std::any_of(texture->layers.begin(), texture->layers.end(), [](const Texture& l) {
    return l.pigment.pattern.kind != PatternKind::solid || l.normal;
  });
  if (!patterned || is_identity(t)) return texture;
  auto moved = std::make_shared<TextureValue>(*texture);
  for (Texture& layer : moved->layers) {
    if (layer.pigment.pattern.kind != PatternKind::solid) add_transform(layer.pigment.pattern, t);
    if (layer.normal) {
      auto normal = std::make_shared<NormalDesc>(*layer.normal);
      add_transform(normal->pattern, t);
      layer.normal = normal;
    }
  }
  return moved;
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
        if (auto* u = std::get_if<Unsupported>(&k.sym->data))
          p.fail(k.tok, describe_unsupported(*u) + " (" + p.where(u->loc) + ") is not supported by solidray yet");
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
  std::stable_sort(map.begin(), map.end(), [](const auto& a, const auto& b) { return a.value < b.value; });
  return map;
}

}  // namespace solidray
