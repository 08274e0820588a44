#include "lang/parser.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace solidray;

namespace {

SceneDesc parse_ok(const std::string& text) {
  ParseResult r = parse_scene_text(text, "o.scene", ParseOptions{});
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  REQUIRE(r.scene);
  return *r.scene;
}

const Shape& root(const SceneDesc& s, int i) { return s.shapes.shapes.at(s.shapes.roots.at(i)); }
// Top-level plain spheres are kept in compact form, in ShapeSet::spheres.
const SphereObject& top_sphere(const SceneDesc& s, int i) { return s.shapes.spheres.at(i); }

}  // namespace

TEST_CASE("objects: flags and inverse", "[lang]") {
  SceneDesc s = parse_ok("sphere { 0, 1 no_shadow no_image no_reflection hollow inverse }\nsphere { 0, 1 hollow off }");
  const Shape& a = root(s, 0);
  CHECK(a.flags == (kNoShadow | kNoImage | kNoReflection | kHollow));
  CHECK(a.inverse);
  CHECK(s.shapes.roots.size() == 1);  // the second is a plain sphere
  CHECK(top_sphere(s, 0).flags == 0);
}

TEST_CASE("objects: clipped_by shapes are stored in the owner's object space", "[lang]") {
  SceneDesc s = parse_ok("sphere { 0, 1 translate <5,0,0> clipped_by { box { -1, 1 } } translate <0,2,0> }");
  const Shape& sph = root(s, 0);
  REQUIRE(sph.clipped_by.size() == 1);
  const Shape& clip = s.shapes.shapes[sph.clipped_by[0]];
  CHECK(std::holds_alternative<Box>(clip.geom));
  // The clip box sits at the world origin before the later translate: owner o clip = translate(0,2,0).
  Vec3 world = apply_point(transform_of(s.shapes, sph).m, apply_point(transform_of(s.shapes, clip).m, Vec3(0)));
  CHECK(world.x == Approx(0).margin(1e-12));
  CHECK(world.y == Approx(2));
  CHECK(std::find(s.shapes.roots.begin(), s.shapes.roots.end(), sph.clipped_by[0]) == s.shapes.roots.end());
}

TEST_CASE("objects: a light inside a union moves with it", "[lang]") {
  SceneDesc s = parse_ok("union { sphere { 0, 1 } light_source { <0,1,0>, rgb 1 } translate <3,0,0> }\n"
                         "#declare L = light_source { <1,1,1> color rgb <1,0,0> }\nobject { L translate y }");
  REQUIRE(s.lights.size() == 2);
  CHECK(s.lights[0].position == Vec3(3, 1, 0));
  CHECK(s.lights[1].position == Vec3(1, 2, 1));
  CHECK(s.lights[1].color == Vec3(1, 0, 0));
  const Csg& c = std::get<Csg>(root(s, 0).geom);
  CHECK(c.children.size() == 1);  // the light is not a shape
}

TEST_CASE("objects: a light_group's lights light only its objects - global_lights, nesting, transforms", "[lang]") {
  SceneDesc s = parse_ok(
      "light_source { <0,9,0>, rgb 1 }\n"
      "light_group { light_source { <1,0,0>, rgb 1 } sphere { 0, 1 } translate <0,0,5> }\n"
      "light_group { light_source { <2,0,0>, rgb 1 } box { 0, 1 } global_lights\n"
      "  light_group { light_source { <3,0,0>, rgb 1 } sphere { 4*x, 1 } } }\n"
      "sphere { -4*x, 1 }");
  REQUIRE(s.lights.size() == 4);
  CHECK(s.lights[0].group == 0);
  CHECK(s.lights[1].group == 1);
  CHECK(s.lights[1].position == Vec3(1, 0, 5));  // moved with its group
  CHECK(s.lights[2].group == 2);
  CHECK(s.lights[3].group == 3);
  auto material_of_leaf = [&](int root_index, int child) {
    const Shape& g = root(s, root_index);
    const auto& kids = std::get<Csg>(g.geom).children;
    return s.materials[s.shapes.shapes[kids.at(child)].material];
  };
  const Material& in_first = material_of_leaf(0, 0);
  CHECK(in_first.light_group == 1);
  CHECK_FALSE(in_first.global_lights);
  const Material& in_second = material_of_leaf(1, 0);
  CHECK(in_second.light_group == 2);
  CHECK(in_second.global_lights);
  // The inner group's sphere: the inner group's lights only, the outermost group's global_lights.
  const Shape& inner = s.shapes.shapes[std::get<Csg>(root(s, 1).geom).children.at(1)];
  const Material& nested = s.materials[s.shapes.shapes[std::get<Csg>(inner.geom).children.at(0)].material];
  CHECK(nested.light_group == 3);
  CHECK(nested.global_lights);
  const Material& outside = s.materials[top_sphere(s, 0).material];
  CHECK(outside.light_group == 0);
  CHECK(outside.global_lights);

  ParseResult lonely = parse_scene_text("light_group { sphere { 0, 1 } }", "o.scene", ParseOptions{});
  CHECK(lonely.error_count == 0);
  CHECK_THAT(lonely.diagnostics, Catch::Contains("no light_source in this light_group"));
  ParseResult bad = parse_scene_text("light_group { sphere { 0, 1 } pigment { rgb 1 } }", "o.scene", ParseOptions{});
  CHECK_THAT(bad.diagnostics, Catch::Contains("o.scene:1:31: error: unexpected 'pigment' in 'light_group'"));
}

TEST_CASE("materials: reflection { min max } without a comma - a colour from an array makes a pigment", "[lang]") {
  SceneDesc s = parse_ok("sphere { 0, 1 finish { reflection { 0.1 0.8 fresnel } } }\n"
                         "#declare C = array[2] { rgb <1,0,0>, rgb <0,1,0> }\n"
                         "#macro Pick(A) #if (1) A[1] #end #end\n"
                         "sphere { 0, 1 pigment { Pick(C)*0.5 } }");
  const Finish& f = s.materials[top_sphere(s, 0).material].layers[0].finish;
  CHECK(f.reflection_min == Vec3(0.1));
  CHECK(f.reflection_max == Vec3(0.8));
  CHECK(s.materials[top_sphere(s, 1).material].layers[0].pigment.color.rgb == Vec3(0, 0.5, 0));
}

TEST_CASE("materials: a declared finish starts from the #default finish, as POV-Ray's does", "[lang]") {
  SceneDesc s = parse_ok("#default { finish { ambient 0 phong 0.5 } }\n#declare F = finish { diffuse 0.7 }\n"
                         "sphere { 0, 1 texture { pigment { rgb 1 } finish { F } } }");
  const Finish& f = s.materials[top_sphere(s, 0).material].layers[0].finish;
  CHECK(f.ambient == Vec3(0.0));
  CHECK(f.phong == 0.5);
  CHECK(f.diffuse == 0.7);
}

TEST_CASE("mesh2: a face's texture indices are floats - a vector expression after a face is the next face", "[lang]") {
  SceneDesc s = parse_ok("#declare F1 = <0,1,2>; #declare F2 = <0,2,3>; #declare A = 0;\n"
                         "mesh2 { vertex_vectors { 4, <0,0,0>, <1,0,0>, <1,1,0>, <0,1,0> }\n"
                         "  texture_list { 1, texture { pigment { rgb 1 } } }\n"
                         "  face_indices { 3, F1+A, F2+A, <0,1,3>, A } }");
  const Mesh& m = std::get<Mesh>(root(s, 0).geom);
  REQUIRE(m.faces.size() == 3);
  CHECK(m.faces[1].v[2] == 3);
  CHECK(m.faces[2].v[2] == 3);
  REQUIRE(m.face_textures.size() == 3);
  CHECK(m.face_textures[0] == std::array<int, 3>{-1, -1, -1});
  CHECK(m.face_textures[2] == std::array<int, 3>{0, -1, -1});
}

TEST_CASE("mesh2: a texture index past the texture_list is an error, as in POV-Ray", "[lang]") {
  const ParseResult r = parse_scene_text(
      "mesh2 { vertex_vectors { 3, <0,0,0>, <1,0,0>, <1,1,0> }\n"
      "  texture_list { 1, texture { pigment { rgb 1 } } }\n"
      "  face_indices { 1, <0,1,2>, 0, 1, 2 } }\n",
      "t.scene", ParseOptions{});
  CHECK(r.diagnostics.find("t.scene:3:33: error: texture index 1 is out of range in 'mesh2'") != std::string::npos);
}

TEST_CASE("mesh textures: per-triangle and per-corner textures index the mesh's texture list", "[lang]") {
  SceneDesc s = parse_ok(
      "#declare R = texture { pigment { rgb x } } #declare G = texture { pigment { rgb y } }\n"
      "mesh { triangle { 0, x, y texture { R } } triangle { x, y, z texture_list { G, R, G } } triangle { 0, y, z } }\n"
      "blob { sphere { 0, 1, 1 pigment { rgb x } translate x } sphere { y, 1, 1 } }");
  const Mesh& m = std::get<Mesh>(root(s, 0).geom);
  REQUIRE(m.face_textures.size() == 3);
  CHECK(m.face_textures[0] == std::array<int, 3>{0, -1, -1});
  CHECK(m.face_textures[1] == std::array<int, 3>{1, 0, 1});
  CHECK(m.face_textures[2] == std::array<int, 3>{-1, -1, -1});
  REQUIRE(s.part_materials.size() == 2);
  CHECK(s.part_materials[0].materials.size() == 2);
  // The blob: a material for its first component, the blob's own for the second.
  REQUIRE(s.part_materials[1].materials.size() == 2);
  CHECK(s.part_materials[1].materials[0] >= 0);
  CHECK(s.part_materials[1].materials[1] == kNoMaterial);
}

TEST_CASE("objects: transform blocks, identifiers, inverse and matrix", "[lang]") {
  SceneDesc s = parse_ok("#declare T = transform { scale 2 translate x }\n"
                         "box { 0, 1 transform T }\n"
                         "box { 0, 1 transform { T inverse } }\n"
                         "box { 0, 1 matrix <1,0,0, 0,1,0, 0,0,1, 4,5,6> }\n"
                         "sphere { 0, 1 transform T }");
  CHECK(apply_point(transform_of(s.shapes, root(s, 0)).m, Vec3(1, 0, 0)) == Vec3(3, 0, 0));
  Vec3 back = apply_point(transform_of(s.shapes, root(s, 1)).m, Vec3(3, 0, 0));
  CHECK(back.x == Approx(1));
  CHECK(apply_point(transform_of(s.shapes, root(s, 2)).m, Vec3(0)) == Vec3(4, 5, 6));
  // A top-level sphere has its similarity transform folded into centre and radius.
  CHECK(top_sphere(s, 0).sphere.center == Vec3(1, 0, 0));
  CHECK(top_sphere(s, 0).sphere.radius == 2.0);
}

TEST_CASE("objects: material blocks and layered textures (later layer on top)", "[lang]") {
  SceneDesc s = parse_ok("#declare M = material { texture { pigment { rgb x } } interior { ior 1.33 } }\n"
                         "sphere { 0, 1 material { M } }\n"
                         "sphere { 0, 1 texture { pigment { rgb y } } texture { pigment { rgbt <0,0,1,0.5> } } }");
  const Material& m = s.materials[top_sphere(s, 0).material];
  CHECK(m.layers[0].pigment.color.rgb == Vec3(1, 0, 0));
  CHECK(m.interior.ior == 1.33);
  const Material& l = s.materials[top_sphere(s, 1).material];
  REQUIRE(l.layers.size() == 2);
  CHECK(l.layers[0].pigment.color.rgb == Vec3(0, 0, 1));
  CHECK(l.layers[1].pigment.color.rgb == Vec3(0, 1, 0));
}

TEST_CASE("objects: object { CSG } re-textures children without their own texture", "[lang]") {
  SceneDesc s = parse_ok("#declare U = union { sphere { 0, 1 } sphere { x, 1 pigment { rgb z } } }\n"
                         "object { U pigment { rgb x } }");
  const Csg& c = std::get<Csg>(root(s, 0).geom);
  CHECK(s.materials[s.shapes.shapes[c.children[0]].material].layers[0].pigment.color.rgb == Vec3(1, 0, 0));
  CHECK(s.materials[s.shapes.shapes[c.children[1]].material].layers[0].pigment.color.rgb == Vec3(0, 0, 1));
}

TEST_CASE("objects: interior is inherited by CSG children", "[lang]") {
  SceneDesc s = parse_ok("merge { sphere { 0, 1 } sphere { x, 1 } interior { ior 1.5 } }");
  const Csg& c = std::get<Csg>(root(s, 0).geom);
  CHECK(c.op == CsgOp::merge_op);
  CHECK(s.materials[s.shapes.shapes[c.children[1]].material].interior.ior == 1.5);
}

TEST_CASE("sky_sphere: a declared sky_sphere is placed by name and can be modified", "[lang]") {
  SceneDesc s = parse_ok(
      "#declare Sky = sky_sphere { pigment { rgb <0.2, 0.3, 0.9> } emission 0.5 }\n"
      "sky_sphere { Sky rotate x*10 }\nsphere { 0, 1 }");
  REQUIRE(s.sky_sphere);
  REQUIRE(s.sky_sphere->pigments.size() == 1);
  CHECK(s.sky_sphere->pigments[0].color.rgb == Vec3(0.2, 0.3, 0.9));
  CHECK(s.sky_sphere->emission == Vec3(0.5));
  // skies.inc's S_Cloud1 (a gradient with a pigment_map) loads and places.
  SceneDesc c = parse_ok("#include \"colors.inc\"\n#include \"skies.inc\"\nsky_sphere { S_Cloud1 }\nsphere { 0, 1 }");
  CHECK(c.sky_sphere);
  ParseResult bad = parse_scene_text("#declare F = finish { phong 1 }\nsky_sphere { F }", "o.scene", ParseOptions{});
  CHECK(bad.diagnostics.find("expected a sky_sphere identifier in 'sky_sphere', found a finish") != std::string::npos);
}

TEST_CASE("camera: every item, orthographic and transforms", "[lang]") {
  SceneDesc s = parse_ok("camera { orthographic location <1,2,3> direction <0,0,2> up <0,2,0> right <3,0,0> sky <0,0,1> "
                         "look_at <0,0,0> rotate <0,90,0> }");
  const CameraDesc& c = s.camera;
  CHECK(c.kind == CameraKind::orthographic);
  CHECK(c.direction == Vec3(0, 0, 2));
  CHECK(c.up == Vec3(0, 2, 0));
  CHECK(c.has_up);
  CHECK(c.sky == Vec3(0, 0, 1));
  Vec3 r = apply_vector(c.transform.m, Vec3(1, 0, 0));
  CHECK(r.z == Approx(-1));
}

TEST_CASE("scoping: #local in an include file stays there, #declare is global", "[lang]") {
  const auto dir = std::filesystem::temp_directory_path() / "solidray_lang_scope";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "part.inc") << "#local Hidden = 1;\n#declare Shown = 2;\n";
  std::ofstream(dir / "main.scene") << "#include \"part.inc\"\n#ifdef (Hidden) #debug \"leak\" #end\n#debug str(Shown,0,0)\n";
  ParseResult r = parse_scene_file((dir / "main.scene").string(), ParseOptions{});
  INFO(r.diagnostics);
  CHECK(r.error_count == 0);
  CHECK(r.messages == "2");
}

TEST_CASE("warnings: scale by zero and ignored features carry locations", "[lang]") {
  ParseResult r = parse_scene_text("sphere { 0, 1 scale <1,0,1> cutaway_textures }", "w.scene", ParseOptions{});
  CHECK(r.error_count == 0);
  CHECK(r.diagnostics.find("w.scene:1:21: warning: scale by 0") != std::string::npos);
  CHECK(r.diagnostics.find("w.scene:1:29: warning: 'cutaway_textures' is ignored") != std::string::npos);
}

TEST_CASE("transform blocks run directives and macro calls inside them", "[lang]") {
  SceneDesc s = parse_ok("#macro Up() translate y #end\n"
                         "#declare T = transform { #if (1) translate x #else scale 2 #end Up() }\n"
                         "sphere { 0, 1 transform { T } }\n");
  CHECK(top_sphere(s, 0).sphere.center == Vec3(1, 1, 0));
}

TEST_CASE("unsupported: declaring is fine, using reports the feature and where it was written", "[lang]") {
  ParseResult ok = parse_scene_text("#declare N = normal { bumps 0.5 }\n#declare F = function(x) { x * 2 }\nsphere{0,1}",
                                    "u.scene", ParseOptions{});
  CHECK(ok.error_count == 0);
  ParseResult bad = parse_scene_text("#declare N = normal { pavement 0.5 }\nsphere { 0, 1 normal { N } }", "u.scene", ParseOptions{});
  CHECK(bad.diagnostics.find("u.scene:2:1: error: normal pattern 'pavement' (u.scene:1) is not supported by solidray yet") !=
        std::string::npos);
}

TEST_CASE("objects: array elements as objects, optional commas in initialisers, old 'default'", "[lang]") {
  SceneDesc s = parse_ok("default { finish { ambient 0.4 } }\n"
                         "#declare Parts = array[2] { sphere { 0, 1 } box { 0, 1 } }\n"
                         "#declare Names = array[3] { \"a\" \"b\", \"c\" }\n"
                         "object { Parts[1] translate y }");
  const Shape& b = root(s, 0);
  CHECK(std::holds_alternative<Box>(b.geom));
  CHECK(s.materials[b.material].layers[0].finish.ambient == Vec3(0.4));
}

TEST_CASE("objects: a texture changed after an object used it makes a new material", "[lang]") {
  // Objects go into the scene as they are parsed; the second sphere copies T after the first
  // one has made T's material, and must not get that material.
  SceneDesc s = parse_ok(
      "#declare T = texture { pigment { rgb 1 } }\n"
      "sphere { 0, 1 texture { T } }\n"
      "sphere { 0, 1 texture { T pigment { rgb <1,0,0> } } }\n"
      "sphere { 0, 1 texture { T } }\n");
  const SphereObject& a = top_sphere(s, 0);
  const SphereObject& b = top_sphere(s, 1);
  CHECK(a.material != b.material);
  CHECK(top_sphere(s, 2).material == a.material);
  CHECK(s.materials[b.material].layers[0].pigment.color.rgb == Vec3(1, 0, 0));
  CHECK(s.materials[a.material].layers[0].pigment.color.rgb == Vec3(1, 1, 1));
}

TEST_CASE("objects: lights and shapes are in the scene in the order written", "[lang]") {
  SceneDesc s = parse_ok(
      "light_source { <1,2,3>, rgb 1 }\n"
      "union { sphere { 0, 1 } light_source { <0,1,0>, rgb 1 } translate <5,0,0> }\n"
      "box { 0, 1 }\n");
  REQUIRE(s.lights.size() == 2);
  CHECK(s.lights[0].position == Vec3(1, 2, 3));
  CHECK(s.lights[1].position == Vec3(5, 1, 0));
  REQUIRE(s.shapes.roots.size() == 2);
  CHECK(std::holds_alternative<Csg>(root(s, 0).geom));
  CHECK(std::holds_alternative<Box>(root(s, 1).geom));
}

TEST_CASE("objects: quartic, cubic, poly and polynomial read POV-Ray's coefficient order", "[lang]") {
  SceneDesc s = parse_ok(
      "quartic { <1,0,0,0,2,0,0,2,0,-2.5, 0,0,0,0,0,0,0,0,0,0, 1,0,0,2,0,0.5,0,0,0,0, 1,0,-2.5,0,0.25> sturm }\n"
      "polynomial { 4, xyz(4,0,0):1, xyz(2,2,0):2, xyz(2,0,2):2, xyz(2,0,0):-2.5, xyz(0,4,0):1, xyz(0,2,2):2,\n"
      "  xyz(0,2,0):0.5, xyz(0,0,4):1, xyz(0,0,2):-2.5, xyz(0,0,0):0.25 }\n"
      "cubic { <0,0,0,0,0,0,0,0,0,1, 0,0,0,0,0,0,1,1,0,0,> }\n"
      "poly { 2, <1,0,0,0,1,0,0,1,0,-1> }\n");
  REQUIRE(s.shapes.roots.size() == 4);
  const auto& a = std::get<Polynomial>(root(s, 0).geom);
  const auto& b = std::get<Polynomial>(root(s, 1).geom);
  CHECK(a.order == 4);
  CHECK(a.coeffs == b.coeffs);
  CHECK(std::get<Polynomial>(root(s, 2).geom).coeffs.size() == 20);
  CHECK(std::get<Polynomial>(root(s, 3).geom).order == 2);
}

TEST_CASE("objects: polynomial errors and orders beyond 15", "[lang]") {
  ParseResult r = parse_scene_text("quartic { <1, 2, 3> }\n", "o.scene", ParseOptions{});
  CHECK(r.error_count == 1);
  CHECK(r.diagnostics.find("'quartic' of order 4 needs 35 coefficients, found 3") != std::string::npos);
  r = parse_scene_text("polynomial { 2, xyz(3,0,0):1 }\n", "o.scene", ParseOptions{});
  CHECK(r.diagnostics.find("beyond the order 2") != std::string::npos);
  // Orders 5 to 15 render (shapesq.inc's Glob_5 is one).
  auto poly_of_order = [](int order) {
    std::string s = "#declare P = poly { " + std::to_string(order) + ", <";
    for (int i = 0; i < polynomial_terms(order); i++) s += i ? ",0" : "1";
    return s + "> }\n";
  };
  r = parse_scene_text(poly_of_order(5) + "object { P }\n", "o.scene", ParseOptions{});
  CHECK(r.error_count == 0);
  r = parse_scene_text(poly_of_order(15) + "object { P }\n", "o.scene", ParseOptions{});
  CHECK(r.error_count == 0);
  // Beyond, up to POV-Ray's 35, a declared poly loads; using it says it is not supported.
  r = parse_scene_text(poly_of_order(16), "o.scene", ParseOptions{});
  CHECK(r.error_count == 0);
  r = parse_scene_text(poly_of_order(16) + "object { P }\n", "o.scene", ParseOptions{});
  CHECK(r.error_count == 1);
  CHECK(r.diagnostics.find("order 16 'poly'") != std::string::npos);
  CHECK(r.diagnostics.find("is not supported by solidray yet") != std::string::npos);
}

TEST_CASE("objects: looks_like moves with the light and casts no shadow", "[lang]") {
  SceneDesc s = parse_ok(
      "light_source { <1,2,3>, rgb 1 looks_like { sphere { 0, 0.5 } translate <0,1,0> } translate <10,0,0> }\n");
  REQUIRE(s.lights.size() == 1);
  CHECK(s.lights[0].position == Vec3(11, 2, 3));
  REQUIRE(s.shapes.roots.size() == 1);
  const Shape& looks = root(s, 0);
  CHECK((looks.flags & kNoShadow) != 0);
  CHECK(apply_point(transform_of(s.shapes, looks).m, Vec3(0)) == Vec3(11, 3, 3));
}

TEST_CASE("objects: directives inside a transform block (transforms.inc's Align_Trans)", "[lang]") {
  SceneDesc s = parse_ok("#declare A = -x;\n"
                         "#declare T = transform { #if (A.x < -0.5) translate x #end #if (0) scale 2 #end translate y }\n"
                         "box { 0, 1 transform T }");
  const Vec3 p = apply_point(transform_of(s.shapes, root(s, 0)).m, Vec3(0));
  CHECK(p == Vec3(1, 1, 0));
}

TEST_CASE("objects: blob components, strengths and their modifiers", "[lang]") {
  SceneDesc s = parse_ok(
      "blob { threshold 0.4\n"
      "  sphere { <1,0,0>, 2, strength -1.5 translate y }\n"
      "  sphere { 0, 1, 2 scale <1,2,1> }\n"
      "  cylinder { 0, 2*y, 0.5, 1 rotate 90*z }\n"
      "  component 3, 0.5, <0,0,1>\n"
      "  sturm hierarchy off\n"
      "  pigment { rgb 1 } }\n");
  const Blob& b = std::get<Blob>(root(s, 0).geom);
  CHECK(b.threshold == 0.4);
  CHECK_FALSE(b.hierarchy);
  REQUIRE(b.components.size() == 4);
  CHECK(b.components[0].strength == -1.5);
  CHECK(b.components[0].center == Vec3(1, 1, 0));  // moved as a sphere
  CHECK_FALSE(b.components[0].has_transform);
  CHECK(b.components[1].has_transform);  // an uneven scale makes an ellipsoid
  CHECK(b.components[2].kind == BlobKind::cylinder);
  CHECK(b.components[2].has_transform);
  CHECK(b.components[3].strength == 3);
  CHECK(b.components[3].radius == 0.5);
  CHECK(b.components[3].center == Vec3(0, 0, 1));
}

TEST_CASE("objects: julia_fractal parameters as POV-Ray reads them", "[lang]") {
  SceneDesc s = parse_ok(
      "julia_fractal { <0.1, 0.2, 0.3, 0.4> hypercomplex pwr(2, 0.5) max_iteration 5.7 precision 0.5\n"
      "  slice <0, 0, 3, 4>, 0.2 }\n"
      "julia_fractal { <0.1, 0.2, 0.3, 0.4> cube }\n");
  const JuliaFractal& a = std::get<JuliaFractal>(root(s, 0).geom);
  CHECK(a.julia == Vec4(0.1, 0.2, 0.3, 0.4));
  CHECK(a.algebra == FractalAlgebra::hypercomplex);
  CHECK(a.function == FractalFunction::pwr);
  CHECK(a.exponent == Vec2(2, 0.5));
  CHECK(a.max_iteration == 5);   // floor
  CHECK(a.precision == 1.0);     // precision below 1 is 1, and the step is its reciprocal
  CHECK(a.slice == Vec4(0, 0, 0.6, 0.8));  // normalised
  CHECK(a.slice_distance == 0.2);
  const JuliaFractal& b = std::get<JuliaFractal>(root(s, 1).geom);
  CHECK(b.algebra == FractalAlgebra::quaternion);
  CHECK(b.function == FractalFunction::cube);
  CHECK(b.max_iteration == 20);
  CHECK(b.precision == 1.0 / 20.0);
}

TEST_CASE("objects: bicubic_patch parameters, types and the old numeric form", "[lang]") {
  const std::string points =
      "<0,0,0>, <1,0,0>, <2,0,0>, <3,0,0>, <0,1,0>, <1,1,1>, <2,1,0>, <3,1,0>, "
      "<0,2,0>, <1,2,0>, <2,2,1>, <3,2,0>, <0,3,0>, <1,3,0>, <2,3,0>, <3,3,0>";
  SceneDesc s = parse_ok("bicubic_patch { type 1 flatness 0.05 u_steps 3 v_steps 2 " + points + " }\n");
  const BicubicPatch& b = std::get<BicubicPatch>(root(s, 0).geom);
  CHECK(b.type == 1);
  CHECK(b.flatness == 0.05);
  CHECK(b.u_steps == 3);
  CHECK(b.v_steps == 2);
  CHECK(b.points[1][1] == Vec3(1, 1, 1));
  CHECK(b.points[3][3] == Vec3(3, 3, 0));
  // Type 2 and 3 are gone (type 1 with a warning); the old form lists type [flatness] u v.
  ParseResult r = parse_scene_text("bicubic_patch { type 3 " + points + " }\nbicubic_patch { 1, 4, 4, " + points + " }\n",
                                   "o.scene", ParseOptions{});
  CHECK(r.error_count == 0);
  CHECK(r.diagnostics.find("patch type 3 is no longer supported; using type 1") != std::string::npos);
  CHECK(r.diagnostics.find("should use keywords for the parameters of 'bicubic_patch'") != std::string::npos);
  REQUIRE(r.scene);
  const BicubicPatch& old = std::get<BicubicPatch>(r.scene->shapes.shapes.at(r.scene->shapes.roots.at(1)).geom);
  CHECK(old.u_steps == 4);
  CHECK(old.flatness == 0.1);
}

// As camera/mesh_camera/meshcam_persp_demo.pov places its lens: a declared mesh, then a macro
// that expands to a transform block.
TEST_CASE("objects: a mesh_camera's declared mesh takes transforms from a macro", "[lang]") {
  SceneDesc s = parse_ok(
      "#macro Place(A) transform { translate A } #end\n"
      "#declare M = mesh { triangle { <0, 0, 0>, <1, 0, 0>, <0, 1, 0> } }\n"
      "camera { mesh_camera { 1 0 mesh { M Place(<2, 3, 4>) } } }\n");
  REQUIRE(s.camera.mesh_camera);
  REQUIRE(s.camera.mesh_camera->meshes.size() == 1);
  const Vec3 moved = apply_point(s.camera.mesh_camera->meshes[0].transform.m, Vec3(0.0));
  CHECK(moved == Vec3(2, 3, 4));
}

TEST_CASE("objects: a light's type is the last of spotlight, cylinder and shadowless, as in POV-Ray", "[lang]") {
  SceneDesc s = parse_ok(
      "light_source { <0,5,0>, rgb 1 shadowless spotlight point_at 0 }\n"
      "light_source { <0,5,0>, rgb 1 cylinder shadowless }\n");
  REQUIRE(s.lights.size() == 2);
  CHECK(s.lights[0].kind == LightKind::spotlight);
  CHECK_FALSE(s.lights[0].shadowless);
  CHECK(s.lights[1].kind == LightKind::point);
  CHECK(s.lights[1].shadowless);
  // A fill light has no cone, so the cone's keywords are errors after shadowless, as in povray.
  ParseResult r = parse_scene_text("light_source { <0,5,0>, rgb 1 spotlight shadowless radius 10 }", "o.scene",
                                   ParseOptions{});
  CHECK(r.error_count == 1);
  CHECK_THAT(r.diagnostics, Catch::Contains("o.scene:1:52: error: 'radius' cannot be used with a standard light source"));
}
