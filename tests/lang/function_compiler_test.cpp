#include "lang/parser.h"

#include <catch2/catch.hpp>

#include <random>
#include <string>

using namespace solidray;

namespace {

// What #debug prints for the scene text (which must parse without errors).
std::string run(const std::string& text) {
  ParseResult r = parse_scene_text(text, "f.scene", ParseOptions{});
  INFO(text << "\n" << r.diagnostics);
  REQUIRE(r.error_count == 0);
  return r.messages;
}

std::string value(const std::string& decl, const std::string& call) {
  return run(decl + "\n#debug str(" + call + ", 0, 6)\n");
}

std::string errors(const std::string& text) { return parse_scene_text(text, "f.scene", ParseOptions{}).diagnostics; }

// A random expression of P0, P1, P2 in the language common to functions and the scene language
// (no '=': the scene language compares with a tolerance, functions exactly).
std::string random_expr(std::mt19937& rng, int depth) {
  std::uniform_int_distribution<int> pick(0, depth <= 0 ? 3 : 17);
  std::uniform_real_distribution<double> num(-3.0, 3.0);
  auto sub = [&] { return random_expr(rng, depth - 1); };
  switch (pick(rng)) {
    case 0: return "P0";
    case 1: return "P1";
    case 2: return "P2";
    case 3: return std::to_string(num(rng));
    case 4: return "(" + sub() + " + " + sub() + ")";
    case 5: return "(" + sub() + " - " + sub() + ")";
    case 6: return "(" + sub() + " * " + sub() + ")";
    case 7: return "(" + sub() + " / (abs(" + sub() + ") + 0.5))";
    case 8: return "-" + sub();
    case 9: return "sin(" + sub() + ")";
    case 10: return "sqrt(abs(" + sub() + "))";
    case 11: return "min(" + sub() + ", " + sub() + ", " + sub() + ")";
    case 12: return "max(" + sub() + ", " + sub() + ")";
    case 13: return "select(" + sub() + ", " + sub() + ", " + sub() + ")";
    case 14: return "select(" + sub() + ", " + sub() + ", " + sub() + ", " + sub() + ")";
    case 15: return "((" + sub() + ") < (" + sub() + "))";
    case 16: return "((" + sub() + " > 0.5) | (" + sub() + " < -1))";
    default: return "atan2(" + sub() + ", " + sub() + ") * floor(" + sub() + ")";
  }
}

// The expression with its parameters P0, P1, P2 replaced by the numbers.
std::string substitute(std::string e, const std::string (&values)[3]) {
  for (int i = 0; i < 3; i++) {
    const std::string name = "P" + std::to_string(i);
    for (size_t at = e.find(name); at != std::string::npos; at = e.find(name, at))
      e.replace(at, name.size(), "(" + values[i] + ")");
  }
  return e;
}

}  // namespace

TEST_CASE("function compiler: compiled functions agree with the scene language on random expressions", "[lang]") {
  const unsigned seed = 20261218;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> arg(-2.0, 2.0);
  for (int i = 0; i < 60; i++) {
    const std::string e = random_expr(rng, 4);
    const std::string values[3] = {std::to_string(arg(rng)), std::to_string(arg(rng)), std::to_string(arg(rng))};
    const std::string args = values[0] + ", " + values[1] + ", " + values[2];
    INFO("seed " << seed << " case " << i << ": " << e);
    const std::string text = "#declare F = function(P0, P1, P2) { " + e + " }\n#debug concat(str(F(" + args +
                             "), 0, 9), \" \", str(" + substitute(e, values) + ", 0, 9))\n";
    const std::string out = run(text);
    const size_t space = out.find(' ');
    REQUIRE(space != std::string::npos);
    CHECK(out.substr(0, space) == out.substr(space + 1));
  }
}

TEST_CASE("function compiler: POV-Ray's function language, hand-computed", "[lang]") {
  // Precedence and unary minus.
  CHECK(value("#declare F = function(a) { 2 + 3 * a - -a / 2 }", "F(4)") == "16.000000");
  // Comparisons are exact in functions (the scene language's '=' has a tolerance).
  CHECK(value("#declare F = function(a) { a = 1 }", "F(1 + 1e-12)") == "0.000000");
  CHECK(value("#declare F = function(a, b) { (a < b) + (a <= b) * 2 + (a != b) * 4 }", "F(1, 2)") == "7.000000");
  // select with 3 and 4 arguments.
  CHECK(value("#declare F = function(a) { select(a, 1, 2, 3) }", "F(-1)*100 + F(0)*10 + F(5)") == "123.000000");
  CHECK(value("#declare F = function(a) { select(a, 1, 2) }", "F(-1)*10 + F(0)") == "12.000000");
  // sum and prod with their own counters, nested.
  CHECK(value("#declare F = function(n) { sum(i, 1, n, i * i) }", "F(4)") == "30.000000");
  CHECK(value("#declare F = function(n) { prod(i, 1, n, sum(j, 1, i, 1)) }", "F(5)") == "120.000000");
  // x and u, y and v name one register each; one no parameter names is 0.
  CHECK(value("#declare F = function { u * 100 + v * 10 + z }", "F(1, 2, 3)") == "123.000000");
  CHECK(value("#declare F = function(a, b) { x + y + z + a }", "F(5, 6)") == "5.000000");
  // Declared floats are constants; declared functions are called; pi, radians, degrees.
  CHECK(value("#declare K = 3; #declare G = function(a) { a * K } #declare F = function { G(x) + 1 }", "F(2, 0, 0)") ==
        "7.000000");
  CHECK(value("#declare F = function { radians(180) - pi + degrees(pi) }", "F(0, 0, 0)") == "180.000000");
  CHECK(value("#declare F = function(a) { pow(a, 3) + sqr(a) + mod(7, a) + div(7, a) + int(-2.5) + abs(-1) }", "F(2)") ==
        "15.000000");  // 8 + 4 + 1 + 3 - 2 + 1
}

TEST_CASE("function compiler: internal functions as functions.inc declares them", "[lang]") {
  CHECK(value("#include \"functions.inc\"", "f_sphere(3, 4, 0, 1)") == "4.000000");
  CHECK(value("#include \"functions.inc\"", "f_torus(3, 0, 0, 2, 0.5)") == "0.500000");
  CHECK(value("#include \"functions.inc\"\n#declare F = function { f_r(x, y, z) * 2 }", "F(0, 3, 4)") == "10.000000");
}

TEST_CASE("function compiler: bad functions give errors at their declaration", "[lang]") {
  CHECK(errors("#declare F = function(a) { a + Q }\n").find("f.scene:1:32: error: undeclared identifier 'Q'") !=
        std::string::npos);
  CHECK(errors("#declare G = function(a) { a }\n#declare F = function { G(x, y) }\n")
            .find("f.scene:2:25: error: function 'G' takes 1 argument(s), 2 given") != std::string::npos);
  CHECK(errors("#declare F = function { !x }\n").find("f.scene:1:25: error: '!' cannot be used in a function") !=
        std::string::npos);
  CHECK(errors("#declare V = <1, 2, 3>;\n#declare F = function { V }\n")
            .find("f.scene:2:25: error: a function can use only floats and functions; 'V' is a vector") != std::string::npos);
  CHECK(errors("#declare F = function { vlength(x) }\n").find("f.scene:1:25: error: 'vlength' cannot be used in a function") !=
        std::string::npos);
  CHECK(errors("#declare F = function { select(x, 1) }\n").find("f.scene:1:36: error: expected ','") != std::string::npos);
  CHECK(errors("#declare F = function { x + }\n").find("f.scene:1:29: error: expected an expression in the function") !=
        std::string::npos);
  // A function cannot call itself: the name is not declared yet in its own body.
  CHECK(errors("#declare R = function { R(x, y, z) }\n").find("f.scene:1:25: error: undeclared identifier 'R'") !=
        std::string::npos);
}
