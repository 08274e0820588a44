#include "lang/parser.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace solidray;

namespace {

// Parses text and returns what #debug printed; the parse must have no errors.
std::string debug_out(const std::string& text, ParseOptions options = {}) {
  ParseResult r = parse_scene_text(text, "d.scene", options);
  INFO(r.diagnostics);
  REQUIRE(r.error_count == 0);
  return r.messages;
}

ParseResult parse(const std::string& text) { return parse_scene_text(text, "d.scene", ParseOptions{}); }

}  // namespace

TEST_CASE("#if / #elseif / #else choose one branch, nested blocks are skipped whole", "[lang]") {
  CHECK(debug_out("#declare A = 2;\n#if (A = 1) #debug \"one\" #elseif (A = 2) #debug \"two\" #else #debug \"other\" #end") == "two");
  CHECK(debug_out("#if (0) #if (1) #debug \"x\" #end #while (1) #end #else #debug \"e\" #end") == "e");
  CHECK(debug_out("#if (1) #debug \"a\" #else #debug \"b\" #end #debug \"c\"") == "ac");
}

TEST_CASE("#ifdef / #ifndef / #undef test declarations", "[lang]") {
  CHECK(debug_out("#declare X = 1; #ifdef (X) #debug \"d\" #end #undef X #ifndef (X) #debug \"u\" #end") == "du");
}

TEST_CASE("#while loops re-read their body - #for counts inclusively and leaves the variable past the end", "[lang]") {
  CHECK(debug_out("#declare I = 0; #while (I < 3) #debug str(I,0,0) #declare I = I + 1; #end") == "012");
  CHECK(debug_out("#for (I, 1, 3) #debug str(I,0,0) #end #debug str(I,0,0)") == "1234");
  CHECK(debug_out("#for (I, 10, 0, -5) #debug str(I,0,0) #end") == "1050");
  CHECK(debug_out("#for (I, 1, 0) #debug \"never\" #end #debug \"ok\"") == "ok");
}

TEST_CASE("#switch: matching #case runs and falls through until #break - #range and #else", "[lang]") {
  // Matches POV-Ray 3.7: case 2 falls through into case 3.
  CHECK(debug_out("#switch (2) #case (1) #debug \"1\" #case (2) #debug \"2\" #case (3) #debug \"3\" #break #case (4) #debug \"4\" #else #debug \"e\" #end") == "23");
  CHECK(debug_out("#switch (5) #range (1,3) #debug \"r\" #break #else #debug \"else\" #end") == "else");
  CHECK(debug_out("#switch (2.5) #range (1,3) #if (1) #debug \"r\" #break #end #debug \"no\" #end #debug \"!\"") == "r!");
}

TEST_CASE("#macro: parameters, recursion, and identifiers passed by reference", "[lang]") {
  CHECK(debug_out("#macro R(n) #if (n > 0) R(n - 1) #end #debug str(n,0,0) #end R(3)") == "0123");
  CHECK(debug_out("#macro Inc(P) #declare P = P + 10; #end #declare A = 1; Inc(A) #debug str(A,0,0)") == "11");
  CHECK(debug_out("#macro Sq(a) (a * a) #end #declare B = Sq(3) + 1; #debug str(B,0,0)") == "10");
  CHECK(debug_out("#macro Ball(r) sphere { 0, r } #end #declare S = Ball(2) object { S }") == "");
}

TEST_CASE("#macro: commas between arguments are optional, as in POV-Ray", "[lang]") {
  CHECK(debug_out("#macro Second(o, b) b #end #debug str(Second(sphere { 0, 1 } 2),0,0)") == "2");
  CHECK(debug_out("#macro Two(O, Dir) #debug vstr(3, Dir, \",\", 0, 0) #end Two(box { 0, 1 } -y)") == "-0,-1,-0");
  CHECK(parse("#macro M(a) a #end M(1 2)").error_count == 1);  // too many arguments still fails
}

TEST_CASE("#macro: an expression goes on past the '#end' or '#else' of an #if that ran in the macro", "[lang]") {
  CHECK(debug_out("#macro P() #if (1) 2 #end #end #declare C = P()*3; #debug str(C,0,0)") == "6");
  CHECK(debug_out("#macro P() #if (1) 2 #else 5 #end #end #declare C = P()*3; #debug str(C,0,0)") == "6");
  CHECK(debug_out("#macro P() #if (0) 5 #elseif (1) 2 #else 7 #end #end #debug str(P() + 1,0,0)") == "3");
  // A loop's #end still comes after the #declare before it.
  CHECK(debug_out("#declare I = 0; #while (I < 3) #declare I = I + 1 #end #debug str(I,0,0)") == "3");
}

TEST_CASE("#local stays in its macro - #declare updates a visible local, else the global", "[lang]") {
  // Checked against POV-Ray 3.7: L in M = 6 and L undefined outside.
  CHECK(debug_out("#macro M() #local L = 5; #declare L = 6; #debug str(L,0,0) #declare G = 7; #end M() "
                  "#ifdef (L) #debug \"L\" #end #debug str(G,0,0)") == "67");
}

TEST_CASE("#local of a macro's value goes into the scope where the #local began", "[lang]") {
  // The macro's body is still being read when the value ends (its '#else ... #end' follows).
  CHECK(debug_out("#macro Pick(A) #if (A) A #else 0 #end #end\n"
                  "#macro Use() #local V = Pick(3) #debug str(V, 0, 0) #end\n"
                  "Use()\n#local W = Pick(4) #debug str(W, 0, 0)\n") == "34");
}

TEST_CASE("unsupported values: a condition that needs one is false, a statement that needs one is skipped",
          "[lang]") {
  ParseResult r = parse("#declare P = vturbulence(2, 0.5, 6, <0, 0, 0>);\n"
                        "#declare I = 0;\n#while (I < 5) #if (vlength(P) > 0) #debug \"never\" #end #declare I = I + 1; #end\n"
                        "#switch (P.x) #case (0) #debug \"never\" #else #debug \"never\" #end\n"
                        "#for (J, 0, P.y) #debug \"never\" #end\n"
                        "sphere { P, 1 }\n#debug str(I, 0, 0)\n#declare S = function { pigment { rgb 1 } }\n"
                        "#declare Q = S(0.5, 0, 0).x + 1;\n#if (Q) #debug \"never\" #end\n");
  INFO(r.diagnostics);
  CHECK(r.error_count == 2);  // 'vturbulence' and the pigment function (no renderer here), each once
  CHECK(r.diagnostics.find("d.scene:1:14: error: 'vturbulence' is not supported by solidray yet") != std::string::npos);
  CHECK(r.diagnostics.find("d.scene:9:14: error: pigment function 'S' (d.scene:8) is not supported by solidray yet") !=
        std::string::npos);
  CHECK(r.messages == "5");
  CHECK_FALSE(r.scene.has_value());
}

TEST_CASE("#version sets the scene version and the version constant", "[lang]") {
  ParseResult r = parse("#version 3.6;\n#debug str(version,0,1)\nsphere{0,1}");
  REQUIRE(r.scene);
  CHECK(r.scene->version == Approx(3.6));
  CHECK(r.messages == "3.6");
  CHECK(r.warning_count == 0);  // no assumed_gamma warning before 3.7
}

TEST_CASE("#default changes the texture of later objects", "[lang]") {
  ParseResult r = parse("#default { finish { ambient 0.3 } pigment { rgb <0,1,0> } }\nsphere{0,1}");
  REQUIRE(r.scene);
  const Material& m = r.scene->materials[r.scene->shapes.spheres.at(0).material];
  CHECK(m.layers[0].finish.ambient == Vec3(0.3));
  CHECK(m.layers[0].pigment.color.rgb == Vec3(0, 1, 0));
}

TEST_CASE("#warning is reported with its location - #error stops parsing", "[lang]") {
  ParseResult w = parse("#warning \"careful\"\nsphere{0,1}");
  CHECK(w.diagnostics.find("d.scene:1:1: warning: careful") != std::string::npos);
  ParseResult e = parse("#error concat(\"bad \", \"thing\")\nsphere{0,1} sphear{}");
  CHECK(e.error_count == 1);
  CHECK(e.diagnostics.find("d.scene:1:1: error: #error: bad thing") != std::string::npos);
}

TEST_CASE("command-line defines: numbers become floats, other values strings", "[lang]") {
  ParseOptions o;
  o.defines = {{"N", "4"}, {"S", "hello"}};
  CHECK(debug_out("#debug concat(str(N*2,0,0), S)", o) == "8hello");
}

TEST_CASE("limits end parsing with a diagnostic instead of hanging", "[lang]") {
  ParseResult loop = parse("#while (1) #end");
  CHECK(loop.error_count == 1);
  CHECK(loop.diagnostics.find("loop limit") != std::string::npos);
  ParseResult rec = parse("#macro F() F() #end F()");
  CHECK(rec.diagnostics.find("macro recursion limit") != std::string::npos);
  ParseResult arr = parse("#declare A = array[100000][100000]");
  CHECK(arr.diagnostics.find("array larger than the limit") != std::string::npos);
  ParseResult deep = parse("#declare X = " + std::string(1000, '(') + "1" + std::string(1000, ')') + ";");
  CHECK(deep.diagnostics.find("nested deeper") != std::string::npos);
  ParseResult str = parse("#declare S = \"xxxxxxxxxxxxxxxx\"; #while (1) #declare S = concat(S, S); #end");
  CHECK(str.diagnostics.find("string longer than the limit") != std::string::npos);
}

TEST_CASE("#include searches library paths and refuses files outside allowed folders", "[lang]") {
  ParseResult r = parse("#include \"colors.inc\"\n#debug vstr(3, Red, \",\", 0, 0)");
  CHECK(r.error_count == 0);
  CHECK(r.messages == "1,0,0");
  ParseResult bad = parse("#include \"/etc/passwd\"");
  CHECK(bad.diagnostics.find("outside the folders this scene may read") != std::string::npos);
}

TEST_CASE("arrays: initialisers, multi-dimensional indexing, element assignment, dimensions", "[lang]") {
  CHECK(debug_out("#declare A = array[3] {1, 2, 3} #declare A[1] = 20; #debug str(A[0] + A[1] + A[2],0,0)") == "24");
  CHECK(debug_out("#declare M = array[2][3] { {1,2,3}, {4,5,6} } #debug str(M[1][2],0,0) "
                  "#debug str(dimensions(M),0,0) #debug str(dimension_size(M,2),0,0)") == "623");
  CHECK(debug_out("#declare B = array[2] #ifdef (B[0]) #debug \"set\" #else #debug \"unset\" #end") == "unset");
  ParseResult r = parse("#declare A = array[2] {1,2}\n#declare X = A[2];");
  CHECK(r.diagnostics.find("out of range 0..1") != std::string::npos);
}

TEST_CASE("lookahead does not call macros: a #declare without a semicolon is bound before the next call", "[lang]") {
  CHECK(debug_out("#macro Show(S) #debug S #end\n#declare Comment = \"hi\"\nShow(Comment)") == "hi");
}

TEST_CASE("POV-Ray's optional commas: vectors and object arguments", "[lang]") {
  ParseResult r = parse("#declare H = 2;\nbox { <-1, -1, -1> <1 H 1> }\nsphere { <0,0,0> 1 }");
  INFO(r.diagnostics);
  REQUIRE(r.scene);
  const Box& b = std::get<Box>(r.scene->shapes.shapes[r.scene->shapes.roots[0]].geom);
  CHECK(b.lo == Vec3(-1, -1, -1));
  CHECK(b.hi == Vec3(1, 2, 1));
}

TEST_CASE("block bases: array elements holding textures, 'metallic on'", "[lang]") {
  ParseResult r = parse("#declare T = array[2] { texture { finish { phong 0.7 } }, texture { finish { metallic on } } }\n"
                        "sphere { 0, 1 texture { T[1] } }\nsphere { 0, 1 texture { T[0] } }");
  INFO(r.diagnostics);
  REQUIRE(r.scene);
  const auto& sh = r.scene->shapes.spheres;  // top-level spheres are kept in compact form
  REQUIRE(sh.size() == 2);
  CHECK(r.scene->materials[sh[0].material].layers[0].finish.metallic == 1.0);
  CHECK(r.scene->materials[sh[1].material].layers[0].finish.phong == 0.7);
}

TEST_CASE("#macro: optional parameters may be left out or empty and are then undefined", "[lang]") {
  const std::string m =
      "#macro M(A, optional B, optional C)\n"
      "  #ifdef(B) #debug concat(\"B\", str(B,0,0)) #else #debug \"b\" #end\n"
      "  #ifdef(C) #debug concat(\"C\", str(C,0,0), \";\") #else #debug \"c;\" #end\n"
      "#end\n";
  CHECK(debug_out(m + "M(1, 2, 3) M(1, , 3) M(1, 2) M(1) M(1,) M(1, 2, )") == "B2C3;bC3;B2c;bc;bc;B2c;");
  // 'optional' alone is an ordinary parameter name, as in POV-Ray 3.7.0.
  CHECK(debug_out("#macro N(optional, X) #debug str(optional + X, 0, 0) #end N(1, 2)") == "3");
  ParseResult r = parse(m + "M()");
  CHECK(r.diagnostics.find("macro 'M' takes 1 to 3 argument(s), 0 given") != std::string::npos);
  ParseResult plain = parse("#macro P(A, B) #end\nP(1)");
  CHECK(plain.diagnostics.find("macro 'P' takes 2 argument(s), 1 given") != std::string::npos);
}

TEST_CASE("vectors and colours accept a trailing comma before '>', as POV-Ray does", "[lang]") {
  CHECK(debug_out("#declare V = <1, 2, 3,>;\n#debug vstr(3, V, \",\", 0, 0)") == "1,2,3");
  ParseResult r = parse("sphere { <1, 2, 3,>, 1 pigment { rgb <1, 0.5, 0.25,> } }");
  INFO(r.diagnostics);
  REQUIRE(r.scene);
  CHECK(r.scene->materials[r.scene->shapes.spheres.at(0).material].layers[0].pigment.color.rgb.y == Approx(0.5));
}

TEST_CASE("#fopen/#read/#fclose read data files from the scene folder - the file closes itself at its end",
          "[lang]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "solidray_read_test";
  fs::create_directories(dir);
  {
    std::ofstream data(dir / "data.txt");
    data << "1.5, -2, <1,2,3>, \"hello\",\n4e1, <0.5, -0.25>\n";
    std::ofstream scene(dir / "read.pov");
    scene << "#fopen F \"data.txt\" read\n#declare N = 0;\n"
             "#while (defined(F))\n  #read (F, V)\n  #declare N = N + 1;\n"
             "  #if (N = 3) #debug concat(vstr(3, V, \",\", 0, 1), \";\") #end\n"
             "  #if (N = 4) #debug concat(V, \";\") #end\n"
             "  #if (N = 5) #debug concat(str(V, 0, 1), \";\") #end\n#end\n"
             "#fclose F\n#debug concat(\"n=\", str(N, 0, 0), \";\")\n"
             "#fopen G \"data.txt\" read\n#read (G, A, B)\n#debug concat(str(A, 0, 2), \" \", str(B, 0, 2), \";\")\n"
             "#fclose G\n#ifdef (G) #debug \"open\" #else #debug \"closed\" #end\n";
  }
  ParseResult r = parse_scene_file((dir / "read.pov").string(), ParseOptions{});
  INFO(r.diagnostics);
  CHECK(r.error_count == 0);
  // POV-Ray 3.7 prints the same (checked with the binary): six values, no extra loop turn.
  CHECK(r.messages == "1.0,2.0,3.0;hello;40.0;n=6;1.50 -2.00;closed");
  fs::remove_all(dir);
}
