#include "lang/parser.h"

#include <catch2/catch.hpp>

using namespace solidray;

namespace {

std::string eval(const std::string& expr) {
  ParseResult r = parse_scene_text("#debug " + expr + "\n", "e.scene", ParseOptions{});
  INFO(expr << "\n" << r.diagnostics);
  REQUIRE(r.error_count == 0);
  return r.messages;
}

std::string num(const std::string& expr) { return eval("str(" + expr + ", 0, 4)"); }
std::string vec(const std::string& expr) { return eval("vstr(3, " + expr + ", \",\", 0, 3)"); }
// The diagnostics of a scene text.
std::string err(const std::string& text) { return parse_scene_text(text, "x.scene", ParseOptions{}).diagnostics; }

}  // namespace

TEST_CASE("expressions: precedence, unary minus, parentheses", "[lang]") {
  CHECK(num("1 + 2 * 3") == "7.0000");
  CHECK(num("(1 + 2) * 3") == "9.0000");
  CHECK(num("-2 * -3") == "6.0000");
  CHECK(num("10 / 4 - 1") == "1.5000");
  CHECK(num("2 - 3 - 4") == "-5.0000");
}

TEST_CASE("expressions: comparisons, logic and ?:", "[lang]") {
  CHECK(num("1 = 1") == "1.0000");
  CHECK(num("1 != 1") == "0.0000");
  CHECK(num("(1 < 2) & (2 <= 2) & (3 > 2) & (3 >= 4 | 1)") == "1.0000");
  CHECK(num("!0") == "1.0000");
  CHECK(num("1 < 2 ? 10 : 20") == "10.0000");
  CHECK(num("0 ? 10 : 1 ? 30 : 40") == "30.0000");
}

TEST_CASE("expressions: two strings compare by their characters, as in POV-Ray 3.7", "[lang]") {
  // povray 3.7 prints lt, gt and eq for "abc" < "abd", "b" > "a" and "a" = "a".
  CHECK(num("(\"abc\" < \"abd\") + 2 * (\"b\" > \"a\") + 4 * (\"a\" = \"a\")") == "7.0000");
  CHECK(num("(\"a\" != \"\") + 2 * (\"\" != \"\") + 4 * (\"b\" <= \"b\") + 8 * (\"a\" >= \"b\")") == "5.0000");
  CHECK_THAT(err("#declare A = \"a\" < 1;"), Catch::Contains("error"));
}

TEST_CASE("expressions: vectors with float promotion, x y z, dot components", "[lang]") {
  CHECK(vec("<1,2,3> * 2") == "2.000,4.000,6.000");
  CHECK(vec("1 + x") == "2.000,1.000,1.000");
  CHECK(vec("-y") == "-0.000,-1.000,-0.000");  // POV-Ray prints the same negative zeros
  CHECK(vec("<1,2,3> + <1,1,1> / 2") == "1.500,2.500,3.500");
  CHECK(num("<4,5,6>.y") == "5.0000");
  CHECK(num("<1,2,3,4,5>.t") == "4.0000");
  CHECK(num("<7,8>.v") == "8.0000");
  CHECK(num("(<1,2,3> * 3).z") == "9.0000");
  CHECK(num("(rgbft <0.1,0.2,0.3,0.4,0.5>).transmit") == "0.5000");
  CHECK(num("(rgb <1,1,1>).gray") == "1.0000");
  CHECK(num("<1, (3 > 2), 0>.y") == "1.0000");  // inside < >, '>' compares only within parentheses
  CHECK(eval("#declare C = rgb <1,0,0>; str(C.gray, 0, 4)") == "0.2970");  // POV-Ray 3.7's grey weights
}

TEST_CASE("expressions: colour keywords", "[lang]") {
  CHECK(num("(color red 0.5 green 0.25).green") == "0.2500");
  CHECK(num("(rgbf <1,0,0,0.5>).filter") == "0.5000");
  CHECK(num("(rgbt 0.3).transmit") == "0.3000");
  CHECK(num("(rgb 1).blue") == "1.0000");
}

TEST_CASE("functions: float built-ins", "[lang]") {
  CHECK(num("abs(-2)") == "2.0000");
  CHECK(num("ceil(1.2) + floor(1.8) + int(-1.5)") == "2.0000");
  CHECK(num("sqrt(16) + pow(2, 10)") == "1028.0000");
  CHECK(num("mod(7, 3) + div(7, 2)") == "4.0000");
  CHECK(num("max(1, 5, 3) - min(4, 2)") == "3.0000");
  CHECK(num("degrees(pi) + radians(180)") == "183.1416");
  CHECK(num("atan2(1, 1)") == "0.7854");
  CHECK(num("ln(exp(2)) + log(100)") == "4.0000");
  CHECK(num("sin(0) + cos(0) + tan(0)") == "1.0000");
  CHECK(num("cosh(0) + sinh(0) + tanh(0) + acos(1) + asin(0) + atan(0)") == "1.0000");
  CHECK(num("select(-1, 10, 20) + select(1, 10, 20) + select(0, 1, 2, 3)") == "32.0000");
}

TEST_CASE("functions: vector built-ins", "[lang]") {
  CHECK(num("vdot(<1,2,3>, <4,5,6>)") == "32.0000");
  CHECK(vec("vcross(x, y)") == "0.000,0.000,1.000");
  CHECK(num("vlength(<3,4,0>)") == "5.0000");
  CHECK(vec("vnormalize(<0,0,5>)") == "0.000,0.000,1.000");
  // POV-Ray: vrotate(x, 90*z) = <0,1,0>, vaxis_rotate(x, y, 90) = <0,0,-1>.
  CHECK(vec("vrotate(x, <0,0,90>)") == "0.000,1.000,0.000");
  CHECK(vec("vaxis_rotate(x, y, 90)") == "0.000,0.000,-1.000");
}

TEST_CASE("functions: seed and rand follow POV-Ray's generator", "[lang]") {
  // Values printed by POV-Ray 3.7 for the same calls.
  CHECK(eval("#declare S = seed(123); concat(str(rand(S),0,10), \" \", str(rand(S),0,10), \" \", str(rand(S),0,10))") ==
        "0.9047729822 0.9951378689 0.5186665930");
  CHECK(eval("#declare S = seed(0); concat(str(rand(S),0,10), \" \", str(rand(S),0,10))") == "0.0000028743 0.4665636845");
}

TEST_CASE("functions: strings", "[lang]") {
  CHECK(eval("str(5.5, 0, -1)") == "5.500000");
  CHECK(eval("str(3, 5, 2)") == " 3.00");
  CHECK(eval("str(2, -5, 1)") == "002.0");
  CHECK(eval("concat(\"a\", \"b\", chr(67))") == "abC");
  CHECK(eval("str(strlen(\"hello\"), 0, 0)") == "5");
  CHECK(eval("substr(\"abcdef\", 2, 3)") == "bcd");
  CHECK(eval("concat(strupr(\"ab\"), strlwr(\"CD\"))") == "ABcd");
  CHECK(eval("str(val(\"2.5\") + asc(\"A\"), 0, 1)") == "67.5");
  CHECK(eval("str(strcmp(\"a\", \"b\"), 0, 0)") == "-1");
  CHECK(eval("str(defined(Nope) + defined(pi_x), 0, 0)") == "0");
  CHECK(eval("str(file_exists(\"colors.inc\"), 0, 0)") == "1");
}

TEST_CASE("constants: true/false/yes/no/on/off, pi, image size, clock", "[lang]") {
  ParseOptions o;
  o.image_width = 320;
  o.image_height = 240;
  o.clock = 0.5;
  ParseResult r = parse_scene_text("#debug str(true + yes + on + false + no + off, 0, 0)\n"
                                   "#debug str(image_width / image_height, 0, 3)\n#debug str(clock, 0, 1)\n"
                                   "#debug str(pi, 0, 5)",
                                   "c.scene", o);
  CHECK(r.messages == "31.3330.53.14159");
}

TEST_CASE("expressions: type errors and domain errors are diagnostics", "[lang]") {
  CHECK(err("#declare A = sqrt(-1);").find("outside its domain") != std::string::npos);
  CHECK(err("#declare A = 2 < <1,2,3>;").find("expected a float, found a vector") != std::string::npos);
  CHECK(err("#declare A = x.w;").find("unknown component 'w'") != std::string::npos);
  CHECK(err("#declare A = substr(\"ab\", 2, 5);").find("out of range") != std::string::npos);
}

TEST_CASE("expressions: after an error inside < >, a later '>' compares again", "[lang]") {
  ParseResult r = parse_scene_text("sphere { <1, Missing, 3>, 1 }\n#declare A = 2 > 1;\n#debug str(A, 0, 0)\n",
                                   "a.scene", ParseOptions{});
  CHECK(r.error_count == 1);
  CHECK(r.diagnostics.find("a.scene:1:14: error: undeclared identifier 'Missing'") != std::string::npos);
  CHECK(r.messages == "1");
}

TEST_CASE("functions: arity and argument kinds come from one table", "[lang]") {
  CHECK(err("#declare A = pow(2);").find("'pow' takes 2 argument(s), 1 given") != std::string::npos);
  CHECK(err("#declare A = select(1, 2);").find("'select' takes 3 to 4 argument(s), 2 given") != std::string::npos);
  CHECK(err("#declare A = max();").find("'max' takes at least 1 argument(s), 0 given") != std::string::npos);
  CHECK(err("#declare A = strlen(3);").find("expected a string argument to 'strlen', found a float") != std::string::npos);
  CHECK(err("#declare A = vlength(\"a\");").find("expected a vector, found a string") != std::string::npos);
  CHECK(err("#declare A = dimensions(1);").find("'dimensions' needs an array, found a float") != std::string::npos);
  CHECK(num("max(1, 7, 3) + min(4, 2) + bitwise_or(1, 2, 4) + select(-1, 10, 20)") == "26.0000");
  CHECK(eval("concat()") == "");
  CHECK(num("defined(Nothing) + defined(pi)") == "0.0000");
  CHECK(eval("#declare B = 1; str(defined(B), 0, 0)") == "1");
}

TEST_CASE("user functions: parameters, implicit x y z, nesting, and the body closes the expression", "[lang]") {
  CHECK(eval("#declare F = function(a, b) { a * 10 + b } str(F(1, 2) * 2, 0, 0)") == "24");
  CHECK(eval("#declare G = function { x + y * z } str(G(1, 2, 3), 0, 0)") == "7");
  CHECK(eval("#declare H = function(x) { x + 1 } #declare K = function(x) { H(x) * 2 } str(K(4), 0, 0)") == "10");
  CHECK(eval("#declare S = function(x) { select(x, -1, 1) } str(S(-3) + S(3), 0, 0)") == "0");
}

TEST_CASE("user functions: math.inc functions are callable", "[lang]") {
  CHECK(eval("#include \"math.inc\"\nconcat(str(even(4), 0, 0), str(odd(4), 0, 0), str(max3(1, 7, 3), 0, 0))") == "107");
}

TEST_CASE("user functions: errors in a body are reported where it is declared, and recovery continues", "[lang]") {
  ParseResult r = parse_scene_text("#declare F = function(a) { a + Q }\n#declare A = 1;\nsphear { }\n", "f.scene",
                                   ParseOptions{});
  CHECK(r.error_count == 2);
  CHECK(r.diagnostics.find("f.scene:1:32: error: undeclared identifier 'Q'") != std::string::npos);
  CHECK(r.diagnostics.find("f.scene:3:1: error: unknown keyword 'sphear'") != std::string::npos);
  ParseResult w = parse_scene_text("#declare F = function(a) { a }\n#declare A = F(1, 2);", "f.scene", ParseOptions{});
  CHECK(w.diagnostics.find("too many arguments to function 'F' (it takes 1)") != std::string::npos);
}

TEST_CASE("functions: min_extent / max_extent match POV-Ray's bounding boxes", "[lang]") {
  // Values printed by POV-Ray 3.7 for the same objects.
  const std::string decl =
      "#declare S = sphere{<1,2,3>,1 scale 2}\n#declare U = union { box{0,1} sphere{<5,0,0>,1} translate y}\n"
      "#declare D = difference { box{-1,1} sphere{0,3} }\n#declare P = plane{y,0}\n";
  CHECK(eval(decl + "concat(vstr(3,min_extent(S),\",\",0,3),\" \",vstr(3,max_extent(S),\",\",0,3))") ==
        "0.000,2.000,4.000 4.000,6.000,8.000");
  CHECK(eval(decl + "concat(vstr(3,min_extent(U),\",\",0,3),\" \",vstr(3,max_extent(U),\",\",0,3))") ==
        "0.000,0.000,-1.000 6.000,2.000,1.000");
  CHECK(eval(decl + "vstr(3,max_extent(D),\",\",0,3)") == "1.000,1.000,1.000");
  CHECK(eval(decl + "vstr(3,min_extent(P),\",\",0,0)") == "-10000000000,-10000000000,-10000000000");
}

TEST_CASE("expressions: a trailing comma in a vector is accepted, as POV-Ray does", "[lang]") {
  CHECK(vec("<0.2, 0.1, 0.5,>") == "0.200,0.100,0.500");
}

TEST_CASE("inside(OBJECT, POINT) follows CSG, transforms and inverse as POV-Ray does", "[lang]") {
  const std::string scene =
      "#declare A = difference { box { -1, 1 } sphere { 0, 0.8 } translate <2, 0, 0> }\n"
      "#declare B = intersection { sphere { 0, 1 } plane { y, 0 } scale 2 }\n"
      "#declare C = sphere { 0, 1 inverse }\n"
      "#declare D = union { cylinder { 0, y, 0.5 } cone { 0, 1, -y, 0 } torus { 3, 0.5 } }\n"
      "#declare S = \"\";\n"
      "#declare S = concat(S, str(inside(A, <2, 0, 0>), 0, 0), str(inside(A, <2.9, 0, 0>), 0, 0), "
      "str(inside(A, <0, 0, 0>), 0, 0));\n"
      "#declare S = concat(S, str(inside(B, <0, -1, 0>), 0, 0), str(inside(B, <0, 1, 0>), 0, 0), "
      "str(inside(B, <1.5, -0.1, 0>), 0, 0));\n"
      "#declare S = concat(S, str(inside(C, <0, 0, 0>), 0, 0), str(inside(C, <5, 0, 0>), 0, 0));\n"
      "#declare S = concat(S, str(inside(D, <0, 0.5, 0>), 0, 0), str(inside(D, <0, -0.5, 0.1>), 0, 0), "
      "str(inside(D, <3, 0, 0>), 0, 0), str(inside(D, <1, 0.5, 0>), 0, 0));\n"
      "#debug S\nsphere { 0, 1 }\n";
  ParseResult r = parse_scene_text(scene, "i.scene", ParseOptions{});
  INFO(r.diagnostics);
  CHECK(r.error_count == 0);
  CHECK(r.messages == "010101011110");  // POV-Ray 3.7 prints the same
  ParseResult bad = parse_scene_text("#declare F = 1;\n#declare X = inside(F, <0,0,0>);", "i.scene", ParseOptions{});
  CHECK(bad.diagnostics.find("'inside' needs an object, found a float") != std::string::npos);
}
