// The syntax of prism { } and text { } (lang/primitives.cpp): what the parser makes of them and
// POV-Ray's warnings and fix-ups.
#include "lang/parser.h"

#include "tests/oracle.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace solidray;

namespace {

ParseResult parse(const std::string& text) {
  return parse_scene_text("#version 3.7;\nglobal_settings { assumed_gamma 1 }\n" + text, "p.scene", ParseOptions{});
}

const Shape& root(const SceneDesc& s, int i) { return s.shapes.shapes.at(s.shapes.roots.at(i)); }

// The glyph shapes of the text at root i (a union holding the union of glyphs).
std::vector<const Glyph*> glyphs(const SceneDesc& s, int i) {
  const Csg& outer = std::get<Csg>(root(s, i).geom);
  REQUIRE(outer.children.size() == 1);
  const Csg& inner = std::get<Csg>(s.shapes.shapes[outer.children[0]].geom);
  std::vector<const Glyph*> out;
  for (int c : inner.children) out.push_back(&std::get<Glyph>(s.shapes.shapes[c].geom));
  return out;
}

}  // namespace

TEST_CASE("prism: sweep and spline keywords, heights sorted, a literal count before a point", "[lang]") {
  ParseResult r = parse("prism { conic_sweep cubic_spline 2, -1, 6 <0,0>, <1,0>, <1,1>, <0,1>, <1,0>, <1,1> open sturm }");
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  const Prism& p = std::get<Prism>(root(*r.scene, 0).geom);
  CHECK(p.sweep == PrismSweep::conic);
  CHECK(p.spline == PrismSpline::cubic);
  CHECK(p.height1 == -1.0);
  CHECK(p.height2 == 2.0);
  CHECK(p.points.size() == 6);
  CHECK(p.open);
}

TEST_CASE("prism: an unclosed linear prism is closed, an unclosed Bezier prism is ignored (warnings)", "[lang]") {
  ParseResult lin = parse("prism { 0, 1, 3, <0,0>, <1,0>, <1,1> }");
  CHECK(lin.error_count == 0);
  CHECK(lin.warning_count == 1);
  CHECK(lin.diagnostics.find("closing it") != std::string::npos);
  const Prism& p = std::get<Prism>(root(*lin.scene, 0).geom);
  REQUIRE(p.points.size() == 4);
  CHECK(p.points[3] == Vec2(0, 0));
  ParseResult bez = parse("prism { bezier_spline 0, 1, 4, <0,0>, <0,1>, <1,1>, <1,0> }");
  CHECK(bez.error_count == 0);
  CHECK(bez.diagnostics.find("POV-Ray ignores it") != std::string::npos);
}

TEST_CASE("text: one glyph per character in a turned union - fonts found with .ttf appended", "[lang]") {
  SOLIDRAY_SKIP_IF(!std::filesystem::exists("/usr/share/povray-3.7/include/timrom.ttf"), "POV-Ray's fonts not found");
  ParseResult r = parse("text { ttf \"timrom\", \"Hi you\", 0.5, <0.1, 0, 0> }\ntext { internal 3 \"A\" -1 0 }");
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  const auto g = glyphs(*r.scene, 0);
  REQUIRE(g.size() == 6);
  CHECK(g[0]->depth == 0.5);
  CHECK(g[2]->shape->outline.pieces.empty());  // the space
  // "A" -1 0: the string is read alone, so -1 is the depth.
  CHECK(glyphs(*r.scene, 1)[0]->depth == -1.0);
  const Shape& inner = r.scene->shapes.shapes[std::get<Csg>(root(*r.scene, 0).geom).children[0]];
  const Vec3 turned = apply_vector(transform_of(r.scene->shapes, inner).m, Vec3(1, 0, 0));
  CHECK(turned.x == Approx(1.0));
  CHECK(turned.y != 0.0);  // 0.001 degrees about each axis
}

TEST_CASE("text: charset ascii replaces non-ASCII bytes by spaces, utf8 decodes them", "[lang]") {
  SOLIDRAY_SKIP_IF(!std::filesystem::exists("/usr/share/povray-3.7/include/timrom.ttf"), "POV-Ray's fonts not found");
  ParseResult ascii = parse("text { ttf \"timrom.ttf\" \"\xC3\xA9\" 1, 0 }");
  CHECK(ascii.error_count == 0);
  CHECK(ascii.warning_count == 1);
  CHECK(glyphs(*ascii.scene, 0).size() == 2);  // two bytes, two spaces
  ParseResult utf8 = parse("global_settings { charset utf8 }\ntext { ttf \"timrom.ttf\" \"\xC3\xA9\" 1, 0 }");
  CHECK(utf8.error_count == 0);
  const auto g = glyphs(*utf8.scene, 0);
  REQUIRE(g.size() == 1);
  CHECK_FALSE(g[0]->shape->outline.pieces.empty());  // é is in timrom's Unicode map
}
