#include "render/json.h"

#include <catch2/catch.hpp>
#include <string>

using namespace solidray;

namespace {

// A member of a parsed object, which must be there.
const JsonValue& member(const JsonValue& v, const char* key) {
  const JsonValue* m = json_member(v, key);
  REQUIRE(m);
  return *m;
}

}  // namespace

TEST_CASE("json: strings escape quotes, backslashes and every control character", "[render][json]") {
  CHECK(json_string("plain") == "\"plain\"");
  CHECK(json_string("say \"hi\"\\") == "\"say \\\"hi\\\"\\\\\"");
  CHECK(json_string("a\nb\tc\rd") == "\"a\\nb\\tc\\rd\"");
  CHECK(json_string(std::string("\x01\x1f\x7f", 3)) == "\"\\u0001\\u001f\\u007f\"");
  CHECK(json_string(std::string("nul\0byte", 8)) == "\"nul\\u0000byte\"");
  for (int c = 0; c < 0x20; c++) {
    const std::string out = json_string(std::string(1, char(c)));
    INFO("control character " << c << ": " << out);
    for (char k : out) CHECK(static_cast<unsigned char>(k) >= 0x20);
  }
}

TEST_CASE("json: UTF-8 passes through, other bytes become U+FFFD", "[render][json]") {
  CHECK(json_string("\xc3\xa9t\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80") ==
        "\"\xc3\xa9t\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80\"");
  CHECK(json_string("caf\xe9") == "\"caf\\ufffd\"");                  // Latin-1
  CHECK(json_string("\xc0\xaf") == "\"\\ufffd\\ufffd\"");             // overlong '/'
  CHECK(json_string("\xed\xa0\x80") == "\"\\ufffd\\ufffd\\ufffd\"");  // a surrogate
  CHECK(json_string("\xe2\x82") == "\"\\ufffd\\ufffd\"");             // cut short
}

TEST_CASE("json: what json_string writes reads back the same", "[render][json]") {
  std::string all;
  for (int c = 1; c < 0x80; c++) all += char(c);
  all += "\xc3\xa9\xf0\x9f\x98\x80";
  const auto v = parse_json(json_string(all));
  REQUIRE(v);
  CHECK(v->kind == JsonValue::Kind::string);
  CHECK(v->string == all);
}

TEST_CASE("json: the reader takes RFC 8259 documents", "[render][json]") {
  const auto v = parse_json(
      " {\"a\": [1, -2.5e3, 0.25, true, false, null], \"b\": {\"c\": \"\\u00e9\\ud83d\\ude00\\/\"}} ");
  REQUIRE(v);
  const JsonValue& a = member(*v, "a");
  REQUIRE(a.kind == JsonValue::Kind::array);
  REQUIRE(a.array.size() == 6);
  CHECK(a.array[0].number == 1.0);
  CHECK(a.array[1].number == -2500.0);
  CHECK(a.array[2].number == 0.25);
  CHECK(a.array[3].boolean);
  CHECK(a.array[4].kind == JsonValue::Kind::boolean);
  CHECK_FALSE(a.array[4].boolean);
  CHECK(a.array[5].kind == JsonValue::Kind::null);
  CHECK(json_string_member(member(*v, "b"), "c") == "\xc3\xa9\xf0\x9f\x98\x80/");
  CHECK(json_member(*v, "missing") == nullptr);
  CHECK(json_string_member(*v, "a") == "");  // not a string
}

TEST_CASE("json: the reader refuses what is not JSON", "[render][json]") {
  for (const char* bad :
       {"", "{", "[1,]", "{\"a\" 1}", "{\"a\": 1,}", "\"open", "\"tab\there\"", "01", "1.", "-", "+1", "0x10",
        "inf", "tru", "[1] [2]", "\"\\x\"", "\"\\ud800\"", "\"\\u12\"", "{1: 2}"}) {
    INFO("'" << bad << "'");
    CHECK_FALSE(parse_json(bad));
  }
  CHECK_FALSE(
      parse_json(std::string(100000, '[') + std::string(100000, ']')));  // too deep, no stack overflow
  CHECK(parse_json(std::string(200, '[') + std::string(200, ']')));
}

TEST_CASE("json: diagnostics carry severity, both ends, feature, include chain and notes", "[render][json]") {
  SourceManager sources;
  const int main_file = sources.add("dir/main \"1\".pov", "#include \"inc.inc\"\n");
  const int inc =
      sources.add("inc.inc", "text { ttf \"a.ttf\" \"hi\" 1, 0 }\n", SourceLoc{main_file, 1, 1, 0});
  Diagnostic unsupported;
  unsupported.begin = {inc, 1, 1, 0};
  unsupported.end = {inc, 1, 5, 4};
  unsupported.message = "'text' is not supported by solidray yet";
  unsupported.feature = "text";
  unsupported.notes = {{{main_file, 1, 10, 9}, "included here"}, {{}, "a note with no place"}};
  Diagnostic warning;
  warning.severity = Severity::warning;
  warning.begin = {main_file, 1, 1, 0};  // no end: it ends where it begins
  warning.message = "tab\there \"quoted\"\n";
  Diagnostic placeless;
  placeless.severity = Severity::note;
  placeless.message = "too many errors; parsing stopped";

  const std::string text = diagnostics_json("dir/main \"1\".pov", {unsupported, warning, placeless}, sources);
  INFO(text);
  const auto doc = parse_json(text);
  REQUIRE(doc);
  CHECK(json_string_member(*doc, "format") == "solidray-diagnostics");
  CHECK(member(*doc, "version").number == 1);
  CHECK(json_string_member(*doc, "scene") == "dir/main \"1\".pov");
  CHECK(member(*doc, "errors").number == 1);
  CHECK(member(*doc, "warnings").number == 1);
  const JsonValue& list = member(*doc, "diagnostics");
  REQUIRE(list.array.size() == 3);

  const JsonValue& d = list.array[0];
  CHECK(json_string_member(d, "severity") == "error");
  CHECK(json_string_member(d, "file") == "inc.inc");
  CHECK(member(d, "line").number == 1);
  CHECK(member(d, "col").number == 1);
  CHECK(member(d, "end_line").number == 1);
  CHECK(member(d, "end_col").number == 5);
  CHECK(json_string_member(d, "message") == unsupported.message);
  CHECK(json_string_member(d, "feature") == "text");
  const JsonValue& chain = member(d, "included_from");
  REQUIRE(chain.array.size() == 1);
  CHECK(json_string_member(chain.array[0], "file") == "dir/main \"1\".pov");
  CHECK(member(chain.array[0], "line").number == 1);
  const JsonValue& notes = member(d, "notes");
  REQUIRE(notes.array.size() == 2);
  CHECK(json_string_member(notes.array[0], "file") == "dir/main \"1\".pov");
  CHECK(member(notes.array[0], "col").number == 10);
  CHECK(json_string_member(notes.array[0], "message") == "included here");
  CHECK(member(notes.array[1], "file").kind == JsonValue::Kind::null);
  CHECK(member(notes.array[1], "line").number == 0);

  const JsonValue& w = list.array[1];
  CHECK(json_string_member(w, "severity") == "warning");
  CHECK(json_string_member(w, "message") == warning.message);
  CHECK(member(w, "end_col").number == 1);
  CHECK(json_member(w, "feature") == nullptr);  // only where one is set
  CHECK(member(w, "included_from").array.empty());

  const JsonValue& n = list.array[2];
  CHECK(json_string_member(n, "severity") == "note");
  CHECK(member(n, "file").kind == JsonValue::Kind::null);
  CHECK(member(n, "end_line").number == 0);
}

TEST_CASE("json: no diagnostics is an empty list", "[render][json]") {
  const auto doc = parse_json(diagnostics_json("a.pov", {}, SourceManager{}));
  REQUIRE(doc);
  CHECK(member(*doc, "diagnostics").array.empty());
  CHECK(member(*doc, "errors").number == 0);
}
