// POV-Ray's internal functions (functions.inc's f_* declarations, `internal(N)`), vturbulence and
// transform functions against live `povray`: one probe scene calls each of them at seeded random
// points with a few parameter sets and prints the values with #debug; solidray parses the same
// text (with the renderer's noise) and must print the same numbers.
#include "func/function.h"
#include "lang/parser.h"
#include "render/function_patterns.h"
#include "tests/oracle.h"
#include "tests/probe_lines.h"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace solidray;

namespace {

// Each internal function with the parameter sets (past x, y, z) it is probed with: values where
// the surfaces are not clipped everywhere, and for the "_2d" ones the sweep both off and on.
struct Probe {
  const char* name;
  std::vector<std::vector<double>> params;
};

const std::vector<Probe> kProbes = {
    {"f_algbr_cyl1", {{0.5, 10, 0, 0, 0}, {0.5, 10, 1, 0.5, 30}}},
    {"f_algbr_cyl2", {{0.5, 10, 0, 0, 0}, {0.5, 10, 1, 0.5, 0}}},
    {"f_algbr_cyl3", {{0.5, 10, 0, 0, 0}, {0.5, 10, 1, 0.5, 30}}},
    {"f_algbr_cyl4", {{0.5, 10, 0, 0, 0}, {0.5, 10, 1, 0.5, -20}}},
    {"f_bicorn", {{0.3, 1.2}}},
    {"f_bifolia", {{0.3, 1.5}}},
    {"f_blob", {{1.2, 1, 0.8, 1.5, 0.7}}},
    {"f_blob2", {{1, 2, 1.5, 0.5}}},
    {"f_boy_surface", {{0.1, 0.05}}},
    {"f_comma", {{1.3}}},
    {"f_cross_ellipsoids", {{3, 1.5, 1, 0.4}}},
    {"f_crossed_trough", {{0.4}}},
    {"f_cubic_saddle", {{0.4}}},
    {"f_cushion", {{0.4}}},
    {"f_devils_curve", {{0.4}}},
    {"f_devils_curve_2d", {{0.4, 1.1, 0.8, 0, 0, 0}, {0.4, 1.1, 0.8, 1, 0.7, 20}}},
    {"f_dupin_cyclid", {{0.3, 1.1, 0.6, 0.8, 0.4, 0.5}}},
    {"f_ellipsoid", {{1, 1.5, 0.7}}},
    {"f_enneper", {{0.3}}},
    {"f_flange_cover", {{3, 1.5, 1, 0.4}}},
    {"f_folium_surface", {{0.3, 1.1, 0.6}}},
    {"f_folium_surface_2d", {{0.3, 1.1, 0.6, 0, 0, 0}, {0.3, 1.1, 0.6, 1, 0.4, 0}}},
    {"f_glob", {{0.4}}},
    {"f_heart", {{0.4}}},
    {"f_helical_torus", {{1, 3, 0.8, 0.1, 0.2, 0.15, 0.8, 2, 0.5, 1.5}}},
    {"f_helix1", {{2, 3, 0.2, 1, 0.8, 1, 0}, {2, 3, 0.2, 1, 0.8, 0.5, 30}, {2, 3, 0.2, 1, 0.8, 0, 0}}},
    {"f_helix2", {{0, 2, 0.3, 0.6, 0, 1, 0}, {0, 2, 0.3, 0.6, 0, 2, 0}, {0, 2, 0.3, 0.6, 0, 0, 0}}},
    {"f_hex_x", {{0}}},
    {"f_hex_y", {{0}}},
    {"f_hetero_mf", {{0.5, 2, 5.5, 0.3, 1, 2}, {0.8, 2.2, 4, 0.1, 0, 3}, {0.6, 1.9, 3, 0.2, 2, 1}}},
    {"f_hunt_surface", {{0.01}}},
    {"f_hyperbolic_torus", {{0.3, 1, 0.4}}},
    {"f_isect_ellipsoids", {{3, 1.5, 1, 0.4}}},
    {"f_kampyle_of_eudoxus", {{0.3, 0.8, 1.2}}},
    {"f_kampyle_of_eudoxus_2d", {{0.3, 0.8, 1.2, 0, 0, 0}, {0.3, 0.8, 1.2, 1, 0.5, 10}}},
    {"f_klein_bottle", {{0.1}}},
    {"f_kummer_surface_v1", {{0.3}}},
    {"f_kummer_surface_v2", {{0.3, -1.2, 0.5, 0.8}}},
    {"f_lemniscate_of_gerono", {{0.4}}},
    {"f_lemniscate_of_gerono_2d", {{0.4, 1.1, 0.9, 0, 0, 0}, {0.4, 1.1, 0.9, 1, 0.3, 40}}},
    {"f_mesh1", {{1, 1.2, 1, 0.3, 1.5}}},
    {"f_mitre", {{0.4}}},
    {"f_nodal_cubic", {{0.4}}},
    {"f_odd", {{0.4}}},
    {"f_ovals_of_cassini", {{0.3, 0.7, 0.9, 2.5}}},
    {"f_paraboloid", {{0.4}}},
    {"f_parabolic_torus", {{0.3, 1, 0.4}}},
    {"f_ph", {{}}},
    {"f_pillow", {{0.4}}},
    {"f_piriform", {{0.4}}},
    {"f_piriform_2d", {{0.3, 1.1, 0.7, 1.3, 0, 0, 0}, {0.3, 1.1, 0.7, 1.3, 1, 0.5, 45}}},
    {"f_poly4", {{0.5, 0.2, -0.3, 0.1, 0.05}}},
    {"f_polytubes", {{5, 0.8, 0.1, 0.05, 0.02, 0.01}}},
    {"f_quantum", {{0}}},
    {"f_quartic_paraboloid", {{0.4}}},
    {"f_quartic_saddle", {{0.4}}},
    {"f_quartic_cylinder", {{0.4, 0.8, 0.6}}},
    {"f_r", {{}}},
    {"f_ridge", {{2, 5.5, 0.5, 0.4, 0.5, 2}, {2.1, 6, 0.6, 0.2, 0.3, 1}, {1.9, 3, 0.5, 0.6, 0.4, 3}}},
    // POV-Ray's f_ridged_mf keeps the weights of its first call (H, lacunarity) for all later
    // calls of the same declared function; a fresh declaration starts again.
    {"f_ridged_mf", {{0.5, 2, 6, 1, 2, 2}, {0.8, 2.3, 4.5, 0.9, 1.5, 3}, {0.7, 2, 3, 1.1, 1, 1}}},
    {"f_ridged_fresh", {{0.8, 2.3, 4.5, 0.9, 1.5, 3}}},
    {"f_rounded_box", {{0.2, 1, 0.8, 1.2}}},
    {"f_sphere", {{1.1}}},
    {"f_spikes", {{3, 2, 1, 0.5, 1.5}}},
    {"f_spikes_2d", {{1, 3, 2, 0.5}}},
    {"f_spiral", {{0.5, 0.1, 2, 0, 0, 1}, {0.5, 0.1, 2, 0, 0, 0}, {0.5, 0.1, 2, 0, 0, 0.5}}},
    {"f_steiners_roman", {{0.4}}},
    {"f_strophoid", {{0.3, 0.8, 1.1, 0.9}}},
    {"f_strophoid_2d", {{0.3, 0.8, 1.1, 0.9, 0, 0, 0}, {0.3, 0.8, 1.1, 0.9, 1, 0.4, 15}}},
    {"f_superellipsoid", {{0.5, 1.5}}},
    {"f_th", {{}}},
    {"f_torus", {{1, 0.3}}},
    {"f_torus2", {{0.3, 1, 0.4}}},
    {"f_torus_gumdrop", {{0.1}}},
    {"f_umbrella", {{0.4}}},
    {"f_witch_of_agnesi", {{0.4, 0.6}}},
    {"f_witch_of_agnesi_2d", {{0.4, 0.7, 0.5, 0, 0, 0}, {0.4, 0.7, 0.5, 1, 0.6, 25}}},
    {"f_noise3d", {{}}},
    {"f_noise_generator", {{0}, {1}, {2}, {3}}},
};

constexpr int kPointsPerSet = 20;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

// The probe scene: each call printed as "v NAME VALUE" with 10 decimals; then vturbulence at the
// same points as "t X, Y, Z".
std::string probe_scene() {
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> coord(-1.6, 1.6);
  std::ostringstream s;
  s << "#include \"functions.inc\"\n#declare f_ridged_fresh = function { internal(59) }\n";
  for (const Probe& p : kProbes) {
    for (const auto& params : p.params) {
      for (int i = 0; i < kPointsPerSet; i++) {
        std::string args = num(coord(rng)) + ", " + num(coord(rng)) + ", " + num(coord(rng));
        for (double v : params) args += ", " + num(v);
        s << "#debug concat(\"v " << p.name << " \", str(" << p.name << "(" << args << "), 0, 10), \"\\n\")\n";
      }
    }
  }
  for (int i = 0; i < 40; i++) {
    const std::string point = "<" + num(3 * coord(rng)) + ", " + num(3 * coord(rng)) + ", " + num(3 * coord(rng)) + ">";
    const int octaves = 1 + i % 8;
    s << "#debug concat(\"t \", vstr(3, vturbulence(" << num(1.5 + 0.05 * i) << ", " << num(0.3 + 0.01 * i) << ", "
      << octaves << ", " << point << "), \", \", 0, 10), \"\\n\")\n";
  }
  // Transform functions: called while parsing (a vector) and inside functions (a member).
  s << "#declare Tf = function { transform { rotate <20, 90, 10> translate <1, 2, 3> scale <2, 1, 0.5> } }\n"
    << "#declare Tg = function { Tf(x, y, z).x + 10 * Tf(x, y, z).y - Tf(y, z, x).z }\n";
  for (int i = 0; i < 10; i++) {
    const std::string args = num(coord(rng)) + ", " + num(coord(rng)) + ", " + num(coord(rng));
    s << "#debug concat(\"t \", vstr(3, Tf(" << args << "), \", \", 0, 10), \"\\n\")\n";
    s << "#debug concat(\"v Tg \", str(Tg(" << args << "), 0, 10), \"\\n\")\n";
  }
  return s.str();
}

std::vector<std::string> probe_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("v ", 0) == 0 || line.rfind("t ", 0) == 0) out.push_back(line);
  return out;
}

// The same words, numbers equal within the printed decimals (relative for large values).
bool same_line(const std::string& a, const std::string& b) { return solidray::test::same_probe_line(a, b, 2e-10, 1e-9); }

std::string run_povray(const std::string& scene) {
  return solidray::test::run_povray_probe(scene, "/tmp/solidray_internal_functions_probe.pov");
}

}  // namespace

TEST_CASE("internal functions: every one has a formula or the renderer's noise", "[func]") {
  for (int i = 0; i < kInternalCount; i++) {
    const InternalFunction* f = internal_function(i);
    INFO(f->name);
    const bool noise_based = i == 29 || i == 58 || i == 59 || i == 76 || i == 78;
    CHECK((f->formula == nullptr) == noise_based);
  }
}

TEST_CASE("internal functions, vturbulence and transform functions print what povray prints", "[render][povray]") {
  SOLIDRAY_SKIP_IF(!solidray::test::have_povray(), "povray not found on PATH; no comparison with POV-Ray");
  const std::string scene = probe_scene();
  const std::vector<std::string> pov = probe_lines(run_povray(scene));
  ParseResult ours = parse_scene_text(scene, "probe.pov", with_pattern_functions(ParseOptions{}));
  INFO(ours.diagnostics);
  REQUIRE(ours.error_count == 0);
  const std::vector<std::string> mine = probe_lines(ours.messages);
  size_t expected = 40 + 2 * 10;
  for (const Probe& p : kProbes) expected += p.params.size() * kPointsPerSet;
  REQUIRE(pov.size() == expected);
  REQUIRE(mine.size() == pov.size());
  int differ = 0;
  for (size_t i = 0; i < pov.size(); i++) {
    if (same_line(mine[i], pov[i])) continue;
    if (++differ <= 40) {
      INFO("povray:   " << pov[i] << "\nsolidray: " << mine[i]);
      CHECK(same_line(mine[i], pov[i]));
    }
  }
  CHECK(differ == 0);
}
