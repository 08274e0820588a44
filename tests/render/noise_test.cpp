#include "render/noise.h"

#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lang/parser.h"
#include "render/pattern.h"

using namespace solidray;

namespace {

// One row of tests/data/noise/povray_noise.txt, written by povray (tools/noise/make_fixture.py).
struct Sample {
  Vec3 p;
  std::array<double, 3> noise;  // noise_generator 1, 2, 3
  Vec3 dnoise;
  std::array<double, 3> turbulence;  // the settings kScalarTurbulence[i], generator i + 1
  Vec3 dturbulence;                  // the settings kVectorTurbulence
};

// The turbulence settings of tools/noise/probes/fixture.pov (also listed in the fixture's header).
Turbulence settings(int octaves, double omega, double lambda) {
  Turbulence t;
  t.octaves = octaves;
  t.omega = omega;
  t.lambda = lambda;
  return t;
}
const Turbulence kScalarTurbulence[3] = {settings(6, 0.5, 2.0), settings(3, 0.7, 2.5), settings(8, 0.4, 1.9)};
const Turbulence kVectorTurbulence = settings(4, 0.6, 2.2);

std::vector<Sample> load_fixture() {
  std::ifstream f(std::string(SOLIDRAY_SOURCE_DIR) + "/tests/data/noise/povray_noise.txt");
  std::vector<Sample> out;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    Sample s;
    in >> s.p.x >> s.p.y >> s.p.z >> s.noise[0] >> s.noise[1] >> s.noise[2] >> s.dnoise.x >> s.dnoise.y >>
        s.dnoise.z >> s.turbulence[0] >> s.turbulence[1] >> s.turbulence[2] >> s.dturbulence.x >>
        s.dturbulence.y >> s.dturbulence.z;
    if (in) out.push_back(s);
  }
  return out;
}

double max_diff(const Vec3& a, const Vec3& b) {
  return std::max({std::fabs(a.x - b.x), std::fabs(a.y - b.y), std::fabs(a.z - b.z)});
}

// The fixture holds 8 decimals; POV-Ray's values and ours agree far below that.
constexpr double kTolerance = 1e-6;

}  // namespace

TEST_CASE("noise: every generator, vector noise and turbulence equal povray's at 10^4 points", "[render]") {
  const std::vector<Sample> samples = load_fixture();
  REQUIRE(samples.size() == 10000);
  std::array<double, 3> worst_noise{}, worst_turbulence{};
  double worst_dnoise = 0.0, worst_dturbulence = 0.0;
  for (const Sample& s : samples) {
    for (int g = 0; g < 3; g++) {
      worst_noise[g] = std::max(worst_noise[g], std::fabs(noise(s.p, g + 1) - s.noise[g]));
      worst_turbulence[g] = std::max(
          worst_turbulence[g], std::fabs(turbulence(s.p, kScalarTurbulence[g], g + 1) - s.turbulence[g]));
    }
    worst_dnoise = std::max(worst_dnoise, max_diff(dnoise(s.p), s.dnoise));
    worst_dturbulence =
        std::max(worst_dturbulence, max_diff(dturbulence(s.p, kVectorTurbulence), s.dturbulence));
  }
  for (int g = 0; g < 3; g++) {
    INFO("noise_generator " << g + 1 << ": noise max |diff| " << worst_noise[g] << ", turbulence "
                            << worst_turbulence[g]);
    CHECK(worst_noise[g] <= kTolerance);
    CHECK(worst_turbulence[g] <= kTolerance);
  }
  INFO("vector noise max |diff| " << worst_dnoise << ", vector turbulence " << worst_dturbulence);
  CHECK(worst_dnoise <= kTolerance);
  CHECK(worst_dturbulence <= kTolerance);
}

TEST_CASE("noise: the fixture reaches negative cells and both ends of the range", "[render]") {
  // Guards the fixture itself: points that never reach negative coordinates or the clamps would
  // not check POV's range handling there.
  const std::vector<Sample> samples = load_fixture();
  REQUIRE(!samples.empty());
  int negative = 0;
  double low = 1.0, high = 0.0;
  for (const Sample& s : samples) {
    negative += s.p.x < 0 && s.p.y < 0 && s.p.z < 0;
    low = std::min({low, s.noise[0], s.noise[1], s.noise[2]});
    high = std::max({high, s.noise[0], s.noise[1], s.noise[2]});
  }
  CHECK(negative > 1000);
  CHECK(low == 0.0);
  CHECK(high == 1.0);
}

namespace {

// tests/data/noise/povray_patterns.txt: each pattern's text, then its value at each point.
struct PatternFixture {
  std::vector<std::string> bodies;
  std::vector<Vec3> points;
  std::vector<std::vector<double>> values;  // values[point][pattern]
};

PatternFixture load_pattern_fixture() {
  std::ifstream f(std::string(SOLIDRAY_SOURCE_DIR) + "/tests/data/noise/povray_patterns.txt");
  PatternFixture out;
  std::string line;
  const std::string tag = "# pattern ";
  while (std::getline(f, line)) {
    if (line.rfind(tag, 0) == 0) {
      out.bodies.push_back(line.substr(line.find(": ") + 2));
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    Vec3 p;
    in >> p.x >> p.y >> p.z;
    std::vector<double> v(out.bodies.size());
    for (double& x : v) in >> x;
    if (!in) continue;
    out.points.push_back(p);
    out.values.push_back(std::move(v));
  }
  return out;
}

// The pigment pattern solidray's parser makes of `pigment { body }`.
PatternDesc parse_pattern(const std::string& body) {
  ParseResult r = parse_scene_text("sphere { 0, 1 pigment { " + body + " } }", "p.scene", ParseOptions{});
  INFO(body << "\n" << r.diagnostics);
  REQUIRE(r.error_count == 0);
  REQUIRE(r.scene);
  const SceneDesc& s = *r.scene;
  return s.materials[s.shapes.spheres.at(0).material].layers[0].pigment.pattern;
}

}  // namespace

TEST_CASE("noise: patterns built on noise equal povray's function { pattern { ... } }", "[render]") {
  // Bozo, granite, wrinkles, dents, agate, marble, wood, spiral, crackle, cells, turbulence warps
  // and the wave sources: 24 patterns at 1,000 points, written with 10 decimals by povray.
  const PatternFixture fx = load_pattern_fixture();
  REQUIRE(fx.bodies.size() == 24);
  REQUIRE(fx.points.size() == 1000);
  for (size_t k = 0; k < fx.bodies.size(); k++) {
    const PatternDesc d = parse_pattern(fx.bodies[k]);
    double worst = 0.0;
    for (size_t i = 0; i < fx.points.size(); i++)
      worst = std::max(worst, std::fabs(pattern_value(d, fx.points[i]) - fx.values[i][k]));
    INFO("pattern { " << fx.bodies[k] << " }: max |diff| " << worst);
    CHECK(worst <= kTolerance);
  }
}
