// POV-Ray's standard include files must load without errors (the test machine has povray-includes).
#include "lang/parser.h"

#include "tests/oracle.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace solidray;

TEST_CASE("standard include files load without errors", "[lang]") {
  SOLIDRAY_SKIP_IF(!std::filesystem::exists("/usr/share/povray-3.7/include/colors.inc"),
                   "povray-includes is not installed");
  const char* files[] = {"colors.inc", "finish.inc", "metals.inc", "golds.inc", "glass.inc", "shapes.inc",
                         "shapes2.inc", "textures.inc", "stones.inc", "woods.inc", "consts.inc", "math.inc",
                         "transforms.inc", "rand.inc", "strings.inc", "skies.inc"};
  for (const char* f : files) {
    // Like POV-Ray, stones.inc and shapes2.inc expect colors.inc and shapes.inc to be included first.
    ParseResult r = parse_scene_text("#version 3.7;\nglobal_settings { assumed_gamma 1 }\n#include \"colors.inc\"\n"
                                     "#include \"shapes.inc\"\n#include \"" + std::string(f) + "\"\n",
                                     "inc.scene", ParseOptions{});
    INFO(f << "\n" << r.diagnostics);
    CHECK(r.error_count == 0);
  }
}

TEST_CASE("standard include values are usable: colours, finishes, metals, macros", "[lang]") {
  SOLIDRAY_SKIP_IF(!std::filesystem::exists("/usr/share/povray-3.7/include/colors.inc"),
                   "povray-includes is not installed");
  ParseResult r = parse_scene_text(
      "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n"
      "#include \"colors.inc\"\n#include \"finish.inc\"\n#include \"metals.inc\"\n#include \"rand.inc\"\n"
      "#include \"transforms.inc\"\n#include \"strings.inc\"\n"
      "sphere { 0, 1 pigment { Red } finish { Shiny } }\n"
      "sphere { 0, 1 texture { T_Gold_1A } }\n"
      "#declare S = seed(5);\n#debug str(RRand(0, 10, S), 0, 4)\n",
      "use.scene", ParseOptions{});
  INFO(r.diagnostics);
  REQUIRE(r.scene);
  CHECK(r.messages == "1.0995");  // POV-Ray 3.7 prints the same
  const SceneDesc& s = *r.scene;
  REQUIRE(s.shapes.spheres.size() == 2);  // top-level plain spheres, in compact form
  const Material& m0 = s.materials[s.shapes.spheres[0].material];
  CHECK(m0.layers[0].pigment.color.rgb == Vec3(1, 0, 0));
  CHECK(m0.layers[0].finish.specular == Approx(1.0));  // finish.inc Shiny
  CHECK(m0.layers[0].finish.roughness == Approx(0.001));
}
