// min_extent, max_extent, inside() and trace() of every solid against live `povray`: the same objects are
// declared for both, POV-Ray prints its values with #debug, solidray evaluates the same text.
#include "lang/parser.h"
#include "tests/oracle.h"
#include "tests/probe_lines.h"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace solidray;

namespace {

// Objects whose boxes solidray reports as POV-Ray does (name, declaration).
const std::vector<std::pair<std::string, std::string>> kObjects = {
    {"Sph", "sphere { <1,2,3>, 1 scale 2 }"},
    {"SphRot", "sphere { <1,0,0>, 1 rotate 30*z translate y }"},
    {"SphScaled", "sphere { 0, 1 scale <1,2,3> rotate 30*z }"},
    {"Bx", "box { <1,2,3>, <-1,0,1> }"},
    {"BxRot", "box { 0, 1 rotate <10,20,30> }"},
    {"Pl", "plane { y, 1 }"},
    {"Cyl", "cylinder { 0, 2*y, 1 }"},
    {"CylX", "cylinder { <-1,0,0>, <2,0,0>, 0.5 open }"},
    {"Cn", "cone { 0, 1, 3*z, 0.25 }"},
    {"Dsc", "disc { <1,0,0>, y, 2 }"},
    {"DscZ", "disc { 0, z, 1, 0.5 translate <0,1,0> }"},
    {"Tor", "torus { 2, 0.5 }"},
    {"TorRot", "torus { 2, 0.5 rotate 45*x }"},
    {"QuadEll", "quadric { <1,4,9>, <0,0,0>, <0,0,0>, -1 }"},
    {"Tri", "triangle { <0,0,0>, <1,0,0>, <0,1,0> rotate 45*z }"},
    {"STri", "smooth_triangle { <0,0,0>, y, <2,0,0>, y, <0,0,3>, y }"},
    {"Msh", "mesh { triangle { <0,0,0>, <1,0,0>, <0,1,0> } triangle { <0,0,0>, <0,0,1>, <1,0,0> } "
            "inside_vector x }"},
    {"Un", "union { sphere { 0, 1 } box { <2,2,2>, <3,3,3> } rotate 45*y }"},
    {"Int", "intersection { box { -1, 1 } sphere { <1,0,0>, 1 } }"},
    {"IntPl", "intersection { box { -1, 1 } plane { -y, 0.25 } plane { x, 0.5 translate 0.1*x } scale 2 }"},
    {"IntPlRot", "intersection { sphere { 0, 1 } plane { y, 0 rotate 30*z } }"},
    {"Dif", "difference { box { -1, 1 } sphere { 0, 1.2 } translate x }"},
    {"Clip", "sphere { 0, 2 clipped_by { box { -1, 1 } } }"},
    {"Mrg", "merge { cylinder { 0, y, 1 } sphere { y, 1 } scale 2 }"},
    {"Obj", "object { box { 0, 1 } scale <2,3,4> translate -1 }"},
    // prism: every spline and sweep; POV-Ray's box is the outline's rectangle (a Bézier's control
    // points) between the heights, scaled by the heights for a conic sweep.
    {"PrLin", "prism { 0, 2, 5, <0,0>, <2,0>, <2,1>, <0,1>, <0,0> rotate 30*y }"},
    {"PrQuad", "prism { quadratic_spline -1, 1, 6, <0,-1>, <1,0>, <0,1>, <-1,0>, <0,-1>, <1,0> }"},
    {"PrCub", "prism { cubic_spline 0, 1, 8, <0,-1>, <1,0>, <0,1.2>, <-1,0>, <0,-1>, <1,0>, <0,1.2>, <-1,0> }"},
    {"PrBez", "prism { bezier_spline 0, 1, 8, <-1,0>, <-1,1>, <1,1>, <1,0>, <1,0>, <1,-1>, <-1,-1>, <-1,0> }"},
    {"PrCon", "prism { conic_sweep linear_spline 0.5, 1, 5, <1,1>, <-1,1>, <-1,-1>, <1,-1>, <1,1> translate x }"},
    {"PrOpen", "prism { 0.2, 1.4, 4, <0,-1>, <1,0.5>, <-1,0.5>, <0,-1> open }"},
    // text: POV-Ray's layout (advance, kerning, a leading or trailing space's box, offsets), its
    // tiny rotation, each of its four fonts, the built-in ones and an empty glyph that takes the
    // next glyph's outline (a tab in crystal.ttf).
    {"TxA", "text { ttf \"timrom.ttf\" \"A\" 1, 0 }"},
    {"TxAV", "text { ttf \"timrom.ttf\" \"AV\" 1, 0 }"},
    {"TxVA", "text { ttf \"timrom.ttf\" \"VA\" 1, 0 }"},
    {"TxSp", "text { ttf \"timrom.ttf\" \"A \" 1, 0 }"},
    {"TxLead", "text { ttf \"timrom.ttf\" \" A\" 1, 0 }"},
    {"TxOff", "text { ttf \"timrom.ttf\" \"AA\" 0.5, <0.1,0.2,0.3> }"},
    {"TxInt", "text { internal 1 \"Hello\" 1, 0 }"},
    {"TxCyr", "text { ttf \"cyrvetic.ttf\" \"Cyrvetic AVTo\" 0.2, 0 scale 2 }"},
    {"TxCry", "text { ttf \"crystal.ttf\" \"Crystal 123\" 0.5, 0 rotate 20*y }"},
    {"TxLogo", "text { ttf \"povlogo.ttf\" \"P\" 1, 0 }"},
    {"TxTab", "text { ttf \"crystal.ttf\" \"\\t\" 1, 0 }"},
    {"TxNeg", "text { ttf \"timrom.ttf\" \"A\" -1, 0 }"},
    {"TxAo", "text { ttf \"timrom.ttf\" \"Ao\" 1, 0 }"},
    {"TxLong", "text { ttf \"cyrvetic.ttf\" \"A twenty-char string\" 0.1, 0 rotate 90*y }"},
    // The usual centring: the text moved by minus the middle of its box.
    {"TxCentre", "object { TxLong translate -(min_extent(TxLong) + max_extent(TxLong)) / 2 }"},
    {"Lth", "lathe { linear_spline 5, <1,0>, <2,0>, <2,1>, <1,1>, <1,0> }"},
    {"LthQ", "lathe { quadratic_spline 5, <2,0>, <3,0>, <3,5>, <2,5>, <2,0> scale 0.2 }"},
    {"LthC", "lathe { cubic_spline 9, <0.870,0.571>, <1.325,0.623>, <1.579,0.404>, <1.412,0.069>, <0.709,0.011>, "
             "<0.593,0.236>, <0.853,0.357>, <1.124,0.184>, <1.274,0.149> rotate 30*x }"},
    {"LthB", "lathe { bezier_spline 8, <0,0>, <1.5,0>, <1.5,1>, <0.5,1.5>, <0.5,1.5>, <0.2,1.7>, <0.1,2>, <0,2> }"},
    {"LthOpen", "lathe { bezier_spline 4, <1,0>, <2,0.5>, <2,1.5>, <1,2> }"},
    {"Sr", "sor { 7, <0,0> <0.118143,0> <0.620253,0.540084> <0.210970,0.827004> <0.194093,0.962025> "
           "<0.286920,1> <0.468354,1.033755> }"},
    {"SrOpen", "sor { 4, <1,-1>, <1,0>, <1.5,1>, <2,2> open translate y }"},
    {"Ov", "ovus { 1, 0.6 }"},
    {"OvTop", "ovus { 0.5, 0.9 rotate 20*z }"},
    {"Sup", "superellipsoid { <0.5, 1.5> scale <1,2,3> rotate 20*y }"},
    {"SupStar", "superellipsoid { <3, 3> }"},
    {"SwL", "sphere_sweep { linear_spline 3, <0,0,0>, 0.5, <1,1,0>, 0.3, <2,0,1>, 0.4 }"},
    {"SwB", "sphere_sweep { b_spline 4, <0,0,0>, 0.5, <1,1,0>, 0.3, <2,0,1>, 0.4, <3,1,1>, 0.2 }"},
    {"SwC", "sphere_sweep { cubic_spline 4, <0,0,0>, 0.5, <1,1,0>, 0.3, <2,0,1>, 0.4, <3,1,1>, 0.2 }"},
    {"SwRot", "sphere_sweep { linear_spline 2, <0,0,0>, 0.5, <2,0,0>, 0.3 rotate 45*z }"},
    {"SwScaled", "sphere_sweep { linear_spline 2, <0,0,0>, 0.5, <2,0,0>, 0.3 scale <1,2,1> }"},
    {"SwHole", "sphere_sweep { linear_spline 2, <0,0,0>, 1, <0.5,0,0>, 1 }"},
    // Blobs: POV-Ray's box is made of its positive components' bounding spheres, a transformed
    // component's widened by its transform.
    {"Blb", "blob { threshold 0.5 sphere { <1,0,0>, 1, 1 } sphere { <-1,0,0>, 0.5, -1 } }"},
    {"BlbCyl", "blob { threshold 0.5 cylinder { <0,0,0>, <1,2,3>, 0.5, 2 } sphere { 0, 1, 1 scale <1,2,1> rotate 30*z } }"},
    {"BlbOld", "blob { threshold 0.6 component 1, 1, <0.75,0,0> component 1, 1, <-0.375,0.65,0> rotate 30*y translate x }"},
    {"BlbMod", "blob { threshold 0.5 cylinder { <-1,0,0>, <1,0,0>, 0.5, 1 rotate 20*z } cylinder { 0, <0,0,-2>, 0.3, 1 } "
               "scale <1,2,3> }"},
    {"Jul", "julia_fractal { <-0.083,0.0,-0.83,-0.025> quaternion max_iteration 8 precision 15 }"},
    {"JulHyp", "julia_fractal { <0.4,0.3,0.2,0.1> hypercomplex sin scale 0.5 rotate 20*x }"},
    {"JulBig", "julia_fractal { <2,2,0,0> quaternion cube }"},
    // isosurface: the container's box; inside = in the container and f <= threshold.
    {"Iso", "isosurface { function { x*x + y*y + z*z - 1 } contained_by { box { <-2,-1,-3>, <1,2,0.5> } } rotate 20*y }"},
    {"IsoSph", "isosurface { function { abs(x) + abs(y) - 0.5 } threshold 0.2 contained_by { sphere { <1,0,0>, 1.5 } } "
               "open translate y }"},
    {"Bez", "bicubic_patch { type 1 flatness 0.1 u_steps 3 v_steps 3 <0,0,2>, <1,0,0>, <2,0,0>, <3,0,-2>, "
            "<0,1,0>, <1,1,0>, <2,1,0>, <3,1,0>, <0,2,0>, <1,2,0>, <2,2,0>, <3,2,0>, "
            "<0,3,2>, <1,3,0>, <2,3,0>, <3,3,-2> rotate 30*y }"},
    // height_field: the unit square between its lowest (or water_level) and highest heights.
    {"Hf", "height_field { png \"" SOLIDRAY_SOURCE_DIR "/tests/scenes/images/dome16.png\" scale <2,3,4> translate -1 }"},
    {"HfW", "height_field { png \"" SOLIDRAY_SOURCE_DIR "/tests/scenes/images/dome_rg.png\" water_level 0.3 "
            "smooth rotate 20*y }"},
    {"Pol6", "poly { 6, <4,0,0,0,0,0,0,0,0,-4, 0,0,0,0,0,0,0,0,0,0, 0,0,0,0,0,0,0,0,0,0, 0,0,0,0,0,0,0,0,0,0, "
             "0,0,0,0,0,0,0,0,0,0, 0,0,0,0,0,0,0,0,0,0, 0,0,0,0,0,0,0,0,0,0, 1,0,0,0,0,0,0,0,0,0, 0,1,0,0> }"},
    // parametric: POV-Ray's box is the container's; trace() gives its solver's one hit.
    {"Par", "parametric { function { u } function { v } function { 0.2*u*v + 0.1*u } <-1,-1>, <1,1> "
            "contained_by { box { <-1,-1,-0.5>, <1,1,0.5> } } rotate 30*y translate 0.5*x }"},
};

// Points for inside() per object (the object's name, then the point).
const std::vector<std::pair<std::string, std::string>> kPoints = {
    {"Sph", "<2,4,6>"},     {"Sph", "<0,4,6>"},       {"Bx", "<0,1,2>"},        {"Bx", "<1,2,3>"},
    {"Pl", "<0,1,0>"},      {"Pl", "<0,2,0>"},        {"Cyl", "<0,1,0.99>"},    {"CylX", "<0,0,0>"},
    {"Cn", "<0,0,2.5>"},    {"Dsc", "<5,-1,5>"},      {"Tor", "<2,0,0>"},       {"Tor", "<0,0,0>"},
    {"QuadEll", "<0,0.4,0>"}, {"Msh", "<0.1,0.1,0.1>"}, {"Msh", "<0.9,0.9,0.9>"},
    {"Int", "<0.5,0,0>"},   {"Int", "<-0.5,0,0>"},    {"Dif", "<1.95,0.95,0.95>"}, {"Dif", "<1,0,0>"},
    {"Clip", "<0,0,0>"},    {"Clip", "<1.5,0,0>"},    {"Mrg", "<0,3,0>"},       {"Obj", "<0,1,2>"},
    {"PrLin", "<0.5,1,0.2>"}, {"PrLin", "<0.5,2,0.2>"}, {"PrLin", "<0.5,2.5,0.2>"}, {"PrQuad", "<0.1,-1,0.1>"},
    {"PrQuad", "<0.9,0,0.9>"}, {"PrCub", "<0,0.5,0.5>"}, {"PrBez", "<0,0.5,0.7>"}, {"PrBez", "<0,0.5,0.8>"},
    {"PrCon", "<1.2,0.75,0.3>"}, {"PrCon", "<1.2,0.3,0.1>"}, {"PrOpen", "<0,0.2,0>"}, {"PrOpen", "<0,0.1,0>"},
    {"TxA", "<0.37,0.3,0.5>"}, {"TxA", "<0.37,0.45,0.5>"}, {"TxA", "<0.37,0.3,1>"}, {"TxA", "<0.37,0.3,1.1>"},
    {"TxAV", "<1.0,0.6,0.5>"}, {"TxNeg", "<0.37,0.3,-0.5>"},
    {"Lth", "<1.5,0.5,0>"}, {"Lth", "<0.5,0.5,0>"},   {"Lth", "<0,0.5,1.9>"},   {"LthQ", "<0.5,0.5,0>"},
    {"LthQ", "<0.3,0.5,0>"}, {"LthC", "<1.2,0.2,0.1>"}, {"LthC", "<0,0,0>"},    {"LthB", "<0.5,0.5,0>"},
    {"LthB", "<0.1,1.9,0>"}, {"LthOpen", "<1.5,1,0>"}, {"LthOpen", "<0.5,1,0>"}, {"Sr", "<0.3,0.5,0>"},
    {"Sr", "<0.7,0.5,0>"},  {"SrOpen", "<0.5,1.5,0>"}, {"SrOpen", "<1.6,1.5,0>"}, {"Ov", "<0,1.5,0>"},
    {"Ov", "<0.95,-0.3,0>"}, {"Ov", "<0,1.65,0>"},    {"OvTop", "<0,1,0>"},     {"Sup", "<0.5,1,1>"},
    {"Sup", "<1.2,0,0>"},   {"SupStar", "<0.9,0,0>"},  {"SupStar", "<0.3,0.3,0>"}, {"SwL", "<1,1,0>"},
    {"SwL", "<0.5,0.5,0.3>"}, {"SwB", "<1,0.6,0.3>"},  {"SwC", "<1.5,0.5,0.5>"},  {"SwC", "<1,0,1>"},
    {"SwHole", "<0.25,0,0>"}, {"SwHole", "<-0.9,0,0>"}, {"SwHole", "<1.4,0,0>"},
    {"Blb", "<1,0,0>"},     {"Blb", "<1.9,0,0>"},     {"Blb", "<-1,0,0>"},      {"BlbCyl", "<0.5,1,1.5>"},
    {"BlbOld", "<1,0,0>"},  {"BlbOld", "<1.6,0,-0.5>"}, {"Jul", "<0,0,0>"},     {"Jul", "<1.5,0,0>"},
    {"JulHyp", "<0,0,0>"},  {"JulHyp", "<0.1,0.2,0.05>"}, {"Pol6", "<0,0,0>"},  {"Pol6", "<0.5,0,0>"},
    {"Pol6", "<0,0.9,0>"},
    {"Hf", "<0,1,1>"},      {"Hf", "<0,1.9,1>"},      {"Hf", "<0.5,-5,0.5>"},   {"Hf", "<1.5,-5,1>"},
    {"HfW", "<0.5,0.1,0.5>"}, {"HfW", "<0.5,0.29,0.05>"}, {"HfW", "<0.5,0.9,0.5>"},
};

// trace(OBJECT, START, DIRECTION, NORMAL) probes: (object, start, direction), printed point and normal.
const std::vector<std::array<std::string, 3>> kTraces = {
    {"Sph", "<2,4,-10>", "z"},        {"Sph", "<2,4,6>", "<0,0,0.5>"},  {"Sph", "<2,4,-10>", "-z"},
    {"SphScaled", "<0.3,0.2,-9>", "z"}, {"Bx", "<0.5,5,2>", "-y"},   {"BxRot", "<0.5,0.5,-5>", "z"},
    {"Pl", "<1,5,1>", "<1,-1,0>"},    {"Cyl", "<0.3,5,0.2>", "-y"},  {"Cyl", "<-5,1,0.3>", "x"},
    {"Cn", "<0,3,1>", "-y"},          {"Dsc", "<1.5,3,0.5>", "-y"},  {"Tor", "<2,3,0.1>", "-y"},
    {"TorRot", "<0,0,-5>", "<0.3,0.7,1>"}, {"QuadEll", "<0.2,0,-5>", "z"}, {"STri", "<0.5,3,0.5>", "-y"},
    {"Msh", "<0.2,0.2,-3>", "z"},     {"Un", "<2.5,2.5,-9>", "z"},   {"Int", "<0.5,0,-5>", "z"},
    {"Dif", "<1,0,-5>", "z"},         {"Dif", "<1.5,0.9,-5>", "z"},  {"Clip", "<0.5,0.5,-5>", "z"},
    {"Mrg", "<0,9,0.1>", "-y"},       {"PrLin", "<0.5,9,0.2>", "-y"}, {"PrBez", "<-5,0.5,0.3>", "x"},
    {"TxA", "<0.37,0.3,-5>", "z"},    {"Lth", "<-5,0.5,0.1>", "x"},  {"Sr", "<0.1,5,0.05>", "-y"},
    {"Ov", "<0,5,0.1>", "-y"},        {"Sup", "<0.3,0.2,-9>", "z"},  {"SwL", "<1,9,0.05>", "-y"},
    {"Blb", "<-5,0.1,0.05>", "x"},    {"Pol6", "<-5,0.1,0.05>", "x"}, {"Sph", "<20,20,20>", "x"},
    {"Tri", "<0.2,0.5,-3>", "z"},     {"Tri", "<0.2,0.5,3>", "-z"},  {"STri", "<0.5,-3,0.5>", "y"},
    {"Par", "<0.3,0.2,-5>", "z"},     {"Par", "<0.6,5,-0.1>", "-y"}, {"Par", "<-5,-0.4,0.2>", "<1,0.1,0.05>"},
};

// The probe: every object declared, then one #debug line per extent and per inside() point.
std::string probe_scene() {
  std::ostringstream s;
  s << "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n";
  for (const auto& [name, decl] : kObjects) s << "#declare " << name << " = " << decl << "\n";
  // One value per line: POV-Ray wraps long #debug lines.
  for (const auto& [name, decl] : kObjects)
    for (const char* fn : {"min_extent", "max_extent"})
      s << "#debug concat(\"" << name << " " << fn << " \", vstr(3, " << fn << "(" << name << "), \",\", 0, 5), \"\\n\")\n";
  for (const auto& [name, point] : kPoints)
    s << "#debug concat(\"in " << name << " \", str(inside(" << name << ", " << point << "), 0, 0), \"\\n\")\n";
  s << "#declare N = <9, 9, 9>;\n";
  for (const auto& [name, start, dir] : kTraces)
    s << "#declare P = trace(" << name << ", " << start << ", " << dir << ", N);\n"
      << "#debug concat(\"tr " << name << " \", vstr(3, P, \",\", 0, 5), \" \", vstr(3, N, \",\", 0, 5), \"\\n\")\n";
  return s.str();
}

// The lines of the probe's output that start with an object name or "in ".
std::vector<std::string> probe_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    for (const auto& [name, decl] : kObjects)
      if (line.rfind(name + " ", 0) == 0) out.push_back(line);
    if (line.rfind("in ", 0) == 0 || line.rfind("tr ", 0) == 0) out.push_back(line);
  }
  return out;
}

// True when two probe lines say the same: the same words, numbers within the 5 printed decimals
// (POV-Ray prints -0.00000 where the box is padded by its EPSILON).
bool same_line(const std::string& a, const std::string& b) { return solidray::test::same_probe_line(a, b, 1.5e-5, 0.0); }

std::string run_povray(const std::string& scene) {
  return solidray::test::run_povray_probe(scene, "/tmp/solidray_extents_probe.pov");
}

}  // namespace

TEST_CASE("min_extent, max_extent, inside() and trace() of every solid match live povray", "[lang][povray]") {
  SOLIDRAY_SKIP_IF(!solidray::test::have_povray(), "povray not found on PATH; no comparison with POV-Ray");
  const std::string scene = probe_scene();
  const std::vector<std::string> pov = probe_lines(run_povray(scene));
  ParseOptions options;
  options.allow_read.push_back(std::string(SOLIDRAY_SOURCE_DIR) + "/tests/scenes/images");
  ParseResult ours = parse_scene_text(scene, "probe.pov", options);
  INFO(ours.diagnostics);
  REQUIRE(ours.error_count == 0);
  const std::vector<std::string> mine = probe_lines(ours.messages);
  REQUIRE(pov.size() == 2 * kObjects.size() + kPoints.size() + kTraces.size());
  REQUIRE(mine.size() == pov.size());
  for (size_t i = 0; i < pov.size(); i++) {
    INFO("povray:   " << pov[i] << "\nsolidray: " << mine[i]);
    CHECK(same_line(mine[i], pov[i]));
  }
}

TEST_CASE("inside() refuses objects holding a surface patch, as povray does", "[lang]") {
  for (const char* decl : {"triangle { 0, x, y }", "mesh { triangle { 0, x, y } }",
                           "union { triangle { 0, x, y } sphere { 0, 1 } }",
                           "bicubic_patch { type 0 <0,0,0>, x, 2*x, 3*x, y, x+y, 2*x+y, 3*x+y, 2*y, x+2*y, 2*x+2*y, "
                           "3*x+2*y, 3*y, x+3*y, 2*x+3*y, 3*x+3*y }"}) {
    const std::string scene = std::string("#declare O = ") + decl + "\n#declare R = inside(O, <0.1, 0.1, 0.1>);\n";
    ParseResult r = parse_scene_text(scene, "i.pov", ParseOptions{});
    INFO(decl << "\n" << r.diagnostics);
    CHECK(r.error_count == 1);
    CHECK(r.diagnostics.find("i.pov:2:21: error: 'inside' needs a solid object") != std::string::npos);
  }
  ParseResult polygon = parse_scene_text(
      "#declare P = polygon { 4, 0, x, y, 0 }\n#declare R = inside(P, <0.1, 0.1, 0>);\n#debug str(R,0,0)", "i.pov",
      ParseOptions{});
  CHECK(polygon.error_count == 0);  // POV-Ray's polygon is no patch: never inside
  CHECK(polygon.messages == "0");
}
