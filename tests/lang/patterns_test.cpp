// Pattern parsing: keywords, their parameters, warps, and colour/pigment/normal/slope maps.
#include "lang/parser.h"

#include <catch2/catch.hpp>

using namespace solidray;

namespace {

// Parses `sphere { 0, 1 <body> }` and returns the scene; the parse must have no errors.
SceneDesc parse_sphere(const std::string& body) {
  ParseResult r = parse_scene_text("sphere { 0, 1 " + body + " }", "p.scene", ParseOptions{});
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  REQUIRE(r.scene);
  return *r.scene;
}

// The top texture layer of the first sphere (a top-level sphere is kept in compact form).
const Texture& layer(const SceneDesc& s) { return s.materials[s.shapes.spheres.at(0).material].layers[0]; }

}  // namespace

TEST_CASE("patterns: each keyword gets make_pattern's defaults", "[lang]") {
  const SceneDesc s = parse_sphere("pigment { marble }");
  const PatternDesc& p = layer(s).pigment.pattern;
  CHECK(p.kind == PatternKind::marble);
  CHECK(p.wave == WaveType::triangle);
  CHECK(p.frequency == 1.0);
  CHECK(layer(parse_sphere("pigment { quilted }")).pigment.pattern.frequency == 0.0);
  CHECK(layer(parse_sphere("pigment { agate }")).pigment.pattern.has_turbulence);
}

TEST_CASE("patterns: colour lists fill color_list_map, missing colours from the default map", "[lang]") {
  const SceneDesc s = parse_sphere("pigment { hexagon color rgb 1 }");
  const auto& map = layer(s).pigment.color_map;
  REQUIRE(map.size() == 3);
  CHECK(map[0].color.rgb == Vec3(1.0));
  CHECK(map[1].color.rgb == Vec3(0, 1, 0));
  CHECK(map[2].value == 2.0);
  const SceneDesc square = parse_sphere("pigment { square rgb 1, rgb 0.5, rgb 0.25, rgb 0 }");
  const auto& sq = layer(square).pigment;
  CHECK(sq.pattern.kind == PatternKind::square);
  REQUIRE(sq.color_map.size() == 4);
  CHECK(sq.color_map[3].color.rgb == Vec3(0.0));
  CHECK(layer(parse_sphere("pigment { triangular }")).pigment.pattern.kind == PatternKind::triangular);
  CHECK(layer(parse_sphere("pigment { cubic rgb 1 }")).pigment.color_map.size() == 6);
}

TEST_CASE("patterns: quilted and facets parameters", "[lang]") {
  const PatternDesc q = layer(parse_sphere("pigment { quilted control0 0.25 control1 0.75 }")).pigment.pattern;
  CHECK(q.quilt_control0 == 0.25);
  CHECK(q.quilt_control1 == 0.75);
  const SceneDesc s = parse_sphere("normal { facets size 0.3 coords 2 metric 1 }");
  REQUIRE(layer(s).normal);
  const PatternDesc& f = layer(s).normal->pattern;
  CHECK(f.kind == PatternKind::facets);
  CHECK(f.facets_size == 0.3);
  CHECK(f.facets_coords == 2.0);
  CHECK(f.facets_metric == 1.0);
}

TEST_CASE("patterns: black_hole warp reads its items and runs fix_black_hole", "[lang]") {
  const SceneDesc s = parse_sphere(
      "pigment { bozo warp { black_hole <0.2, 0, 0>, 0.5 strength 2 falloff 3 inverse repeat <1, 0, 0> } }");
  const auto& warps = layer(s).pigment.pattern.warps;
  REQUIRE(warps.size() == 1);
  const WarpDesc& w = warps[0];
  CHECK(w.kind == WarpKind::black_hole);
  CHECK(w.hole_radius == 0.5);
  CHECK(w.hole_strength == 2.0);
  CHECK(w.hole_falloff == 3.0);
  CHECK(w.hole_inverse);
  CHECK(w.hole_center.x == 0.5);  // raised to the radius
  CHECK(w.hole_repeat.x == 1.0);  // centre + radius
}

TEST_CASE("patterns: mapping warps and a transform stage before them", "[lang]") {
  const SceneDesc s = parse_sphere(
      "pigment { checker scale 2 warp { toroidal orientation <0, 2, 0> dist_exp 1 major_radius 3 } "
      "warp { planar z, 2 } warp { cubic } warp { cylindrical } warp { spherical } }");
  const auto& warps = layer(s).pigment.pattern.warps;
  REQUIRE(warps.size() == 6);
  CHECK(warps[0].kind == WarpKind::transform);
  CHECK(warps[1].kind == WarpKind::toroidal);
  CHECK(warps[1].map_orientation == Vec3(0, 1, 0));
  CHECK(warps[1].map_dist_exp == 1.0);
  CHECK(warps[1].map_major_radius == 3.0);
  CHECK(warps[2].kind == WarpKind::planar);
  CHECK(warps[2].map_orientation == Vec3(0, 0, 1));
  CHECK(warps[2].map_offset == 2.0);
  CHECK(warps[3].kind == WarpKind::cubic);
  CHECK(warps[4].kind == WarpKind::cylindrical);
  CHECK(warps[5].kind == WarpKind::spherical);
}

TEST_CASE("patterns: pigment_map and pigment lists index the scene's pigment pool", "[lang]") {
  const SceneDesc s = parse_sphere(
      "pigment { gradient y pigment_map { [1 checker rgb 1, rgb 0] [0 rgb <1, 0, 0>] } }");
  const PigmentDesc& pig = layer(s).pigment;
  REQUIRE(pig.pigment_map.size() == 2);
  CHECK(pig.pigment_map[0].value == 1.0);  // in the written order: POV-Ray does not sort maps
  CHECK(s.pigment_pool.at(pig.pigment_map[1].pigment).color.rgb == Vec3(1, 0, 0));
  CHECK(s.pigment_pool.at(pig.pigment_map[0].pigment).pattern.kind == PatternKind::checker);
  const SceneDesc l = parse_sphere("pigment { brick pigment { rgb 1 }, pigment { bozo } }");
  const PigmentDesc& b = layer(l).pigment;
  REQUIRE(b.pigment_map.size() == 2);
  CHECK(b.pigment_map[1].value == 1.0);
  CHECK(l.pigment_pool.at(b.pigment_map[1].pigment).pattern.kind == PatternKind::bozo);
}

TEST_CASE("patterns: normal_map, normal lists and slope_map", "[lang]") {
  const SceneDesc s = parse_sphere("normal { gradient x normal_map { [0 bumps 0.3] [1 dents 0.7] } }");
  REQUIRE(layer(s).normal);
  const NormalDesc& n = *layer(s).normal;
  REQUIRE(n.normal_map.size() == 2);
  CHECK(s.normal_pool.at(n.normal_map[1].normal).pattern.kind == PatternKind::dents);
  CHECK(s.normal_pool.at(n.normal_map[1].normal).amount == 0.7);
  const SceneDesc c = parse_sphere("normal { checker normal { bumps }, normal { waves } }");
  REQUIRE(layer(c).normal);
  REQUIRE(layer(c).normal->normal_map.size() == 2);
  CHECK(c.normal_pool.at(layer(c).normal->normal_map[1].normal).pattern.kind == PatternKind::waves);
  const SceneDesc m = parse_sphere("normal { onion slope_map { [0, <0, 1>] [1, <1, 0>] } }");
  REQUIRE(layer(m).normal);
  const auto& sm = layer(m).normal->slope_map;
  REQUIRE(sm.size() == 2);
  CHECK(sm[0].slope == 1.0);
  CHECK(sm[1].height == 1.0);
}

TEST_CASE("patterns: texture_map and texture lists index the scene's texture pool", "[lang]") {
  const SceneDesc s = parse_sphere(
      "texture { gradient y texture_map { [1 pigment { color rgb 1 }] [0 pigment { color rgb <1,0,0> } "
      "finish { phong 1 }] } scale 2 } translate x");
  const Material& m = s.materials[s.shapes.spheres.at(0).material];
  REQUIRE(m.texture_map.size() == 2);
  CHECK(m.pattern->kind == PatternKind::gradient);
  CHECK(m.texture_map[0].value == 1.0);  // in the written order: POV-Ray does not sort maps
  const Material& entry = s.texture_pool[m.texture_map[1].texture];
  CHECK(entry.layers[0].pigment.color.rgb == Vec3(1, 0, 0));
  CHECK(entry.layers[0].finish.phong == 1.0);
  // The object's translate moves the texture's own pattern only.
  CHECK(apply_point(m.pattern->transform.m, Vec3(0.0)) == Vec3(1, 0, 0));
  CHECK(is_identity(entry.layers[0].pigment.pattern.transform));

  const SceneDesc c = parse_sphere("texture { checker texture { pigment { color rgb 1 } } }");
  const Material& cm = c.materials[c.shapes.spheres.at(0).material];
  REQUIRE(cm.texture_map.size() == 2);  // the second entry is the default texture
  CHECK(c.texture_pool[cm.texture_map[1].texture].layers[0].pigment.color.rgb == Vec3(0.0));

  const SceneDesc a = parse_sphere("texture { average texture_map { [pigment { color rgb 1 }] [3 pigment { color rgb 0 }] } }");
  const Material& am = a.materials[a.shapes.spheres.at(0).material];
  REQUIRE(am.texture_map.size() == 2);
  CHECK(am.texture_map[0].value == 1.0);  // the weight may be left out
  CHECK(am.texture_map[1].value == 3.0);
}

TEST_CASE("patterns: patterned textures are not layered and need a map", "[lang]") {
  auto errors = [](const std::string& body) {
    ParseResult r = parse_scene_text("sphere { 0, 1 " + body + " }", "p.scene", ParseOptions{});
    return r.diagnostics;
  };
  CHECK_THAT(errors("texture { gradient x }"), Catch::Contains("needs a texture_map"));
  CHECK_THAT(errors("texture { pigment { color rgb 1 } } texture { checker texture { } texture { } }"),
             Catch::Contains("cannot layer a patterned texture"));
  CHECK_THAT(errors("texture { checker texture { } texture { } } pigment { color rgb 1 }"),
             Catch::Contains("patterned texture"));
  CHECK_THAT(errors("texture { pigment { color rgb 1 } gradient x texture_map { [0 pigment { color rgb 0 }] } }"),
             Catch::Contains("must come first"));
  CHECK_THAT(errors("texture { material_map { png \"a.png\" texture { } } }"), Catch::Contains("a.png"));
  CHECK_THAT(errors("texture { pigment { color rgb 1 } material_map { png \"a.png\" texture { } } }"),
             Catch::Contains("must come first"));
}

TEST_CASE("patterns: slope_map entries `[0 <0, 1>]` read a value, then a vector", "[lang]") {
  const SceneDesc s = parse_sphere("normal { onion slope_map { [0 <0, 1>] [0.5, <1, -1>] } }");
  const auto& map = layer(s).normal->slope_map;
  REQUIRE(map.size() == 2);
  CHECK(map[0].value == 0.0);
  CHECK(map[0].slope == 1.0);
  CHECK(map[1].height == 1.0);
}

TEST_CASE("patterns: a normal modifies the inherited one - a new pattern keeps its transforms", "[lang]") {
  ParseResult r = parse_scene_text(
      "#default { normal { onion 0.8 scale 0.4 } } sphere { 0, 1 } sphere { 0, 1 normal { radial } }", "p.scene",
      ParseOptions{});
  REQUIRE(r.scene);
  const SceneDesc& s = *r.scene;
  const auto& first = s.materials[s.shapes.spheres.at(0).material].layers[0].normal;
  REQUIRE(first);
  CHECK(first->pattern.kind == PatternKind::onion);
  const auto& second = s.materials[s.shapes.spheres.at(1).material].layers[0].normal;
  REQUIRE(second);
  CHECK(second->pattern.kind == PatternKind::radial);
  CHECK(apply_point(second->pattern.transform.m, Vec3(1.0)) == Vec3(0.4));
}

TEST_CASE("patterns: tiles is a checker of (layered) textures, the first tile at value 1", "[lang]") {
  const SceneDesc s = parse_sphere(
      "texture { tiles { texture { pigment { color rgb 1 } } tile2 texture { pigment { color rgb 0.5 } } "
      "texture { pigment { color rgbt 1 } } } }");
  const Material& m = s.materials[s.shapes.spheres.at(0).material];
  CHECK(m.pattern->kind == PatternKind::checker);
  REQUIRE(m.texture_map.size() == 2);
  CHECK(s.texture_pool[m.texture_map[1].texture].layers[0].pigment.color.rgb == Vec3(1.0));
  CHECK(s.texture_pool[m.texture_map[0].texture].layers.size() == 2);
}

TEST_CASE("patterns: interior_texture goes to the texture pool and needs an exterior texture", "[lang]") {
  const SceneDesc s = parse_sphere("texture { pigment { color rgb 1 } } interior_texture { pigment { color rgb <1,0,0> } }");
  const Material& m = s.materials[s.shapes.spheres.at(0).material];
  REQUIRE(m.interior_texture >= 0);
  CHECK(s.texture_pool[m.interior_texture].layers[0].pigment.color.rgb == Vec3(1, 0, 0));
  ParseResult r = parse_scene_text("sphere { 0, 1 interior_texture { pigment { color rgb 1 } } }", "p.scene", ParseOptions{});
  CHECK_THAT(r.diagnostics, Catch::Contains("exterior texture"));
}

TEST_CASE("patterns: finish irid { amount thickness turbulence } and irid_wavelength", "[lang]") {
  ParseResult r = parse_scene_text(
      "global_settings { irid_wavelength <0.25, 0.18, 0.14> } "
      "sphere { 0, 1 finish { irid { 0.4 thickness 0.5 turbulence 0.3 } } }", "p.scene", ParseOptions{});
  INFO(r.diagnostics);
  REQUIRE(r.scene);
  const Finish& f = r.scene->materials[r.scene->shapes.spheres.at(0).material].layers[0].finish;
  CHECK(f.irid == 0.4);
  CHECK(f.irid_thickness == 0.5);
  CHECK(f.irid_turbulence == Approx(0.3));
  CHECK(r.scene->settings.irid_wavelength == Vec3(0.25, 0.18, 0.14));
  CHECK(SceneDesc{}.settings.irid_wavelength == Vec3(0.70, 0.52, 0.48));
}

TEST_CASE("patterns: patterned textures nest 15 deep, one more is an error naming the limit", "[lang]") {
  const auto nested = [](int levels) {
    return "#declare T = texture { pigment { rgb 1 } }\n#for (I, 1, " + std::to_string(levels) +
           ")\n#declare T = texture { gradient x texture_map { [0 T] [1 pigment { rgb 0 }] } }\n#end\n"
           "sphere { 0, 1 texture { T } }\n";
  };
  ParseResult ok = parse_scene_text(nested(15), "n.pov", ParseOptions{});
  INFO(ok.diagnostics);
  CHECK(ok.error_count == 0);
  ParseResult deep = parse_scene_text(nested(16), "n.pov", ParseOptions{});
  CHECK(deep.error_count == 1);
  CHECK(deep.diagnostics.find("n.pov:3:49: error: patterned textures (texture_map, texture lists) nested more "
                              "than 15 deep") != std::string::npos);
}

TEST_CASE("patterns: pigment_pattern keeps its pigment and the pool its map names", "[lang]") {
  const SceneDesc s = parse_sphere(
      "pigment { pigment_pattern { bozo pigment_map { [0 color rgb 1] [1 checker color rgb 0, color rgb <1, 0, 0>] } "
      "scale 2 } color_map { [0 color rgb 0] [1 color rgb <0, 0, 1>] } }");
  const PatternDesc& p = layer(s).pigment.pattern;
  REQUIRE(p.kind == PatternKind::pigment_pattern);
  REQUIRE(p.pigment);
  CHECK(p.pigment->pigment.pattern.kind == PatternKind::bozo);
  REQUIRE(p.pigment->pigment.pigment_map.size() == 2);
  for (const PigmentMapEntry& e : p.pigment->pigment.pigment_map) {
    REQUIRE(e.pigment >= 0);
    CHECK(e.pigment < int(p.pigment->pool.size()));
  }
  CHECK(layer(s).pigment.color_map.size() == 2);
  // In a normal too, with its bump size.
  const SceneDesc n = parse_sphere("normal { pigment_pattern { checker color rgb 1, color rgb 0 } 0.7 }");
  REQUIRE(layer(n).normal);
  CHECK(layer(n).normal->pattern.kind == PatternKind::pigment_pattern);
  CHECK(layer(n).normal->amount == Approx(0.7));
}

TEST_CASE("patterns: material_map needs textures and takes image items", "[lang]") {
  ParseResult r = parse_scene_text("sphere { 0, 1 texture { material_map { png \"missing.png\" } } }", "m.scene",
                                   ParseOptions{});
  CHECK(r.error_count > 0);
  CHECK(r.diagnostics.find("missing.png") != std::string::npos);
}

TEST_CASE("patterns: global_settings reach the pigment inside pigment_pattern", "[lang]") {
  ParseResult r = parse_scene_text(
      "global_settings { noise_generator 1 number_of_waves 4 }\n"
      "sphere { 0, 1 pigment { pigment_pattern { agate pigment_map { [0 bozo] [1 color rgb 1] } } } }",
      "g.scene", ParseOptions{});
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  const PatternDesc& p = layer(*r.scene).pigment.pattern;
  REQUIRE(p.pigment);
  CHECK(p.noise_generator == 1);
  CHECK(p.pigment->pigment.pattern.noise_generator == 1);
  CHECK(p.pigment->pigment.pattern.number_of_waves == 4);
  const int bozo = p.pigment->pigment.pigment_map.at(0).pigment;
  CHECK(p.pigment->pool.at(size_t(bozo)).pattern.noise_generator == 1);
}

TEST_CASE("patterns: slope reads both syntaxes with POV-Ray's derived weights and ranges", "[lang]") {
  const SlopeDesc a = layer(parse_sphere("pigment { slope -z * 2 }")).pigment.pattern.slope;
  CHECK(a.direction == Vec3(0, 0, -1));
  CHECK(a.slope_weight == 1.0);
  CHECK(a.altitude_weight == 0.0);
  CHECK(a.range == 0.0);
  const SlopeDesc b =
      layer(parse_sphere("pigment { slope { -y * 3, 0, 0.5 altitude y, 0.005, 0.4 } }")).pigment.pattern.slope;
  CHECK(b.direction == Vec3(0, -1, 0));
  CHECK(b.range == 0.5);
  CHECK(b.altitude == Vec3(0, 1, 0));
  CHECK(b.altitude_low == 0.005);
  CHECK(b.altitude_range == Approx(0.395));
  CHECK(b.slope_weight == 0.75);
  CHECK(b.altitude_weight == 0.25);
  const SlopeDesc c = layer(parse_sphere("pigment { slope { point_at <1, 2, 3> } }")).pigment.pattern.slope;
  CHECK(c.point_at);
  CHECK(c.direction == Vec3(1, 2, 3));
  ParseResult r = parse_scene_text("sphere { 0, 1 pigment { slope { point_at y altitude x } } }", "p.scene", ParseOptions{});
  CHECK(r.error_count == 1);
  CHECK(r.diagnostics.find("'altitude' cannot be used with 'point_at'") != std::string::npos);
}

TEST_CASE("patterns: the object pattern reads its object and the list inside its braces", "[lang]") {
  const SceneDesc s =
      parse_sphere("pigment { object { box { -1, 1 } color rgb x, color rgb y } scale 2 } finish { phong 1 }");
  const Pigment& p = layer(s).pigment;
  CHECK(p.pattern.kind == PatternKind::object);
  CHECK(p.pattern.object);
  CHECK(p.pattern.frequency == 0.0);
  REQUIRE(p.color_map.size() == 2);
  CHECK(p.color_map[0].color.rgb == Vec3(1, 0, 0));
  CHECK(p.color_map[1].color.rgb == Vec3(0, 1, 0));
  CHECK(layer(s).finish.phong == 1.0);
  const SceneDesc t = parse_sphere("#declare O = sphere { 0, 1 }\npigment { object { O pigment { rgb 1 } pigment { rgb 0 } } }");
  CHECK(layer(t).pigment.pigment_map.size() == 2);
  ParseResult r = parse_scene_text("sphere { 0, 1 pigment { object { rgb 1 } } }", "p.scene", ParseOptions{});
  CHECK(r.error_count == 1);
  CHECK(r.diagnostics.find("expected an object or an object identifier") != std::string::npos);
}

TEST_CASE("finish: diffuse's second value and albedo, as POV-Ray 3.7 reads them", "[lang]") {
  Finish f = layer(parse_sphere("finish { diffuse 0.6, 0.4 }")).finish;
  CHECK(f.diffuse == 0.6);
  CHECK(f.diffuse_back == 0.4);
  f = layer(parse_sphere("finish { diffuse 0.5 0.3 }")).finish;  // the comma is optional
  CHECK(f.diffuse_back == 0.3);
  f = layer(parse_sphere("finish { diffuse albedo 0.5, 0.2 brilliance 3 }")).finish;
  CHECK(f.diffuse == Approx(1.0));  // scaled by (brilliance + 1) / 2 with the final brilliance
  CHECK(f.diffuse_back == Approx(0.4));
  CHECK(f.raw_diffuse == 0.5);
  CHECK(f.raw_diffuse_back == 0.2);
  f = layer(parse_sphere("finish { phong albedo 0.5 phong_size 9 specular albedo 0.5 roughness 0.5 }")).finish;
  CHECK(f.phong == Approx(2.5));
  CHECK(f.specular == Approx(0.5 * 4.0 / (4.0 * (2.0 - 0.5))));
}
