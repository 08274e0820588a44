// Materials: pigment, finish, texture, interior, material and normal blocks, with POV-Ray 3.7's
// defaults. Patterns are recognised and skipped; using one reports that it is not supported yet.
#include "lang/expressions.h"
#include "lang/media_parser.h"
#include "lang/patterns.h"

#include <algorithm>
#include <cmath>

namespace solidray {

namespace {

Color to_color(const VecValue& v) { return Color{{v.c[0], v.c[1], v.c[2]}, v.c[3], v.c[4]}; }

// Skips the rest of a block whose '{' was already read (patterns, maps, warps ...).
void skip_rest(Parser& p, const PToken& keyword) { p.skip_block(keyword, true); }

}  // namespace

// pigment = "pigment" "{" [ IDENT ] [ colour | pattern ... ] { pigment_mod } "}" ;
std::shared_ptr<const PigmentValue> Parser::parse_pigment(const PToken& keyword, const Pigment* base_pigment) {
  DepthGuard guard(*this, keyword.tok);
  // A pigment_map entry `[value PIGMENT_BODY]` is read by this rule too, closed by ']'.
  const std::string_view closer = is_text(keyword, "[") ? "]" : "}";
  if (closer == "}") expect_open(keyword);
  auto pg = std::make_shared<PigmentValue>();
  if (base_pigment) pg->pigment = *base_pigment;
  if (auto base = block_base()) {
    auto* b = std::get_if<std::shared_ptr<const PigmentValue>>(&base->data);
    if (!b) fail(keyword.tok, std::string("expected a pigment identifier in '") + std::string(keyword.tok.text) + "', found a " + type_name(*base));
    *pg = **b;
  }
  bool uv = false;  // uv_mapping: the pigment is evaluated at the surface's uv
  for (;;) {
    PToken k = next();  // runs any directive first
    unget(k);
    std::string_view w = k.tok.text;
    if (is_text(k, closer)) {
      next();
      if (uv) pg->pigment.pattern.uv_mapping = true;
      return pg;
    }
    Pigment& pig = pg->pigment;
    if (k.tok.kind == TokenKind::keyword && w == "uv_mapping") {
      next();
      uv = true;
      continue;
    }
    if (is_pattern_keyword(k)) {
      next();
      const PatternDesc old = pig.pattern;
      pig.color_map.clear();
      pig.pigment_map.clear();
      parse_pattern_start(*this, k, pig.pattern, &pig.color_map);
      keep_pattern_frame(pig.pattern, old);
      parse_pigment_list(*this, k, pig);
      continue;
    }
    // density_map: a density's map of densities (POV-Ray reads it as a pigment_map).
    if (k.tok.kind == TokenKind::keyword && (w == "pigment_map" || w == "density_map")) {
      next();
      pig.pigment_map = parse_pigment_map(*this, k, pig.pattern.kind);
      continue;
    }
    if (k.tok.kind == TokenKind::keyword && is_unrendered_pattern_item(w) && w != "color_map" && w != "colour_map") {
      next();
      if (!pg->unsupported) pg->unsupported = Unsupported{std::string(w), k.tok.loc, "pigment pattern"};
      skip_rest(*this, keyword);
      return pg;
    }
    if (starts_colour(k)) {
      // A colour makes the pigment a plain colour, whatever it was.
      pig = Pigment{};
      pig.color = to_color(parse_color());
      continue;
    }
    if (k.tok.kind == TokenKind::keyword && (w == "quick_color" || w == "quick_colour")) {
      next();
      parse_color();
      continue;
    }
    if (k.tok.kind == TokenKind::keyword) {
      // Pattern modifiers and transforms; on a plain colour they change nothing visible.
      next();
      if (parse_pattern_modifier(*this, k, pig.pattern, &pig.color_map)) continue;
      unget(k);
    }
    next();
    if (k.tok.kind == TokenKind::end_of_file || (k.tok.kind == TokenKind::keyword && is_object_keyword(w)))
      fail_unclosed(keyword, k);
    if (k.sym)
      fail(k.tok, "'" + std::string(w) + "' is a " + type_name(*k.sym) + "; expected a pigment or a colour");
    static const std::vector<std::string_view> kItems = {"color", "colour", "rgb", "rgbf", "rgbt", "rgbft",
                                                         "checker", "gradient", "quick_color", "translate",
                                                         "rotate", "scale"};
    std::string guess = closest_match(w, kItems);
    fail(k.tok, "unexpected " + describe(k.tok) + " in 'pigment'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
}

// finish = "finish" "{" [ IDENT ] { finish_item } "}" ;
Finish Parser::parse_finish(const PToken& keyword, Finish base) {
  expect_open(keyword);
  Finish f = base;
  if (auto base = block_base()) {
    auto* b = std::get_if<std::shared_ptr<const Finish>>(&base->data);
    if (!b) fail(keyword.tok, std::string("expected a finish identifier in '") + std::string(keyword.tok.text) + "', found a " + type_name(*base));
    f = **b;
  }
  auto colour3 = [&]() {
    VecValue c = parse_color();
    return Vec3(c.c[0], c.c[1], c.c[2]);
  };
  // `albedo` rescales a value at the end of the block, with the block's final brilliance,
  // phong_size and roughness (POV-Ray's Parse_Finish), so that 1 reflects all the light.
  bool diffuse_albedo = false, phong_albedo = false, specular_albedo = false;
  for (;;) {
    PToken k = next();
    std::string_view w = k.tok.text;
    if (is_text(k, "}")) {
      f.raw_diffuse = f.diffuse;
      f.raw_diffuse_back = f.diffuse_back;
      if (diffuse_albedo) {
        f.diffuse *= (f.brilliance + 1.0) / 2.0;
        f.diffuse_back *= (f.brilliance + 1.0) / 2.0;
      }
      if (phong_albedo) f.phong *= (f.phong_size + 1.0) / 2.0;
      if (specular_albedo) {
        const double r = 1.0 / f.roughness;  // POV-Ray keeps the exponent 1/roughness
        f.specular *= (r + 2.0) / (4.0 * (2.0 - std::pow(2.0, -r / 2.0)));
      }
      return f;
    }
    if (k.tok.kind == TokenKind::keyword) {
      if (w == "ambient") { f.ambient = colour3(); continue; }
      if (w == "emission") { f.emission = colour3(); continue; }
      if (w == "diffuse") {
        // diffuse [albedo] F [, F]: the second value is the backside illumination.
        // (POV-Ray's Allow_Float: the comma is optional, and so is the second value)
        if (accept_keyword("albedo")) diffuse_albedo = true;
        f.diffuse = parse_float();
        accept_symbol(",");
        f.diffuse_back = starts_value(peek()) ? parse_float() : 0.0;
        continue;
      }
      if (w == "brilliance") { f.brilliance = parse_float(); continue; }
      if (w == "phong") {
        if (accept_keyword("albedo")) phong_albedo = true;
        f.phong = parse_float();
        continue;
      }
      if (w == "phong_size") { f.phong_size = parse_float(); continue; }
      if (w == "specular") {
        if (accept_keyword("albedo")) specular_albedo = true;
        f.specular = parse_float();
        continue;
      }
      if (w == "roughness") {
        PToken at = peek();
        f.roughness = parse_float();
        if (f.roughness <= 0.0) fail(at.tok, "roughness must be greater than 0");
        continue;
      }
      if (w == "metallic") {
        f.metallic = starts_value(peek()) ? parse_float() : 1.0;
        continue;
      }
      if (w == "reflection") {
        if (at_symbol("{")) {
          // reflection { [colour_min [","]] colour_max { fresnel B | falloff F | exponent F | metallic F } }
          // (POV-Ray's comma is optional: "reflection { 0 1 fresnel }" gives min 0, max 1)
          next();
          Vec3 a = colour3();
          if (accept_symbol(",") || starts_colour(peek())) {
            f.reflection_min = a;
            f.reflection_max = colour3();
          } else {
            f.reflection_min = f.reflection_max = a;
          }
          for (;;) {
            PToken r = next();
            if (is_text(r, "}")) break;
            if (is_text(r, "fresnel")) { f.fresnel = parse_bool_optional(); continue; }
            if (is_text(r, "falloff")) { f.reflection_falloff = parse_float(); continue; }
            if (is_text(r, "exponent")) { f.reflection_exponent = parse_float(); continue; }
            if (is_text(r, "metallic")) {
              f.reflection_metallic = starts_value(peek()) ? parse_float() : 1.0;
              continue;
            }
            if (r.tok.kind == TokenKind::end_of_file) fail_unclosed(k, r);
            fail(r.tok, "unexpected " + describe(r.tok) + " in 'reflection { }'; expected fresnel, falloff, exponent, metallic or '}'");
          }
          if (f.fresnel && f.reflection_min == f.reflection_max) f.reflection_min = Vec3(0.0);
        } else {
          f.reflection_min = f.reflection_max = colour3();
        }
        continue;
      }
      if (w == "reflection_exponent") { f.reflection_exponent = parse_float(); continue; }
      if (w == "conserve_energy") { f.conserve_energy = parse_bool_optional(); continue; }
      if (w == "fresnel") { f.fresnel = parse_bool_optional(); continue; }
      if (w == "crand") {
        f.crand = parse_float();
        if (f.crand > 0.0) scene_.uses_crand = true;
        continue;
      }
      if (w == "irid") {
        // irid { amount { thickness F | turbulence V } }
        expect_open(k);
        f.irid = parse_float();
        for (;;) {
          PToken r = next();
          if (is_text(r, "}")) break;
          if (is_text(r, "thickness")) { f.irid_thickness = parse_float(); continue; }
          if (is_text(r, "turbulence")) { f.irid_turbulence = parse_vector().x; continue; }
          if (r.tok.kind == TokenKind::end_of_file) fail_unclosed(k, r);
          fail(r.tok, "unexpected " + describe(r.tok) + " in 'irid { }'; expected thickness, turbulence or '}'");
        }
        continue;
      }
      if (w == "subsurface") { skip_unsupported(k, Skip::block); continue; }
      if (w == "refraction" || w == "ior" || w == "caustics" || w == "fade_distance" || w == "fade_power") {
        parse_float();
        warn(k.tok, "'" + std::string(w) + "' in 'finish' is obsolete and ignored; put it in 'interior'");
        continue;
      }
    }
    if (k.tok.kind == TokenKind::end_of_file || (k.tok.kind == TokenKind::keyword && is_object_keyword(w)))
      fail_unclosed(keyword, k);
    static const std::vector<std::string_view> kItems = {
        "ambient", "emission", "diffuse", "brilliance", "phong", "phong_size", "specular", "roughness",
        "metallic", "reflection", "reflection_exponent", "conserve_energy", "crand", "fresnel", "irid"};
    std::string guess = closest_match(w, kItems);
    fail(k.tok, "unexpected " + describe(k.tok) + " in 'finish'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
}

// texture = "texture" "{" [ IDENT ] ( { pigment | finish | normal | transform_item }
//           | pattern [ texture_list ] { pattern_mod | "texture_map" "{" { "[" float TEXTURE_BODY "]" } "}" } ) "}" ;
// A texture_map entry `[value TEXTURE_BODY]` is read by this rule too, closed by ']'.
std::shared_ptr<const TextureValue> Parser::parse_texture(const PToken& keyword) {
  DepthGuard guard(*this, keyword.tok);
  const std::string_view closer = is_text(keyword, "[") ? "]" : "}";
  if (closer == "}") expect_open(keyword);
  auto tex = std::make_shared<TextureValue>(*default_texture_);
  tex->layers.resize(1);
  // POV-Ray allows a pattern only in a texture that starts with it: after a texture identifier,
  // a pigment, a normal or a finish the texture stays a plain one.
  bool plain_only = false;
  if (auto base = block_base()) {
    auto* b = std::get_if<std::shared_ptr<const TextureValue>>(&base->data);
    if (!b) fail(keyword.tok, std::string("expected a texture identifier in '") + std::string(keyword.tok.text) + "', found a " + type_name(*base));
    // texture { IDENT } alone shares the declared texture, so that the objects using it share
    // one material.
    if (accept_symbol(closer)) return *b;
    *tex = **b;
    plain_only = true;
  }
  auto no_layers_here = [&](const PToken& k) {
    if (tex->patterned())
      fail(k.tok, "'" + std::string(k.tok.text) + "' cannot be added to a patterned texture; put it in the texture_map entries");
    plain_only = true;
  };
  bool uv = false;  // uv_mapping: the texture is evaluated at the surface's uv
  for (;;) {
    PToken k = next();
    std::string_view w = k.tok.text;
    if (is_text(k, closer)) {
      if (tex->pattern.kind != PatternKind::solid && !tex->patterned())
        fail(k.tok, "a patterned texture needs a texture_map (or a texture list after '" +
                        std::string(tex->pattern.kind == PatternKind::checker ? "checker" : "the pattern") + "')");
      if (uv) return uv_mapped(tex);
      return tex;
    }
    if (k.tok.kind == TokenKind::keyword && w == "uv_mapping") {
      uv = true;
      continue;
    }
    if (k.tok.kind == TokenKind::keyword || is_pattern_keyword(k)) {
      if (w == "pigment") {
        no_layers_here(k);
        auto pg = parse_pigment(k, &tex->layers.front().pigment);
        tex->layers.front().pigment = pg->pigment;  // POV-Ray modifies the top layer only
        if (pg->unsupported) tex->unsupported = pg->unsupported;
        continue;
      }
      if (w == "finish") {
        no_layers_here(k);
        Finish f = parse_finish(k, tex->layers.front().finish);
        tex->layers.front().finish = f;
        continue;
      }
      if (w == "normal") {
        no_layers_here(k);
        NormalValue n = parse_normal(k, tex->layers.front().normal.get());
        if (n.unsupported) tex->unsupported = n.unsupported;
        tex->layers.front().normal = n.has_normal ? std::make_shared<const NormalDesc>(n.normal) : nullptr;
        continue;
      }
      if (is_pattern_keyword(k) && tex->pattern.kind == PatternKind::solid) {
        if (plain_only)
          fail(k.tok, "a pattern in 'texture' must come first, before any texture identifier, pigment, normal or finish");
        parse_pattern_start(*this, k, tex->pattern, nullptr);
        parse_texture_list(*this, k, *tex);
        continue;
      }
      if (w == "tiles" && tex->pattern.kind == PatternKind::solid) {
        if (plain_only)
          fail(k.tok, "'tiles' in 'texture' must come first, before any texture identifier, pigment, normal or finish");
        parse_tiles(*this, k, *tex);
        continue;
      }
      if (w == "material_map" && tex->pattern.kind == PatternKind::solid) {
        if (plain_only)
          fail(k.tok, "'material_map' in 'texture' must come first, before any texture identifier, pigment, normal or finish");
        parse_material_map(*this, k, *tex);
        continue;
      }
      if (w == "texture_map") {
        if (tex->pattern.kind == PatternKind::solid)
          fail(k.tok, "'texture_map' needs a pattern before it in 'texture'");
        if (pattern_list_size(tex->pattern.kind) > 0)
          fail(k.tok, "'texture_map' cannot be used with '" + std::string(pattern_name(tex->pattern.kind)) +
                          "'; list the textures after the pattern instead");
        tex->texture_map = parse_texture_map(*this, k, tex->pattern.kind);
        continue;
      }
      if (tex->pattern.kind != PatternKind::solid) {
        // Pattern modifiers and transforms of the patterned texture.
        if (parse_pattern_modifier(*this, k, tex->pattern, nullptr)) continue;
      } else if (is_unrendered_pattern_item(w)) {
        tex->unsupported = Unsupported{std::string(w), k.tok.loc, "texture pattern"};
        skip_rest(*this, keyword);
        return tex;
      } else {
        unget(k);
        Transform t;
        if (parse_transform_item(&t)) {
          tex = std::const_pointer_cast<TextureValue>(transform_texture(tex, t));
          continue;
        }
        next();
      }
    }
    if (k.tok.kind == TokenKind::end_of_file || (k.tok.kind == TokenKind::keyword && is_object_keyword(w)))
      fail_unclosed(keyword, k);
    static const std::vector<std::string_view> kItems = {"pigment", "finish", "normal", "translate", "rotate", "scale"};
    std::string guess = closest_match(w, kItems);
    fail(k.tok, "unexpected " + describe(k.tok) + " in 'texture'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
}

// interior = "interior" "{" [ IDENT ] { interior_item } "}" ;
Interior Parser::parse_interior(const PToken& keyword, Interior base) {
  expect_open(keyword);
  Interior in = base;
  if (auto base = block_base()) {
    auto* b = std::get_if<Interior>(&base->data);
    if (!b) fail(keyword.tok, std::string("expected a interior identifier in '") + std::string(keyword.tok.text) + "', found a " + type_name(*base));
    in = *b;
  }
  for (;;) {
    PToken k = next();
    std::string_view w = k.tok.text;
    if (is_text(k, "}")) return in;
    if (w == "ior") { in.ior = parse_float(); continue; }
    if (w == "fade_distance") { in.fade_distance = parse_float(); continue; }
    if (w == "fade_power") { in.fade_power = parse_float(); continue; }
    if (w == "fade_color" || w == "fade_colour") {
      VecValue c = parse_color();
      in.fade_color = {c.c[0], c.c[1], c.c[2]};
      continue;
    }
    if (w == "caustics") { in.caustics = parse_float() * 45.0; continue; }
    if (w == "dispersion") { in.dispersion = parse_float(); continue; }
    if (w == "dispersion_samples") {
      const PToken at = peek();
      in.dispersion_samples = int(parse_float());
      if (in.dispersion_samples < 2) fail(at.tok, "dispersion_samples minimum is 2");
      continue;
    }
    if (w == "media") { in.media.push_back(parse_media(*this, k)); continue; }
    if (k.tok.kind == TokenKind::end_of_file || (k.tok.kind == TokenKind::keyword && is_object_keyword(w)))
      fail_unclosed(keyword, k);
    static const std::vector<std::string_view> kItems = {"ior", "fade_distance", "fade_power", "fade_color", "caustics",
                                                         "dispersion"};
    std::string guess = closest_match(w, kItems);
    fail(k.tok, "unexpected " + describe(k.tok) + " in 'interior'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
}

// material = "material" "{" [ IDENT ] { texture | interior | transform_item } "}" ;
std::shared_ptr<const MaterialValue> Parser::parse_material(const PToken& keyword) {
  expect_open(keyword);
  auto m = std::make_shared<MaterialValue>();
  if (auto base = block_base()) {
    auto* b = std::get_if<std::shared_ptr<const MaterialValue>>(&base->data);
    if (!b) fail(keyword.tok, std::string("expected a material identifier in '") + std::string(keyword.tok.text) + "', found a " + type_name(*base));
    *m = **b;
  }
  for (;;) {
    PToken k = next();
    if (is_text(k, "}")) return m;
    if (is_text(k, "texture")) { m->texture = parse_texture(k); continue; }
    if (is_text(k, "interior")) { m->interior = parse_interior(k, m->interior.value_or(Interior{})); continue; }
    unget(k);
    Transform ignored;
    if (parse_transform_item(&ignored)) continue;
    next();
    if (k.tok.kind == TokenKind::end_of_file) fail_unclosed(keyword, k);
    fail(k.tok, "unexpected " + describe(k.tok) + " in 'material'; expected texture, interior or a transform");
  }
}

// normal = "normal" "{" ... "}" ;  any pattern with a non-zero amount is unsupported for now.
NormalValue Parser::parse_normal(const PToken& keyword, const NormalDesc* base_normal) {
  // A normal_map entry `[value NORMAL_BODY]` is read by this rule too, closed by ']'.
  const std::string_view closer = is_text(keyword, "[") ? "]" : "}";
  if (closer == "}") expect_open(keyword);
  NormalValue n;
  n.normal.amount = default_bump_size_;
  if (base_normal) n.normal = *base_normal, n.has_normal = true;
  if (auto base = block_base()) {
    auto* b = std::get_if<std::shared_ptr<const NormalValue>>(&base->data);
    if (!b) fail(keyword.tok, std::string("expected a normal identifier in '") + std::string(keyword.tok.text) + "', found a " + type_name(*base));
    n = **b;
  }
  bool uv = false;  // uv_mapping: the normal is evaluated at the surface's uv
  for (;;) {
    PToken k = next();
    const std::string_view w = k.tok.text;
    if (is_text(k, closer)) {
      if (uv) n.normal.pattern.uv_mapping = true;
      return n;
    }
    if (k.tok.kind == TokenKind::end_of_file) fail_unclosed(keyword, k);
    if (k.tok.kind == TokenKind::keyword && w == "uv_mapping") {
      uv = true;
      continue;
    }
    if (is_pattern_keyword(k)) {
      const PatternDesc old = n.normal.pattern;
      const double amount = n.normal.amount;  // POV-Ray keeps the strength when the pattern changes
      n.normal = NormalDesc{};
      n.normal.amount = amount;
      n.has_normal = true;
      parse_pattern_start(*this, k, n.normal.pattern, nullptr);
      keep_pattern_frame(n.normal.pattern, old);
      if (n.normal.pattern.image && n.normal.pattern.image->bump_size) n.normal.amount = *n.normal.pattern.image->bump_size;
      if (parse_normal_list(*this, k, n.normal)) continue;
      // An optional strength right after the pattern: bumps 0.5.
      accept_symbol(",");  // "gradient x, 5.6": the comma before the strength is optional
      const PToken after = peek();
      if (after.tok.kind == TokenKind::number || (after.sym && std::holds_alternative<double>(after.sym->data)) ||
          is_text(after, "-") || is_text(after, "("))
        n.normal.amount = parse_float();
      continue;
    }
    if (k.tok.kind == TokenKind::keyword && w == "bump_size") { n.normal.amount = parse_float(); continue; }
    if (k.tok.kind == TokenKind::keyword && w == "accuracy") { n.normal.delta = parse_float(); continue; }
    if (k.tok.kind == TokenKind::keyword && w == "normal_map") { n.normal.normal_map = parse_normal_map(*this, k, n.normal.pattern.kind); continue; }
    if (k.tok.kind == TokenKind::keyword && w == "slope_map") { n.normal.slope_map = parse_slope_map(*this, k); continue; }
    if (k.tok.kind == TokenKind::keyword && is_unrendered_pattern_item(w)) {
      if (!n.unsupported) n.unsupported = Unsupported{std::string(w), k.tok.loc, "normal pattern"};
      skip_rest(*this, keyword);
      return n;
    }
    if (k.tok.kind == TokenKind::keyword && parse_pattern_modifier(*this, k, n.normal.pattern, nullptr)) continue;
    if (k.sym) fail(k.tok, "'" + std::string(w) + "' is a " + type_name(*k.sym) + "; expected a normal pattern");
    fail(k.tok, "unexpected " + describe(k.tok) + " in 'normal'");
  }
}

}  // namespace solidray
