#include "render/report_html.h"

#include <catch2/catch.hpp>

using namespace solidray;

TEST_CASE("report: text is escaped for element content and attributes", "[render]") {
  CHECK(html_escape("a<b>&\"c'") == "a&lt;b&gt;&amp;&quot;c&#39;");
}

TEST_CASE("report: numbers are rounded for people", "[render]") {
  CHECK(round_for_people(42.61234) == "42.6");
  CHECK(round_for_people(0.0041234, 2) == "0.0041");
  CHECK(round_for_people(123456.7) == "123457");
  CHECK(round_for_people(0.0) == "0");
  CHECK(round_for_people(3e-7, 2) == "3.0e-07");
  CHECK(round_for_people(kInfinity) == "∞");
}

TEST_CASE("report: command lines are quoted as a shell reads them", "[render]") {
  CHECK(shell_command({"povray", "+Ia b.pov", "Declare=X=1", "it's"}) == "povray '+Ia b.pov' Declare=X=1 'it'\\''s'");
  CHECK(shell_command({"x", ""}) == "x ''");
}

TEST_CASE("report: POV-Ray's warnings are read from its log, wrapped lines joined", "[render]") {
  const std::string log =
      "  Warning Stream to console.......On\n"
      "==== [Parsing...] ====\n"
      "File 'w.pov' line 4: Parse Warning: hello warning\n"
      "debug text\n"
      "Parse Warning: assumed_gamma not specified, so gamma_correction is turned off\n"
      " for compatibility with this pre POV-Ray 3.7 scene.\n"
      "----\n"
      "Possible Parse Error: something odd\n";
  const std::vector<std::string> w = povray_log_warnings(log);
  REQUIRE(w.size() == 3);
  CHECK(w[0] == "File 'w.pov' line 4: Parse Warning: hello warning");
  CHECK(w[1] == "Parse Warning: assumed_gamma not specified, so gamma_correction is turned off for compatibility "
                "with this pre POV-Ray 3.7 scene.");
  CHECK(w[2] == "Possible Parse Error: something odd");
}

TEST_CASE("report: solidray's warnings are its 'warning:' lines", "[render]") {
  const std::string log = "a.pov:3:5: warning: unused parameter\n  sphere { 0, 1 foo }\n      ^~~\n"
                          "solidray: warning: --max-depth is not passed to povray\n";
  const std::vector<std::string> w = solidray_log_warnings(log);
  REQUIRE(w.size() == 2);
  CHECK(w[0] == "a.pov:3:5: warning: unused parameter");
}

TEST_CASE("report: solidray's warnings are read from its --json document too", "[render]") {
  const std::string json = R"({"format": "solidray-diagnostics", "version": 1, "diagnostics": [
    {"severity": "warning", "file": "w.pov", "line": 4, "col": 1, "message": "hello warning"},
    {"severity": "error", "file": "w.pov", "line": 5, "col": 2, "message": "bad"}]})";
  const std::vector<std::string> w = solidray_json_warnings(json);
  REQUIRE(w.size() == 1);
  CHECK(w[0] == "w.pov:4:1: warning: hello warning");
  CHECK(solidray_json_warnings("not json").empty());
}

TEST_CASE("report: the scene's name and paths are escaped in report.html", "[render]") {
  ComparePage page;
  page.scene_name = "<script>alert(1)</script>.pov";
  page.scene_path = "/tmp/a&b/" + page.scene_name;
  page.povray_command = {"povray", "+I</script>"};
  page.metrics.worst = {{1, 2, 30.0}};
  const std::string html = compare_report_html(page);
  CHECK(html.find("<script>alert") == std::string::npos);
  CHECK(html.find("&lt;script&gt;alert(1)&lt;/script&gt;.pov") != std::string::npos);
  CHECK(html.find("/tmp/a&amp;b/") != std::string::npos);
  CHECK(html.find("\"worst\": [{\"x\": 1, \"y\": 2, \"error\": 30}]") != std::string::npos);
}

TEST_CASE("report: the corpus page escapes rows and links each compared scene to its report", "[render]") {
  CorpusPage page;
  page.dir = "/x";
  page.counts = {{"matched", 1}, {"error", 1}};
  page.rows = {{"a.pov", "matched", "PSNR inf", 0.5, kInfinity, "a/report.html"},
               {"b<1>.pov", "error", "expected '}'", 0.1, -1.0, ""}};
  const std::string html = corpus_summary_html(page);
  CHECK(html.find("<a href=\"a/report.html\">a.pov</a>") != std::string::npos);
  CHECK(html.find("b&lt;1&gt;.pov") != std::string::npos);
  CHECK(html.find("<tr data-outcome=\"error\">") != std::string::npos);
  CHECK(html.find(">identical<") != std::string::npos);
}
