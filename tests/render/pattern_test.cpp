#include "render/pattern.h"
#include "lang/parser.h"

#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <string>

#include "render/image.h"
#include "render/image_io.h"
#include "render/image_map.h"
#include "render/noise.h"
#include "tests/oracle.h"

using namespace solidray;
using solidray::test::have_povray;

namespace {

PatternDesc pattern(PatternKind kind) { return make_pattern(kind); }

Color rgb(double r, double g, double b) { return Color{Vec3(r, g, b)}; }

PigmentDesc pigment_of(const PatternDesc& p, std::vector<ColorMapEntry> map = {}) {
  PigmentDesc d;
  d.pattern = p;
  d.color_map = std::move(map);
  return d;
}

// ---- POV-Ray comparison helpers ---------------------------------------------------------------

constexpr int kWidth = 80, kHeight = 60;

// Renders the plane z=0 with each of the given modifier texts (pigment, normal, finish), seen by
// an orthographic camera covering x in [-2,2] and y in [-1.5,1.5] and lit by a parallel white
// light from <-1,1,-1> (oblique, so that bumps show). povray's start-up dominates its run time, so
// all cases share one wide picture: case k is a strip of the plane clipped to local x in [-2,2]
// and moved (with its texture) to its own place. Returns 8-bit values / 255 per case, or nothing
// if povray failed.
std::optional<std::vector<Image>> render_pov(const std::vector<std::string>& bodies) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("solidray_pattern_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int n = static_cast<int>(bodies.size());
  {
    std::ofstream f(dir / "t.pov");
    f << "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n"
      << "camera { orthographic location <0,0,-1> look_at 0 right " << 4 * n << "*x up 3*y }\n"
      << "light_source { <-1000,1000,-1000> rgb 1 parallel point_at <0,0,0> }\n";
    for (int k = 0; k < n; k++) {
      f << "plane { z, 0 " << bodies[k] << " clipped_by { box { <-2,-2,-1>, <2,2,1> } } translate <"
        << 4 * k - 2 * n + 2 << ",0,0> }\n";
    }
  }
  const std::string cmd = "cd '" + dir.string() + "' && povray +It.pov +Ot.png +FN8 +W" +
                          std::to_string(kWidth * n) + " +H" + std::to_string(kHeight) + " -A -D >t.log 2>&1";
  std::optional<std::vector<Image>> out;
  std::string error;
  std::optional<Image> image;
  // One retry: on a machine shared with other jobs povray has been seen to fail once in a while.
  for (int attempt = 0; attempt < 2 && !image; attempt++) {
    if (std::system(cmd.c_str()) == 0) image = read_image((dir / "t.png").string(), error);
    if (!image) {
      std::ifstream log(dir / "t.log");
      const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
      WARN("povray attempt " << attempt + 1 << " failed: " << error << "\n"
                             << text.substr(text.size() > 2000 ? text.size() - 2000 : 0));
    }
  }
  if (image && image->width == kWidth * n && image->height == kHeight) {
    out.emplace();
    for (int k = 0; k < n; k++) {
      Image strip = make_image(kWidth, kHeight);
      for (int j = 0; j < kHeight; j++)
        for (int i = 0; i < kWidth; i++) pixel(strip, i, j) = pixel(*image, k * kWidth + i, j);
      out->push_back(std::move(strip));
    }
  }
  fs::remove_all(dir);
  return out;
}

// Plane modifiers for a flat-lit pigment: the pixel shows the pigment colour times its opacity.
std::string flat(const std::string& pigment) {
  return "pigment { " + pigment + " } finish { ambient 1 diffuse 0 }";
}

// Plane modifiers for a white, diffusely lit plane with a normal: the pixel shows N.L.
std::string lit(const std::string& normal) {
  return "pigment { rgb 1 } normal { " + normal + " } finish { ambient 0 diffuse 1 }";
}

// Our picture of lit(): light from <-1,1,-1>, the plane's normal facing the camera is -z.
Image render_ours_normal(const NormalDesc& nd, const std::vector<NormalDesc>& pool = {}) {
  Image img = make_image(kWidth, kHeight);
  for (int j = 0; j < kHeight; j++) {
    for (int i = 0; i < kWidth; i++) {
      const double x0 = (i + 0.5) / kWidth - 0.5, y0 = 0.5 - (j + 0.5) / kHeight;
      const Vec3 n = perturb_normal(nd, pool, Vec3(4.0 * x0, 3.0 * y0, 0.0), Vec3(0, 0, -1));
      const double cos_l = glm::dot(n, glm::normalize(Vec3(-1, 1, -1)));
      const float v = encode_srgb8(cos_l < 1e-10 ? 0.0 : cos_l) / 255.0f;
      pixel(img, i, j) = glm::vec3(v);
    }
  }
  return img;
}

// The same picture from our evaluator: pixel centre -> point on the plane -> pigment colour.
Image render_ours(const PigmentDesc& pig, const std::vector<PigmentDesc>& pool = {}) {
  Image img = make_image(kWidth, kHeight);
  for (int j = 0; j < kHeight; j++) {
    for (int i = 0; i < kWidth; i++) {
      const double x0 = (i + 0.5) / kWidth - 0.5, y0 = 0.5 - (j + 0.5) / kHeight;
      const Color c = evaluate_pigment(pig, pool, Vec3(4.0 * x0, 3.0 * y0, 0.0));
      // Ambient-only shading: colour times opacity; the black background adds nothing.
      const Vec3 v = c.rgb * (1.0 - c.filter - c.transmit);
      for (int k = 0; k < 3; k++) pixel(img, i, j)[k] = encode_srgb8(v[k]) / 255.0f;
    }
  }
  return img;
}

// Share of pixels whose three 8-bit channels all lie within 1 of each other.
double agreement(const Image& a, const Image& b) {
  int ok = 0;
  for (size_t p = 0; p < a.pixels.size(); p++) {
    bool same = true;
    for (int k = 0; k < 3; k++)
      same =
          same && std::abs(std::lround(a.pixels[p][k] * 255.0f) - std::lround(b.pixels[p][k] * 255.0f)) <= 1;
    ok += same;
  }
  return double(ok) / a.pixels.size();
}

// The scene solidray's parser makes of one plane with the given modifiers (the same text
// POV-Ray renders), so the comparisons below test the parser and the evaluator together.
SceneDesc parsed_plane(const std::string& modifiers) {
  const ParseResult r = parse_scene_text(
      "#version 3.7;\nglobal_settings { assumed_gamma 1 }\nplane { z, 0 " + modifiers + " }\n", "p.pov", ParseOptions{});
  INFO(modifiers << "\n" << r.diagnostics);
  REQUIRE(r.scene);
  return *r.scene;
}

// Our picture of flat(body): the parsed pigment evaluated on the plane.
Image render_ours_pigment(const std::string& body) {
  const SceneDesc s = parsed_plane("pigment { " + body + " }");
  const Material& m = s.materials[s.shapes.shapes[0].material];
  return render_ours(m.layers.front().pigment, s.pigment_pool);
}

// Our picture of lit(body): the parsed normal perturbing the plane's.
Image render_ours_lit(const std::string& body) {
  const SceneDesc s = parsed_plane("normal { " + body + " }");
  const Material& m = s.materials[s.shapes.shapes[0].material];
  REQUIRE(m.layers.front().normal);
  return render_ours_normal(*m.layers.front().normal, s.normal_pool);
}

}  // namespace

// ---- Unit behaviour ----------------------------------------------------------------------------

TEST_CASE("checker: parity of the sum of cell indices, nudged by EPSILON", "[pattern]") {
  const PatternDesc c = pattern(PatternKind::checker);
  CHECK(pattern_value(c, {0.5, 0.5, 0.5}) == 0.0);
  CHECK(pattern_value(c, {1.5, 0.5, 0.5}) == 1.0);
  CHECK(pattern_value(c, {-0.5, 0.5, 0.5}) == 1.0);
  CHECK(pattern_value(c, {-0.5, -0.5, 0.5}) == 0.0);
  CHECK(pattern_value(c, {1.0 - 1e-11, 0.5, 0.5}) == 1.0);  // within EPSILON of the next cell
  CHECK(pattern_value(c, {2.5, 3.5, -3.5}) == 1.0);
}

TEST_CASE("gradient: ramp along the direction, wrapped into [0,1] like POV-Ray", "[pattern]") {
  PatternDesc g = pattern(PatternKind::gradient);
  CHECK(pattern_value(g, {0.25, 7, 7}) == Approx(0.25));
  CHECK(pattern_value(g, {1.25, 0, 0}) == Approx(0.25));
  CHECK(pattern_value(g, {-0.25, 0, 0}) == Approx(0.75));
  CHECK(pattern_value(g, {1.0, 0, 0}) == 1.0);  // exactly 1 is not wrapped (fmod by 1.00001)
  g.gradient = glm::normalize(Vec3(0, 2, 0));
  CHECK(pattern_value(g, {5, 0.4, 5}) == Approx(0.4));
  g.transform = scaling(Vec3(2.0));  // `scale 2` stretches the ramp
  CHECK(pattern_value(g, {0, 0.5, 0}) == Approx(0.25));
}

TEST_CASE("wave types reshape the ramp after frequency and phase", "[pattern]") {
  PatternDesc g = pattern(PatternKind::gradient);
  const Vec3 p{0.2, 0, 0};
  g.wave = WaveType::triangle;
  CHECK(pattern_value(g, p) == Approx(0.4));
  CHECK(pattern_value(g, {0.8, 0, 0}) == Approx(0.4));
  g.wave = WaveType::sine;
  CHECK(pattern_value(g, p) == Approx((1 + std::sin(2 * kPi * 0.2)) / 2));
  g.wave = WaveType::scallop;
  CHECK(pattern_value(g, p) == Approx(std::fabs(std::sin(kPi * 0.2))));
  g.wave = WaveType::cubic;
  CHECK(pattern_value(g, p) == Approx(0.2 * 0.2 * (3 - 0.4)));
  g.wave = WaveType::poly;
  g.exponent = 3;
  CHECK(pattern_value(g, p) == Approx(0.008));
  g.wave = WaveType::ramp;
  g.frequency = 3;
  g.phase = 0.1;
  CHECK(pattern_value(g, p) == Approx(0.7));
  g.frequency = -1;  // negative frequency runs the ramp backwards
  g.phase = 0;
  CHECK(pattern_value(g, p) == Approx(0.8));
}

TEST_CASE("color_map: POV's search and interpolation, filter and transmit included", "[pattern]") {
  const std::vector<ColorMapEntry> map = {{0.2, Color{Vec3(1, 0, 0), 0.0, 0.0}},
                                          {0.6, Color{Vec3(0, 0, 1), 0.4, 0.8}},
                                          {0.6, Color{Vec3(0, 1, 0), 0.0, 0.0}},
                                          {0.9, Color{Vec3(1, 1, 1), 1.0, 0.0}}};
  const Color below = color_map_lookup(map, 0.1);  // before the first entry: the first colour
  CHECK(below.rgb == Vec3(1, 0, 0));
  const Color mid = color_map_lookup(map, 0.4);
  CHECK(mid.rgb.x == Approx(0.5));
  CHECK(mid.rgb.z == Approx(0.5));
  CHECK(mid.filter == Approx(0.2));
  CHECK(mid.transmit == Approx(0.4));
  // Two entries at one value make a sharp edge: at the value itself the first one wins. Entry
  // values are single precision, as in POV: 0.6 is stored as 0.6f = 0.60000002.
  CHECK(color_map_lookup(map, double(0.6f)).rgb == Vec3(0, 0, 1));
  CHECK(color_map_lookup(map, 0.6).rgb.z < 1.0);  // just below 0.6f: still blending
  CHECK(color_map_lookup(map, 0.6000001).rgb.y == Approx(1.0).margin(1e-5));
  CHECK(color_map_lookup(map, 0.95).filter == 1.0);  // past the last entry: the last colour
}

TEST_CASE("map_span: entry pair and weight for any map (texture_map, pigment_map)", "[pattern]") {
  struct Entry {
    double value;
  };
  const std::vector<Entry> map = {{0.0}, {0.5}, {0.5}, {1.0}};
  const MapSpan a = map_span(map, 0.25);
  CHECK((a.prev == 0 && a.cur == 1));
  CHECK(a.weight == Approx(0.5));
  const MapSpan b = map_span(map, 0.5);
  CHECK((b.prev == 1 && b.cur == 1 && b.weight == 1.0));
  const MapSpan c = map_span(map, 0.75);
  CHECK((c.prev == 2 && c.cur == 3));
  CHECK(c.weight == Approx(0.5));
  CHECK(map_span(map, -1.0).cur == 0);
  CHECK(map_span(map, 2.0).cur == 3);
}

TEST_CASE("default maps: pattern colour lists and built-in maps", "[pattern]") {
  PigmentDesc checker = pigment_of(pattern(PatternKind::checker));
  CHECK(evaluate_pigment(checker, {}, {0.5, 0.5, 0.5}).rgb == Vec3(0, 0, 1));  // POV: blue, green
  CHECK(evaluate_pigment(checker, {}, {1.5, 0.5, 0.5}).rgb == Vec3(0, 1, 0));
  checker.color_map = color_list_map(PatternKind::checker, {rgb(1, 1, 1)});
  CHECK(evaluate_pigment(checker, {}, {0.5, 0.5, 0.5}).rgb == Vec3(1, 1, 1));
  CHECK(evaluate_pigment(checker, {}, {1.5, 0.5, 0.5}).rgb == Vec3(0, 1, 0));
  CHECK(default_color_map(PatternKind::hexagon).size() == 3);
  CHECK(default_wave(PatternKind::marble) == WaveType::triangle);
  CHECK(default_frequency(PatternKind::brick) == 0.0);
  const PigmentDesc plain = [] {
    PigmentDesc d;
    d.color = rgb(0.3, 0.2, 0.1);
    return d;
  }();
  CHECK(evaluate_pigment(plain, {}, {9, 9, 9}).rgb == Vec3(0.3, 0.2, 0.1));
}

TEST_CASE("pigment_map: nested pigments see the outer pattern's space", "[pattern]") {
  std::vector<PigmentDesc> pool(2);
  pool[0] = pigment_of(pattern(PatternKind::gradient), {{0, rgb(0, 0, 0)}, {1, rgb(1, 1, 1)}});
  pool[1].color = rgb(1, 0, 0);
  PigmentDesc outer = pigment_of(pattern(PatternKind::checker));
  outer.pigment_map = {{0, 0}, {1, 1}};
  outer.pattern.transform = scaling(Vec3(2.0));
  // Cell (0,0,0) of the scaled checker: the gradient sees x/2.
  CHECK(evaluate_pigment(outer, pool, {1.0, 0.5, 0.5}).rgb.x == Approx(0.5));
  CHECK(evaluate_pigment(outer, pool, {3.0, 0.5, 0.5}).rgb == Vec3(1, 0, 0));
  CHECK_FALSE(pigment_has_filter(outer, pool));
  pool[1].color.transmit = 0.5;
  CHECK(pigment_has_filter(outer, pool));
  outer.pigment_map[1].pigment = 7;  // a dangling index is black, not a crash
  CHECK(evaluate_pigment(outer, pool, {3.0, 0.5, 0.5}).rgb == Vec3(0, 0, 0));
}

TEST_CASE("noise: range and statistics match POV-Ray's generator 2", "[pattern]") {
  // POV-Ray 3.7 measured on 4000 random points in [-50,50]^3 (bozo, and the x/y components of the
  // turbulence warp): noise mean 0.507, sd 0.1275; DNoise component mean -0.017, sd 0.26.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-50, 50);
  double s = 0, s2 = 0, d = 0, d2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; i++) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const double v = noise(p, 2);
    REQUIRE(v >= 0.0);
    REQUIRE(v <= 1.0);
    s += v;
    s2 += v * v;
    const Vec3 g = dnoise(p);
    d += g.x;
    d2 += g.x * g.x;
  }
  const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  const double dmean = d / n, dsd = std::sqrt(d2 / n - dmean * dmean);
  CHECK(mean == Approx(0.507).margin(0.006));
  CHECK(sd == Approx(0.1275).margin(0.006));
  CHECK(dmean == Approx(-0.017).margin(0.01));
  CHECK(dsd == Approx(0.26).margin(0.01));
  CHECK(noise({0.0, 0.0, 0.0}) == noise({4096.0, 0.0, 0.0}));  // POV's lattice period
}

TEST_CASE("noise patterns: value statistics match POV-Ray's", "[pattern]") {
  // mean and sd of each pattern over 4000 random points in [-50,50]^3, printed by povray 3.7.0.10
  // (#debug of function { pattern { ... } }); ours use other points, hence the margins.
  struct Reference {
    const char* name;
    PatternDesc pattern;
    double mean, sd;
  };
  PatternDesc turbulent = pattern(PatternKind::bozo);
  turbulent.has_turbulence = true;
  turbulent.turbulence.amount = Vec3(0.5);
  PatternDesc solid = pattern(PatternKind::crackle);
  solid.crackle_solid = true;
  const Reference refs[] = {{"bozo", pattern(PatternKind::bozo), 0.5072, 0.1275},
                            {"granite", pattern(PatternKind::granite), 0.3980, 0.1599},
                            {"wrinkles", pattern(PatternKind::wrinkles), 0.5112, 0.1428},
                            {"dents", pattern(PatternKind::dents), 0.1553, 0.1087},
                            {"agate", pattern(PatternKind::agate), 0.5486, 0.3427},
                            {"bozo turbulence 0.5", turbulent, 0.5071, 0.1200},
                            {"crackle solid", solid, 0.5071, 0.1264}};
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-50, 50);
  std::vector<Vec3> points(20000);
  for (Vec3& p : points) p = Vec3(u(rng), u(rng), u(rng));
  for (const Reference& r : refs) {
    double s = 0, s2 = 0;
    for (const Vec3& p : points) {
      const double v = pattern_value(r.pattern, p);
      s += v;
      s2 += v * v;
    }
    const double mean = s / points.size(), sd = std::sqrt(s2 / points.size() - mean * mean);
    INFO(r.name << ": mean " << mean << " (POV " << r.mean << "), sd " << sd << " (POV " << r.sd << ")");
    CHECK(mean == Approx(r.mean).margin(0.012));
    CHECK(sd == Approx(r.sd).margin(0.012));
  }
  // The x component of 3-octave vector turbulence: POV mean -0.031, sd 0.300.
  Turbulence three;
  three.octaves = 3;
  double s = 0, s2 = 0;
  for (const Vec3& p : points) {
    const double v = dturbulence(p, three).x;
    s += v;
    s2 += v * v;
  }
  const double mean = s / points.size();
  CHECK(mean == Approx(-0.031).margin(0.015));
  CHECK(std::sqrt(s2 / points.size() - mean * mean) == Approx(0.300).margin(0.015));
}

TEST_CASE("noise: generator 3 and cell hashes reproduce POV-Ray's values", "[pattern]") {
  // Values printed by povray 3.7.0.10 with #debug str(f(x,y,z),0,14) of function{pattern{...}}.
  const Vec3 p{0.3, -1.7, 2.2};
  PatternDesc bozo3 = pattern(PatternKind::bozo);
  bozo3.noise_generator = 3;
  PatternDesc cells = pattern(PatternKind::cells);
  PatternDesc crackle = pattern(PatternKind::crackle);
  PatternDesc granite3 = pattern(PatternKind::granite);
  granite3.noise_generator = 3;
  PatternDesc marble3 = pattern(PatternKind::marble);
  marble3.noise_generator = 3;
  marble3.has_turbulence = true;
  marble3.turbulence.amount = Vec3(0.7);
  CHECK(pattern_value(bozo3, p) == Approx(0.29596811251848).epsilon(1e-10));
  CHECK(pattern_value(cells, p) == Approx(0.10592041374184).epsilon(1e-10));
  CHECK(pattern_value(crackle, p) == Approx(0.03903164404496).epsilon(1e-10));
  CHECK(pattern_value(granite3, p) == Approx(0.46929608686975).epsilon(1e-10));
  CHECK(pattern_value(marble3, p) == Approx(0.93809406824805).epsilon(1e-10));
}

TEST_CASE("patterns: far-away and non-finite points give defined values", "[pattern]") {
  for (PatternKind k :
       {PatternKind::bozo, PatternKind::checker, PatternKind::cells, PatternKind::crackle, PatternKind::brick,
        PatternKind::hexagon, PatternKind::granite, PatternKind::quilted}) {
    for (double far : {3e9, -7e12, 1e17}) {
      const double v = pattern_value(pattern(k), Vec3(far, 0.5, -far));
      CHECK(std::isfinite(v));
      CHECK(v >= 0.0);
      CHECK(v <= 2.0);
    }
  }
  CHECK(std::isfinite(noise(Vec3(std::nan(""), 0.0, 0.0))));
  CHECK(std::isfinite(noise(Vec3(kInfinity, 0.0, 0.0), 3)));
  // The checker keeps its parity beyond the int range.
  CHECK(pattern_value(pattern(PatternKind::checker), {4294967297.5, 0.5, 0.5}) == 1.0);
}

TEST_CASE("turbulence: deterministic, octave-controlled warp", "[pattern]") {
  Turbulence t;
  const Vec3 p{1.3, -0.2, 7.9};
  CHECK(turbulence(p, t) == turbulence(p, t));
  CHECK(dturbulence(p, t) == dturbulence(p, t));
  Turbulence one = t;
  one.octaves = 1;
  CHECK(turbulence(p, one) == Approx(std::clamp(2 * noise(p) - 0.5, 0.0, 1.0)));
  CHECK(dturbulence(p, one) == dnoise(p));
  CHECK(turbulence(p, t) != turbulence(p, one));
  PatternDesc bozo = pattern(PatternKind::bozo);
  const double plain = pattern_value(bozo, p);
  bozo.has_turbulence = true;
  bozo.turbulence.amount = Vec3(0.5);
  CHECK(pattern_value(bozo, p) == Approx(noise(p + dturbulence(p, t) * 0.5)));
  CHECK(pattern_value(bozo, p) != plain);
}

TEST_CASE("warps: turbulence warp equals classic turbulence at the end - stages keep order", "[pattern]") {
  const Vec3 p{0.7, -1.2, 3.3};
  PatternDesc classic = pattern(PatternKind::bozo);
  classic.has_turbulence = true;
  classic.turbulence.amount = Vec3(0.4);
  PatternDesc warped = pattern(PatternKind::bozo);
  WarpDesc w;
  w.turbulence.amount = Vec3(0.4);
  add_warp(warped, w);
  CHECK(pattern_value(warped, p) == pattern_value(classic, p));
  // scale 2 warp{...} translate x: world -> un-translate -> warp -> un-scale.
  PatternDesc g = pattern(PatternKind::gradient);
  add_transform(g, scaling(Vec3(2.0)));
  WarpDesc rep;
  rep.kind = WarpKind::repeat;
  rep.repeat_width = 1.0;
  add_warp(g, rep);
  add_transform(g, translation({0.25, 0, 0}));
  REQUIRE(g.warps.size() == 2);
  CHECK(pattern_value(g, {1.5, 0, 0}) == Approx(0.125));  // 1.5-0.25 = 1.25 -> 0.25 -> /2
  // Marble ignores classic turbulence as a warp but not a warp{} block.
  PatternDesc m = pattern(PatternKind::marble);
  add_warp(m, w);
  CHECK(pattern_value(m, p) != pattern_value(pattern(PatternKind::marble), p));
}

TEST_CASE("normals: perturbed normals stay unit length and amount 0 changes nothing", "[pattern]") {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-5, 5);
  for (PatternKind k :
       {PatternKind::bumps, PatternKind::dents, PatternKind::ripples, PatternKind::waves,
        PatternKind::wrinkles, PatternKind::granite, PatternKind::gradient, PatternKind::checker}) {
    NormalDesc nd;
    nd.pattern = pattern(k);
    nd.pattern.transform = then(scaling({0.5, 2.0, 1.0}), rotation({10, 20, 30}));
    for (int i = 0; i < 50; i++) {
      const Vec3 p(u(rng), u(rng), u(rng));
      const Vec3 n = glm::normalize(Vec3(u(rng), u(rng), u(rng)));
      nd.amount = 0.8;
      CHECK(glm::length(perturb_normal(nd, p, n)) == Approx(1.0));
      nd.amount = 0.0;
      const Vec3 same = perturb_normal(nd, p, n);
      CHECK(glm::length(same - n) < 1e-9);
    }
  }
  NormalDesc bumps;
  bumps.pattern = pattern(PatternKind::bumps);
  const Vec3 n{0, 0, -1};
  CHECK(glm::length(perturb_normal(bumps, {0.3, 0.4, 0}, n) - n) > 1e-3);  // it does perturb
}

// ---- Against POV-Ray itself --------------------------------------------------------------------

namespace {

// Pigment bodies that povray and solidray must render alike.
const std::vector<std::string> kDeterministicPigments = {
    "checker",
    "checker color rgb <1,0.2,0.1> color rgb <0.1,0.3,0.9> scale 0.5",
    "hexagon scale 0.3 rotate -90*x",
    "brick scale 0.08",
    "brick color rgb 0.9 color rgb <0.5,0.1,0> brick_size <1,0.4,1> mortar 0.05",
    "gradient x color_map { [0 rgb <1,0,0>] [0.5 rgb <0,1,0>] [1 rgb <0,0,1>] }",
    "gradient <1,1,0> frequency 2 sine_wave",
    "radial frequency 6 rotate -90*x",
    "onion scale 0.7",
    "spiral1 4 scale 0.5 color_map { [0 rgb <1,1,0>] [1 rgb <0,0,0.5>] }",
    "spiral2 3 scale 0.5",
    // Ripples and waves use POV's wave sources (measured from povray, see render/noise.cpp).
    "ripples scale 0.3",
    "waves frequency 2 phase 0.3 scale 0.5",
    "leopard scale 0.1",
    "cells scale 0.3",
    "crackle scale 0.5",
    "marble scale 0.5 cubic_wave",
    "wood scale 0.3",
    "bozo noise_generator 3 scale 0.3",
    "agate noise_generator 3 scale 0.5",
    "granite noise_generator 3 scale 2",
    "marble turbulence 0.5 noise_generator 3 scale 0.5",
    // A colour list of pigments; the inner gradient runs in the checker's (scaled) space.
    "checker pigment { gradient x color_map { [0 rgb 0] [1 rgb 1] } } pigment { rgb <1,0.5,0> } scale 0.5",
    "gradient x pigment_map { [0 checker rgb 1, rgb 0 scale 0.2] [1 rgb <0,0,1>] }",
    "spherical scale 1.8",
    "boxed scale 1.4 rotate 30*z",
    "cylindrical scale 1.6 rotate -90*x",
    "quilted scale 0.5",
    "quilted control0 0.3 control1 0.8 scale 0.7",
    "square scale 0.5 rotate -90*x",
    "square color rgb 1 color rgb 0.5 scale 0.3 rotate -90*x",
    "triangular scale 0.5 rotate -90*x",
    "cubic rotate <20,30,0>",
    "checker scale 0.3 warp { black_hole <0.5,0,0>, 1.2 strength 0.8 falloff 1.5 }",
    "onion scale 0.3 warp { black_hole <0,0,0>, 0.5 inverse repeat <1,1,0> turbulence <0.3,0.3,0> }",
    // Mapping warps: `<pattern> [scale s] warp { ... } [transform]`.
    "gradient x warp { cylindrical } rotate -90*x",
    "checker scale 0.2 warp { cylindrical orientation <0,1,0> dist_exp 0.5 } rotate -90*x",
    "onion scale 0.3 warp { spherical dist_exp 1 } translate <0,0,0.5>",
    "checker scale 0.2 warp { toroidal major_radius 1 } rotate -90*x",
    "checker scale 0.25 warp { planar <0,1,0>, 0.5 } rotate 20*z",
    "checker scale 0.1 warp { cubic } rotate <30,40,0> translate <0,0,0.3>",
    "planar scale 1.2",
    // warp{} blocks apply in written order, with transforms before and after them.
    "onion scale 0.5 warp { repeat x*0.8 flip x } translate <0.3,0.2,0>",
    "checker scale 0.3 warp { repeat y offset <0.5,0,0> } rotate 10*z",
    "average pigment_map { [1 checker rgb 1, rgb 0 scale 0.5] [2 gradient x color_map { [0 rgb <1,0,0>] "
    "[1 rgb <0,0,1>] }] [0.5 rgb <0,1,0>] } rotate 15*z",
    "gradient y color_map { [0 rgbt <1,0,0,0.5>] [1 rgbf <0,1,0,0.4>] }",
};

// Noise-based pigment bodies: our noise is POV-Ray's (tools/noise/), so they meet the same bar.
const std::vector<std::string> kNoisePigments = {
    "bozo scale 0.3",      "spotted scale 0.3", "granite", "agate scale 0.5", "wrinkles scale 0.5",
    "dents scale 0.5",     "marble turbulence 0.8 scale 0.5", "wood turbulence 0.1 scale 0.3",
    "checker turbulence 0.3 scale 0.5",
};

// Compares povray's and our pictures of each pigment body (flat-lit planes, see render_pov).
void compare_pigments(const std::vector<std::string>& cases) {
  std::vector<std::string> bodies;
  for (const std::string& c : cases) bodies.push_back(flat(c));
  const auto images = render_pov(bodies);
  REQUIRE(images.has_value());
  for (size_t i = 0; i < cases.size(); i++) {
    const double share = agreement((*images)[i], render_ours_pigment(cases[i]));
    INFO("pigment { " << cases[i] << " }: " << share * 100 << "% of pixels within 1/255");
    CHECK(share >= 0.99);
    if (std::getenv("SOLIDRAY_PATTERN_REPORT")) WARN("pigment { " << cases[i] << " }: " << share * 100 << "%");
  }
}

}  // namespace

TEST_CASE("povray: deterministic patterns agree pixel for pixel", "[pattern][povray]") {
  SOLIDRAY_SKIP_IF(!have_povray(), "povray not found on PATH; no comparison with POV-Ray");
  compare_pigments(kDeterministicPigments);
}

TEST_CASE("povray: noise patterns agree pixel for pixel", "[pattern][povray]") {
  SOLIDRAY_SKIP_IF(!have_povray(), "povray not found on PATH; no comparison with POV-Ray");
  compare_pigments(kNoisePigments);
}

namespace {

// Normal bodies that povray and solidray must render alike.
const std::vector<std::string> kDeterministicNormals = {
    "ripples bump_size 0.5 scale 0.3",
    "waves bump_size 0.6 frequency 2 phase 0.1 scale 0.5",
    "gradient x bump_size 0.5 scale 0.5",
    "gradient x bump_size 0.5 accuracy 0.05 scale 0.5",
    "onion bump_size 0.8 scale 0.7",
    "leopard bump_size 0.6 scale 0.1",
    "marble bump_size 0.5 scale 0.5",
    "wood bump_size 0.5 scale 0.3",
    "crackle bump_size 1 scale 0.5",
    "brick bump_size 0.5 scale 0.08",
    "hexagon bump_size 0.5 scale 0.3 rotate -90*x",
    "granite bump_size 0.4 noise_generator 3 scale 2",
    "spiral1 3 bump_size 0.5 scale <0.5,0.8,1> rotate 20*z",
    "marble bump_size 0.5 turbulence 0.5 octaves 4 noise_generator 3 scale 0.6",
    "agate bump_size 0.4 noise_generator 3 scale 0.5",
    // On a plane the facet normal is the same everywhere; these pin down its value.
    "facets size 0.3 rotate 25*z",
    "facets size 0.5 rotate 25*z",
    "facets size 0.7 rotate 25*z",
    "quilted bump_size 0.6 scale 0.4",
    "quilted bump_size 0.6 control0 0.1 control1 0.9 scale 0.4",
    "average normal_map { [1 ripples bump_size 0.5 scale 0.3] [3 gradient y bump_size 0.5 scale 0.5] }",
    "gradient x bump_size 0.5 slope_map { [0 <0,1>] [0.5 <1,0>] [1 <0,-1>] } scale 0.5",
    "gradient x normal_map { [0 ripples bump_size 0.5 scale 0.3] [1 onion bump_size 0.8 scale 0.2] } scale 2",
};

const std::vector<std::string> kNoiseNormals = {
    "bumps bump_size 0.5 scale 0.3",
    "dents bump_size 0.8 scale 0.3",
    "wrinkles bump_size 0.5 scale 0.5",
    "granite bump_size 0.3 scale 2",
};

// Compares povray's and our pictures of each normal body (lit planes, see render_pov).
void compare_normals(const std::vector<std::string>& cases) {
  std::vector<std::string> bodies;
  for (const std::string& c : cases) bodies.push_back(lit(c));
  const auto images = render_pov(bodies);
  REQUIRE(images.has_value());
  for (size_t i = 0; i < cases.size(); i++) {
    const double share = agreement((*images)[i], render_ours_lit(cases[i]));
    INFO("normal { " << cases[i] << " }: " << share * 100 << "% of pixels within 1/255");
    CHECK(share >= 0.99);
    if (std::getenv("SOLIDRAY_PATTERN_REPORT")) WARN("normal { " << cases[i] << " }: " << share * 100 << "%");
  }
}

}  // namespace

TEST_CASE("povray: deterministic normals agree pixel for pixel", "[pattern][povray]") {
  SOLIDRAY_SKIP_IF(!have_povray(), "povray not found on PATH; no comparison with POV-Ray");
  compare_normals(kDeterministicNormals);
}

TEST_CASE("povray: noise normals agree pixel for pixel", "[pattern][povray]") {
  SOLIDRAY_SKIP_IF(!have_povray(), "povray not found on PATH; no comparison with POV-Ray");
  compare_normals(kNoiseNormals);
}

TEST_CASE("pigment_pattern: the value is the pigment's greyscale, after its own transforms", "[render]") {
  auto inner = std::make_shared<PigmentPatternDesc>();
  inner->pigment = pigment_of(pattern(PatternKind::gradient), {{0.0, rgb(0, 0, 0)}, {1.0, rgb(1, 0.5, 0.25)}});
  inner->pigment.pattern.transform = scaling(Vec3(4.0));
  PatternDesc p = pattern(PatternKind::pigment_pattern);
  p.pigment = inner;
  for (double x : {0.3, 1.1, 2.5, 3.7}) {
    const Color c = evaluate_pigment(inner->pigment, {}, Vec3(x, 0.2, -1.0));
    const double grey = 0.297 * c.rgb.r + 0.589 * c.rgb.g + 0.114 * c.rgb.b;
    CHECK(pattern_value(p, Vec3(x, 0.2, -1.0)) == Approx(std::fmod(grey, 1.00001)).margin(1e-12));
  }
  // A gradient over x scaled by 4 is x/4: at x = 2 the colour is half way.
  CHECK(pattern_value(p, Vec3(2.0, 0.0, 0.0)) == Approx(0.5 * (0.297 + 0.589 * 0.5 + 0.114 * 0.25)));
}

TEST_CASE("material_map: palette indices pick textures, wrapping past the count as POV-Ray does", "[render]") {
  auto image = std::make_shared<DecodedImage>();
  image->width = 6;
  image->height = 1;
  image->indexed = true;
  image->indices = {0, 1, 2, 3, 4, 5};
  image->palette.resize(6);
  ImageMapDesc m;
  m.image = image;
  m.width = 6;
  m.height = 1;
  m.palette = image->palette;
  m.use = ImageUse::material;
  m.material_count = 4;
  // Index 4 equals the count and stays (the walk stops at the last texture), 5 wraps to 1.
  const double expected[] = {0, 1, 2, 3, 4, 1};
  for (int i = 0; i < 6; i++) CHECK(image_pattern_value(m, Vec3((i + 0.5) / 6.0, 0.5, 0.0)) == expected[i]);
}

TEST_CASE("slope: the normal's slope against the direction, its range, and the altitude", "[pattern]") {
  PatternDesc p = pattern(PatternKind::slope);
  p.slope.direction = Vec3(0, 1, 0);
  const SurfacePoint up{Vec3(0), Vec3(0, 1, 0)}, side{Vec3(0), Vec3(1, 0, 0)}, down{Vec3(0), Vec3(0, -1, 0)};
  CHECK(pattern_value_local(p, Vec3(0), &up) == Approx(1.0 - 1e-10));  // 1 stays at the top
  CHECK(pattern_value_local(p, Vec3(0), &side) == Approx(0.5));
  CHECK(pattern_value_local(p, Vec3(0), &down) == 0.0);
  CHECK(pattern_value_local(p, Vec3(0), nullptr) == 0.0);  // off surfaces, as in POV-Ray
  const SurfacePoint tilted{Vec3(0), glm::normalize(Vec3(1, 1, 0))};
  CHECK(pattern_value_local(p, Vec3(0), &tilted) == Approx(0.75));  // asin(0.707)/pi*2 = 0.5
  p.slope.low = 0.5;
  p.slope.range = 0.5;
  CHECK(pattern_value_local(p, Vec3(0), &tilted) == Approx(0.5));
  p.slope.altitude = Vec3(0, 1, 0);
  p.slope.altitude_range = 4.0;
  p.slope.slope_weight = 0.5;
  p.slope.altitude_weight = 0.5;
  CHECK(pattern_value_local(p, Vec3(0, 1, 0), &tilted) == Approx(0.5 * 0.5 + 0.5 * 0.25));
  p.slope = SlopeDesc{};
  p.slope.point_at = true;
  p.slope.direction = Vec3(0, 0, 5);
  const SurfacePoint facing{Vec3(0), Vec3(0, 0, 1)};
  CHECK(pattern_value_local(p, Vec3(0), &facing) == Approx(1.0 - 1e-10));
}
