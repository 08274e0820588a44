#include "lang/lexer.h"

#include <catch2/catch.hpp>

using namespace solidray;

TEST_CASE("lexer: tokens carry kind, text and 1-based line/column", "[lang]") {
  auto toks = lex("sphere {\n  <0, .5>, 1e-3 }", 0);
  REQUIRE(toks.size() == 11);
  CHECK(toks[0].kind == TokenKind::keyword);
  CHECK(toks[0].text == "sphere");
  CHECK(toks[0].loc.line == 1);
  CHECK(toks[0].loc.col == 1);
  CHECK(toks[1].text == "{");
  CHECK(toks[2].text == "<");
  CHECK(toks[2].loc.line == 2);
  CHECK(toks[2].loc.col == 3);
  CHECK(toks[2].loc.offset == 11);
  CHECK(toks[5].kind == TokenKind::number);
  CHECK(toks[5].number == Approx(0.5));
  CHECK(toks[8].number == Approx(1e-3));
  CHECK(toks[10].kind == TokenKind::end_of_file);
}

TEST_CASE("lexer: identifiers, directives and two-character operators", "[lang]") {
  auto toks = lex("#declare My_Var = a <= b != c >= d;", 0);
  CHECK(toks[0].kind == TokenKind::directive);
  CHECK(directive_name(toks[0]) == "declare");
  CHECK(toks[1].kind == TokenKind::identifier);
  CHECK(toks[1].text == "My_Var");
  CHECK(toks[4].text == "<=");
  CHECK(toks[6].text == "!=");
  CHECK(toks[8].text == ">=");
}

TEST_CASE("lexer: line comments and nested block comments are skipped", "[lang]") {
  auto toks = lex("a // one\n/* two /* nested */ still */ b", 0);
  REQUIRE(toks.size() == 3);
  CHECK(toks[1].text == "b");
  CHECK(toks[1].loc.line == 2);
}

TEST_CASE("lexer: strings keep their quotes and decode escapes", "[lang]") {
  auto toks = lex(R"("a\"b\n\\")", 0);
  REQUIRE(toks[0].kind == TokenKind::string);
  CHECK(decode_string(toks[0].text) == "a\"b\n\\");
}

TEST_CASE("lexer: errors become tokens, the lexer never prints", "[lang]") {
  auto toks = lex("\"open\n x /* never closed", 0);
  CHECK(toks[0].kind == TokenKind::error);
  CHECK(std::string(toks[0].error).find("closing") != std::string::npos);
  auto t2 = lex("a @ b", 0);
  CHECK(t2[1].kind == TokenKind::error);
  CHECK(t2[1].loc.col == 3);
  auto t3 = lex("/* open", 0);
  CHECK(t3[0].kind == TokenKind::error);
  auto t4 = lex("# }", 0);  // a bare '#' is a nameless directive (POV-Ray ignores it)
  CHECK(t4[0].kind == TokenKind::directive);
  CHECK(directive_name(t4[0]).empty());
}
