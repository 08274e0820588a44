#include "lang/parser.h"

#include <catch2/catch.hpp>

using namespace solidray;

namespace {

SceneDesc parse_ok(const std::string& text) {
  ParseResult r = parse_scene_text(text, "test.scene", ParseOptions{});
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  REQUIRE(r.scene);
  return *r.scene;
}

}  // namespace

TEST_CASE("parser: camera values are stored raw with has_ flags", "[lang]") {
  SceneDesc s = parse_ok("camera { location <0,2,-5> look_at <0,1,0> angle 45 right x*4/3 }");
  CHECK(s.camera.location == Vec3(0, 2, -5));
  CHECK(s.camera.look_at == Vec3(0, 1, 0));
  CHECK(s.camera.has_look_at);
  CHECK(s.camera.has_angle);
  CHECK(s.camera.angle == 45);
  CHECK(s.camera.has_right);
  CHECK(s.camera.right.x == Approx(4.0 / 3.0));
  CHECK_FALSE(s.camera.has_up);
}

TEST_CASE("parser: POV-Ray 3.7 default camera", "[lang]") {
  SceneDesc s = parse_ok("sphere { 0, 1 }");
  CHECK(s.camera.right == Vec3(1.33, 0, 0));
  CHECK(s.camera.direction == Vec3(0, 0, 1));
  CHECK(s.camera.kind == CameraKind::perspective);
}

TEST_CASE("parser: light source position, colour and spotlight", "[lang]") {
  SceneDesc s = parse_ok(
      "light_source { <1,2,3>, rgb <1,0.5,0.25> }\n"
      "light_source { <0,10,0> color red 1 green 1 spotlight point_at <0,0,0> radius 10 falloff 20 tightness 5 shadowless translate x }");
  REQUIRE(s.lights.size() == 2);
  CHECK(s.lights[0].position == Vec3(1, 2, 3));
  CHECK(s.lights[0].color == Vec3(1, 0.5, 0.25));
  // shadowless after spotlight makes it a fill light, without a cone (povray lights the whole
  // floor then); the cone's numbers stay as they were read.
  CHECK(s.lights[1].kind == LightKind::point);
  CHECK(s.lights[1].color == Vec3(1, 1, 0));
  CHECK(s.lights[1].radius == 10);
  CHECK(s.lights[1].falloff == 20);
  CHECK(s.lights[1].tightness == 5);
  CHECK(s.lights[1].shadowless);
  CHECK(s.lights[1].position == Vec3(1, 10, 0));
  CHECK(s.lights[1].point_at == Vec3(1, 0, 0));
}

TEST_CASE("parser: box corners are sorted per axis, plane normal is normalised", "[lang]") {
  SceneDesc s = parse_ok("box { <1,-1,3>, <-1,2,0> } plane { <0,2,0>, 1 }");
  REQUIRE(s.shapes.roots.size() == 2);
  const Box& b = std::get<Box>(s.shapes.shapes[s.shapes.roots[0]].geom);
  CHECK(b.lo == Vec3(-1, -1, 0));
  CHECK(b.hi == Vec3(1, 2, 3));
  const Plane& p = std::get<Plane>(s.shapes.shapes[s.shapes.roots[1]].geom);
  CHECK(p.normal == Vec3(0, 1, 0));
  CHECK(p.distance == 1);
}

TEST_CASE("parser: finish defaults are POV-Ray 3.7's and pigment defaults to black", "[lang]") {
  SceneDesc s = parse_ok("sphere { 0, 1 }");
  REQUIRE(s.shapes.spheres.size() == 1);  // a top-level plain sphere is kept in compact form
  const Material& m = s.materials[s.shapes.spheres[0].material];
  const Finish& f = m.layers[0].finish;
  CHECK(f.ambient == Vec3(0.1));
  CHECK(f.diffuse == 0.6);
  CHECK(f.phong_size == 40);
  CHECK(f.roughness == 0.05);
  CHECK(m.layers[0].pigment.color.rgb == Vec3(0));
  CHECK(m.interior.ior == 1.0);
}

TEST_CASE("parser: pigment and finish set the object's material", "[lang]") {
  SceneDesc s = parse_ok(
      "sphere { 0, 1 pigment { color rgb <1,0,0> } finish { ambient 0.2 diffuse 0.8 phong 1 phong_size 60 reflection 0.3 } }");
  const Material& m = s.materials[s.shapes.spheres.at(0).material];
  CHECK(m.layers[0].pigment.color.rgb == Vec3(1, 0, 0));
  CHECK(m.layers[0].finish.ambient == Vec3(0.2));
  CHECK(m.layers[0].finish.diffuse == 0.8);
  CHECK(m.layers[0].finish.phong == 1);
  CHECK(m.layers[0].finish.phong_size == 60);
  CHECK(m.layers[0].finish.reflection_max == Vec3(0.3));
  CHECK(m.layers[0].finish.reflection_min == Vec3(0.3));
}

TEST_CASE("parser: CSG children inherit the parent's texture unless they have their own", "[lang]") {
  SceneDesc s = parse_ok(
      "difference { box { -1, 1 } sphere { 0, 1.2 pigment { rgb <0,0,1> } } pigment { rgb <1,0,0> } translate y }");
  REQUIRE(s.shapes.roots.size() == 1);
  const Shape& root = s.shapes.shapes[s.shapes.roots[0]];
  const Csg& c = std::get<Csg>(root.geom);
  CHECK(c.op == CsgOp::difference_op);
  REQUIRE(c.children.size() == 2);
  const Shape& box = s.shapes.shapes[c.children[0]];
  const Shape& sph = s.shapes.shapes[c.children[1]];
  CHECK(s.materials[box.material].layers[0].pigment.color.rgb == Vec3(1, 0, 0));
  CHECK(s.materials[sph.material].layers[0].pigment.color.rgb == Vec3(0, 0, 1));
  // The CSG node keeps its own transform; children keep theirs (identity).
  CHECK(apply_point(transform_of(s.shapes, root).m, Vec3(0)) == Vec3(0, 1, 0));
  CHECK(is_identity(transform_of(s.shapes, box)));
}

TEST_CASE("parser: declared objects, colours and textures are used by name", "[lang]") {
  SceneDesc s = parse_ok(
      "#declare Red = rgb <1,0,0>;\n"
      "#declare T = texture { pigment { color Red } finish { phong 0.5 } }\n"
      "#declare Ball = sphere { <0,1,0>, 0.5 texture { T } }\n"
      "object { Ball translate <2,0,0> }\n"
      "object { Ball scale 2 no_shadow }\n");
  // Top-level plain spheres are kept in compact form, their transforms folded in.
  REQUIRE(s.shapes.spheres.size() == 2);
  const SphereObject& a = s.shapes.spheres[0];
  const SphereObject& b = s.shapes.spheres[1];
  CHECK(a.sphere.center == Vec3(2, 1, 0));
  CHECK(a.sphere.radius == 0.5);
  CHECK(b.sphere.center == Vec3(0, 2, 0));
  CHECK(b.sphere.radius == 1.0);
  CHECK((b.flags & kNoShadow) != 0);
  CHECK(a.material == b.material);
  CHECK(s.materials[a.material].layers[0].finish.phong == 0.5);
}

TEST_CASE("parser: transforms compose in written order", "[lang]") {
  SceneDesc s = parse_ok("box { 0, 1 translate <1,0,0> rotate <0,0,90> scale 2 }");
  const Shape& sh = s.shapes.shapes[s.shapes.roots[0]];
  Vec3 p = apply_point(transform_of(s.shapes, sh).m, Vec3(0));
  CHECK(p.x == Approx(0).margin(1e-12));
  CHECK(p.y == Approx(2));
}

TEST_CASE("parser: global settings, background and version", "[lang]") {
  SceneDesc s = parse_ok(
      "#version 3.7;\n global_settings { assumed_gamma 2.2 max_trace_level 10 adc_bailout 0.01 ambient_light rgb 0.5 }\n"
      "background { color rgb <0.1,0.2,0.3> }");
  CHECK(s.version == Approx(3.7));
  CHECK(s.settings.assumed_gamma == 2.2);
  CHECK(s.settings.has_assumed_gamma);
  CHECK(s.settings.max_trace_level == 10);
  CHECK(s.settings.adc_bailout == 0.01);
  CHECK(s.settings.ambient_light == Vec3(0.5));
  CHECK(s.background.rgb == Vec3(0.1, 0.2, 0.3));
  CHECK(s.background.transmit == 0);
}

TEST_CASE("parser: missing assumed_gamma in a 3.7 scene warns and means 1.0", "[lang]") {
  ParseResult r = parse_scene_text("#version 3.7;\nsphere{0,1}", "g.scene", ParseOptions{});
  REQUIRE(r.scene);
  CHECK(r.warning_count == 1);
  CHECK(r.diagnostics.find("assumed_gamma") != std::string::npos);
  CHECK(r.scene->settings.assumed_gamma == 1.0);
  CHECK_FALSE(r.scene->settings.has_assumed_gamma);
}

TEST_CASE("parser: colour forms rgb rgbf rgbt rgbft and component keywords", "[lang]") {
  SceneDesc s = parse_ok(
      "sphere{0,1 pigment{rgbf <1,0,0,0.5>}} sphere{0,1 pigment{rgbt <0,1,0,0.25>}}"
      "sphere{0,1 pigment{rgbft <0,0,1,0.1,0.2>}} sphere{0,1 pigment{color red 0.5 filter 0.3 transmit 0.1}}"
      "sphere{0,1 pigment{rgb 1}}");
  auto col = [&](int i) { return s.materials[s.shapes.spheres.at(i).material].layers[0].pigment.color; };
  CHECK(col(0).filter == 0.5);
  CHECK(col(1).transmit == 0.25);
  CHECK(col(2).filter == 0.1);
  CHECK(col(2).transmit == 0.2);
  CHECK(col(3).rgb == Vec3(0.5, 0, 0));
  CHECK(col(3).filter == 0.3);
  CHECK(col(3).transmit == 0.1);
  CHECK(col(4).rgb == Vec3(1));
}

TEST_CASE("parser: interior and finish block reflection", "[lang]") {
  SceneDesc s = parse_ok(
      "sphere{0,1 interior { ior 1.5 fade_distance 2 fade_power 1 fade_color rgb <1,0,0> }"
      " finish { reflection { 0.1, 0.9 fresnel on falloff 2 exponent 0.5 metallic 0.3 } conserve_energy metallic brilliance 2 specular 0.4 roughness 0.01 emission 0.2 } }");
  const Material& m = s.materials[s.shapes.spheres.at(0).material];
  CHECK(m.interior.ior == 1.5);
  CHECK(m.interior.fade_distance == 2);
  CHECK(m.interior.fade_color == Vec3(1, 0, 0));
  const Finish& f = m.layers[0].finish;
  CHECK(f.reflection_min == Vec3(0.1));
  CHECK(f.reflection_max == Vec3(0.9));
  CHECK(f.fresnel);
  CHECK(f.reflection_falloff == 2);
  CHECK(f.reflection_exponent == 0.5);
  CHECK(f.reflection_metallic == 0.3);
  CHECK(f.conserve_energy);
  CHECK(f.metallic == 1.0);
  CHECK(f.brilliance == 2);
  CHECK(f.specular == 0.4);
  CHECK(f.roughness == 0.01);
  CHECK(f.emission == Vec3(0.2));
}
