// Extruded outlines (geometry/extrusions.cpp): prism { } with every spline and sweep, and the
// glyphs of text { }: analytic hits, POV-Ray's inside rules, its closing rules, and seeded
// property tests of crossings against inside tests under random rays and transforms, alone and in
// CSG with a box and a sphere.
#include "geometry/csg.h"
#include "geometry/font.h"
#include "geometry/primitives.h"

#include "tests/geometry/scene_builder.h"
#include "tests/oracle.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace solidray;
using namespace solidray::test;

namespace {

Prism square_prism(double h1, double h2) {
  Prism p;
  p.height1 = h1, p.height2 = h2;
  p.points = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {-1, -1}};
  return p;
}

PreparedPrism prepared(const Prism& p) {
  PrepareContext ctx;
  return prepare(p, Transform{}, ctx).geom;
}

std::vector<Crossing> crossings(const Ray& ray, const PreparedPrism& p) {
  CrossingList out;
  line_crossings(ray, p, -kInfinity, kInfinity, out);
  return out.items;
}

std::vector<Crossing> crossings(const Ray& ray, const Glyph& g) {
  CrossingList out;
  line_crossings(ray, g, -kInfinity, kInfinity, out);
  return out.items;
}

// A closed curve of n quadratic Béziers approximating the circle of radius r (control points on
// the tangents), as a glyph outline would hold it.
std::vector<OutlinePiece> circle(double r, int n, bool reverse = false) {
  std::vector<OutlinePiece> out;
  const double h = kPi / n;
  std::vector<Vec2> on;  // the points on the circle, each used by the two pieces meeting there
  for (int i = 0; i < n; i++) on.push_back(r * Vec2(std::cos(2 * h * i), std::sin(2 * h * i)));
  for (int i = 0; i < n; i++) {
    Vec2 p0 = on[i], p2 = on[(i + 1) % n];
    const Vec2 c = r / std::cos(h) * Vec2(std::cos(2 * h * i + h), std::sin(2 * h * i + h));
    if (reverse) std::swap(p0, p2);
    out.push_back(quadratic_bezier_piece(p0, c, p2));
  }
  return out;
}

// A glyph of a ring (outer radius 1, hole 0.5) in em units.
Glyph ring_glyph(double depth) {
  auto shape = std::make_shared<GlyphShape>();
  std::vector<OutlinePiece> pieces = circle(1.0, 8);
  for (const OutlinePiece& p : circle(0.5, 8, true)) pieces.push_back(p);
  shape->outline = make_outline(pieces);
  shape->lo = Vec2(-1.0), shape->hi = Vec2(1.0);
  return Glyph{shape, depth};
}

const char* const kFontDir = "/usr/share/povray-3.7/include/";

// POV-Ray's four fonts are there (the povray-includes package).
bool have_fonts() {
  for (const char* f : {"timrom.ttf", "cyrvetic.ttf", "crystal.ttf", "povlogo.ttf"})
    if (!std::filesystem::exists(std::string(kFontDir) + f)) return false;
  return true;
}

// The glyphs of a string in one of POV-Ray's fonts.
std::vector<PlacedGlyph> glyphs_of(const char* font, const std::string& text) {
  std::string error;
  auto file = FontFile::open(std::string(kFontDir) + font, FontCharset::ascii, error);
  REQUIRE(file);
  std::vector<uint32_t> chars(text.begin(), text.end());
  return file->layout(chars, Vec3(0.0));
}

}  // namespace

TEST_CASE("prism: square prism walls and caps along the axes, base inside, top not", "[geometry]") {
  const PreparedPrism p = prepared(square_prism(0.0, 2.0));
  const auto along_z = crossings(Ray{{0, 1, -5}, {0, 0, 1}}, p);
  REQUIRE(along_z.size() == 2);
  CHECK(along_z[0].t == Approx(4.0));
  CHECK(along_z[1].t == Approx(6.0));
  CHECK(glm::normalize(along_z[0].normal).z == Approx(-1.0));
  CHECK(glm::normalize(along_z[1].normal).z == Approx(1.0));
  const auto down = crossings(Ray{{0.3, 5, 0.2}, {0, -1, 0}}, p);
  REQUIRE(down.size() == 2);
  CHECK(down[0].t == Approx(3.0));
  CHECK(down[1].t == Approx(5.0));
  CHECK(glm::normalize(down[0].normal).y == Approx(1.0));
  // POV-Ray's inside test on the surface: the top and the walls facing -x say outside.
  CHECK(down[0].boundary_flip);
  CHECK_FALSE(down[1].boundary_flip);
  const auto along_x = crossings(Ray{{-5, 1, 0.2}, {1, 0, 0}}, p);
  REQUIRE(along_x.size() == 2);
  CHECK(along_x[0].boundary_flip);
  CHECK_FALSE(along_x[1].boundary_flip);
  CHECK(inside(Vec3(0, 1, 0), p));
  CHECK(inside(Vec3(0, 0, 0), p));  // the base is inside
  CHECK_FALSE(inside(Vec3(0, 2, 0), p));  // the top is not (POV-Ray: height1 <= y < height2)
  CHECK_FALSE(inside(Vec3(1.5, 1, 0), p));
  CHECK(bounds(p).lo == Vec3(-1, 0, -1));
  CHECK(bounds(p).hi == Vec3(1, 2, 1));
}

TEST_CASE("prism: a second sub-prism cuts a hole, from inside the ray leaves once", "[geometry]") {
  Prism pr = square_prism(0.0, 1.0);
  for (const Vec2 q : {Vec2(-0.5, -0.5), Vec2(0.5, -0.5), Vec2(0.5, 0.5), Vec2(-0.5, 0.5), Vec2(-0.5, -0.5)})
    pr.points.push_back(q);
  const PreparedPrism p = prepared(pr);
  const auto c = crossings(Ray{{0, 0.5, -3}, {0, 0, 1}}, p);
  REQUIRE(c.size() == 4);
  CHECK(c[0].t == Approx(2.0));
  CHECK(c[1].t == Approx(2.5));
  CHECK(c[2].t == Approx(3.5));
  CHECK(c[3].t == Approx(4.0));
  CHECK_FALSE(inside(Vec3(0, 0.5, 0), p));
  CHECK(inside(Vec3(0, 0.5, 0.75), p));
  // From a point inside the wall the line still starts outside: the crossings before the origin
  // are listed too.
  const auto from_inside = crossings(Ray{{0, 0.5, 0.75}, {0, 0, 1}}, p);
  REQUIRE(from_inside.size() == 4);
  CHECK(from_inside[3].t == Approx(0.25));
}

TEST_CASE("prism: open prism loses its cap surfaces but not its bounded inside", "[geometry]") {
  Prism pr = square_prism(0.0, 1.0);
  pr.open = true;
  const PreparedPrism p = prepared(pr);
  const auto c = crossings(Ray{{0.2, 3, 0.1}, {0, -1, 0}}, p);
  REQUIRE(c.size() == 2);
  CHECK_FALSE(c[0].visible);
  CHECK(c[0].toggles);
  CHECK_FALSE(c[1].visible);
  CHECK(inside(Vec3(0.2, 0.5, 0.1), p));
  CHECK_FALSE(inside(Vec3(0.2, 1.5, 0.1), p));
}

TEST_CASE("prism: a conic sweep scales the outline by the height and has no cap at height 0", "[geometry]") {
  Prism pr = square_prism(0.5, 1.0);
  pr.sweep = PrismSweep::conic;
  const PreparedPrism p = prepared(pr);
  // At y = 0.75 the square reaches x = ±0.75; the side x = y has the outward normal (1, -1, 0).
  const auto c = crossings(Ray{{-3, 0.75, 0.1}, {1, 0, 0}}, p);
  REQUIRE(c.size() == 2);
  CHECK(c[0].t == Approx(2.25));
  CHECK(c[1].t == Approx(3.75));
  const Vec3 n = glm::normalize(c[1].normal);
  CHECK(n.x == Approx(std::sqrt(0.5)));
  CHECK(n.y == Approx(-std::sqrt(0.5)));
  CHECK(inside(Vec3(0.6, 0.75, -0.6), p));
  CHECK_FALSE(inside(Vec3(0.8, 0.75, 0), p));
  // POV-Ray's box: the rectangle scaled by both heights.
  CHECK(bounds(p).lo == Vec3(-1, 0.5, -1));
  // A pyramid seen straight down its axis: the line meets the cap at y = 1 (no cap at the apex)
  // and leaves through the side at y = 0.05, which POV-Ray does not show for a ray along the axis.
  Prism apex = square_prism(0.0, 1.0);
  apex.sweep = PrismSweep::conic;
  const auto down = crossings(Ray{{0.05, 3, 0.02}, {0, -1, 0}}, prepared(apex));
  REQUIRE(down.size() == 2);
  CHECK(down[0].t == Approx(2.0));
  CHECK(down[0].visible);
  CHECK(down[1].t == Approx(2.95));
  CHECK_FALSE(down[1].visible);
  CHECK(down[1].toggles);
}

TEST_CASE("prism: every spline passes through its curve points", "[geometry]") {
  // The outline points of each spline (Bézier: the segment ends) lie on the surface: just inside
  // towards the centre is inside, just outside is not.
  Prism quad;
  quad.spline = PrismSpline::quadratic;
  quad.points = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 0}};
  Prism cubic;
  cubic.spline = PrismSpline::cubic;
  cubic.points = {{0, -1}, {1, 0}, {0, 1.2}, {-1, 0}, {0, -1}, {1, 0}, {0, 1.2}, {-1, 0}};
  Prism bezier;
  bezier.spline = PrismSpline::bezier;
  bezier.points = {{-1, 0}, {-1, 1}, {1, 1}, {1, 0}, {1, 0}, {1, -1}, {-1, -1}, {-1, 0}};
  for (const Prism& pr : {quad, cubic, bezier}) {
    const PreparedPrism p = prepared(pr);
    INFO("spline " << int(pr.spline));
    const std::vector<Vec2> on = pr.spline == PrismSpline::bezier ? std::vector<Vec2>{{-1, 0}, {1, 0}}
                                                                   : std::vector<Vec2>{{1, 0}, {0, pr.points[2].y}, {-1, 0}};
    for (const Vec2 q : on) {
      CHECK(inside(Vec3(0.98 * q.x, 0.5, 0.98 * q.y), p));
      CHECK_FALSE(inside(Vec3(1.02 * q.x, 0.5, 1.02 * q.y), p));
    }
    CHECK(prism_curves(pr).closed);
  }
}

TEST_CASE("prism: POV-Ray's closing rules", "[geometry]") {
  Prism open_linear;
  open_linear.points = {{0, 0}, {1, 0}, {1, 1}, {2, 2}, {3, 2}, {3, 3}};
  const PrismCurves a = prism_curves(open_linear);
  CHECK_FALSE(a.closed);
  CHECK(a.restart == Vec2(0, 0));
  Prism two;  // the second sub-polygon starts after the first closes, and its first point restarts
  two.points = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {2, 2}, {3, 2}, {3, 3}};
  CHECK_FALSE(prism_curves(two).closed);
  CHECK(prism_curves(two).restart == Vec2(2, 2));
  CHECK(prism_curves(two).pieces.size() == 5);  // no piece joins (0,0) to (2,2)
  Prism cubic;
  cubic.spline = PrismSpline::cubic;
  cubic.points = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {1, 0}, {5, 5}, {6, 6}, {7, 7}};
  CHECK(prism_curves(cubic).too_few_points);  // the points after the first loop run out
  Prism bezier;
  bezier.spline = PrismSpline::bezier;
  bezier.points = {{0, 0}, {0, 1}, {1, 1}, {1, 0}, {1, 0}, {1, -1}, {0, -1}, {0.5, 0}};
  CHECK_FALSE(prism_curves(bezier).closed);
  // A prism that does not close shows nothing (POV-Ray ignores it).
  const PreparedPrism ignored = prepared(bezier);
  CHECK(ignored.ignored);
  CHECK(crossings(Ray{{0.5, 0.5, -5}, {0, 0, 1}}, ignored).empty());
}

TEST_CASE("prism: a line along a wall meets the walls at its ends", "[geometry]") {
  // The triangle of interior/atten2.pov seen along z exactly in the plane of its side x = -1:
  // the line enters and leaves at the side's two corners.
  Prism pr;
  pr.height1 = -0.5, pr.height2 = 0.5;
  pr.points = {{-1, -0.3}, {1, 0}, {-1, 0.3}, {-1, -0.3}};
  const auto c = crossings(Ray{{-1, 0, -5}, {0, 0, 1}}, prepared(pr));
  REQUIRE(c.size() == 2);
  CHECK(c[0].t == Approx(4.7));
  CHECK(c[1].t == Approx(5.3));
  // Through the corner (1, 0) the line only touches: it enters and leaves at once.
  const auto corner = crossings(Ray{{1, 0, -5}, {0, 0, 1}}, prepared(pr));
  REQUIRE(corner.size() == 2);
  CHECK(corner[0].t == corner[1].t);
}

TEST_CASE("glyph: faces at z = 0 and depth, a hole, both faces inside", "[geometry]") {
  const Glyph g = ring_glyph(0.5);
  const auto through = crossings(Ray{{0.75, 0, -2}, {0, 0, 1}}, g);
  REQUIRE(through.size() == 2);
  CHECK(through[0].t == Approx(2.0));
  CHECK(through[1].t == Approx(2.5));
  CHECK(crossings(Ray{{0.1, 0.1, -2}, {0, 0, 1}}, g).empty());  // the hole
  const auto across = crossings(Ray{{-3, 0, 0.25}, {1, 0, 0}}, g);
  REQUIRE(across.size() == 4);
  CHECK(across[0].t == Approx(2.0).epsilon(1e-3));
  CHECK(across[1].t == Approx(2.5).epsilon(1e-3));
  CHECK(inside(Vec3(0.75, 0, 0), g));
  CHECK(inside(Vec3(0.75, 0, 0.5), g));
  CHECK_FALSE(inside(Vec3(0.75, 0, 0.51), g));
  CHECK_FALSE(inside(Vec3(0, 0, 0.25), g));
  CHECK(culling_bounds(g).lo.z == Approx(-1e-6));
  CHECK(culling_bounds(g).hi.z == Approx(0.5 + 1e-6));
}

TEST_CASE("glyph: a negative depth leaves two faces and no inside", "[geometry]") {
  const Glyph g = ring_glyph(-0.5);
  const auto c = crossings(Ray{{0.75, 0, -2}, {0, 0, 1}}, g);
  REQUIRE(c.size() == 2);
  CHECK_FALSE(c[0].toggles);
  CHECK(c[0].visible);
  CHECK(crossings(Ray{{-3, 0, -0.25}, {1, 0, 0}}, g).empty());
  CHECK_FALSE(inside(Vec3(0.75, 0, -0.25), g));
}

TEST_CASE("font: POV-Ray's layout rules on its fonts", "[geometry]") {
  SOLIDRAY_SKIP_IF(!have_fonts(), "POV-Ray's fonts not found in /usr/share/povray-3.7/include");
  std::string error;
  CHECK_FALSE(FontFile::open("/nonexistent.ttf", FontCharset::ascii, error));
  CHECK_FALSE(error.empty());
  CHECK_FALSE(FontFile::open(std::string(kFontDir) + "colors.inc", FontCharset::ascii, error));
  // The first glyph's left edge is at 0; every glyph keeps its place when letters follow.
  const auto av = glyphs_of("timrom.ttf", "AV");
  const auto a = glyphs_of("timrom.ttf", "A");
  REQUIRE(av.size() == 2);
  CHECK(av[0].origin == Vec2(0.0));
  CHECK(av[0].shape->lo.x == 0.0);
  CHECK(av[0].shape->hi == a[0].shape->hi);
  // timrom kerns A and V together: V's left edge comes before A's right edge (A's advance is
  // wider than its outline, so without kerning it would come after).
  CHECK(av[1].origin.x < av[0].shape->hi.x);
  const auto ww = glyphs_of("timrom.ttf", "AA");
  CHECK(ww[1].origin.x > ww[0].shape->hi.x);
  // A space has no outline and a box of no size; a repeated letter shares its shape.
  const auto sp = glyphs_of("timrom.ttf", "o o");
  CHECK(sp[1].shape->outline.pieces.empty());
  CHECK(sp[1].shape->lo == sp[1].shape->hi);
  CHECK(sp[0].shape == sp[2].shape);
  // crystal.ttf's tab has an empty glyph: POV-Ray reads the next glyph's outline instead.
  const auto tab = glyphs_of("crystal.ttf", "\t");
  CHECK_FALSE(tab[0].shape->outline.pieces.empty());
}

TEST_CASE("extrusions property: crossings agree with inside tests under random rays and transforms",
          "[geometry]") {
  SOLIDRAY_SKIP_IF(!have_fonts(), "POV-Ray's fonts not found in /usr/share/povray-3.7/include");
  const uint64_t seed = 20240517;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  std::vector<ShapeGeom> solids;
  Prism quad;
  quad.spline = PrismSpline::quadratic;
  quad.points = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 0}};
  Prism cubic;
  cubic.spline = PrismSpline::cubic;
  cubic.height1 = -0.5;
  cubic.points = {{0, -1}, {1, 0}, {0, 1.2}, {-1, 0}, {0, -1}, {1, 0}, {0, 1.2}, {-1, 0}};
  Prism bezier;
  bezier.spline = PrismSpline::bezier;
  bezier.points = {{-1, 0}, {-1, 1}, {1, 1}, {1, 0}, {1, 0}, {1, -1}, {-1, -1}, {-1, 0}};
  Prism conic = square_prism(0.2, 1.0);
  conic.sweep = PrismSweep::conic;
  Prism conic_neg = square_prism(-1.0, -0.3);
  conic_neg.sweep = PrismSweep::conic;
  conic_neg.spline = PrismSpline::linear;
  Prism holed = square_prism(0.0, 1.0);
  for (const Vec2 q : {Vec2(-0.5, -0.5), Vec2(0.5, -0.5), Vec2(0, 0.5), Vec2(-0.5, -0.5)}) holed.points.push_back(q);
  Prism open = holed;
  open.open = true;
  for (const Prism& p : {quad, cubic, bezier, conic, conic_neg, holed, open}) solids.push_back(p);
  for (const char* font : {"timrom.ttf", "cyrvetic.ttf", "crystal.ttf", "povlogo.ttf"})
    for (const PlacedGlyph& g : glyphs_of(font, "B&g%P@"))
      if (!g.shape->outline.pieces.empty()) solids.push_back(Glyph{g.shape, 0.3});
  int checked = 0, hits = 0;
  for (size_t k = 0; k < solids.size(); k++) {
    for (int rep = 0; rep < 6; rep++) {
      ShapeSet set;
      const Transform t = then(then(scaling({uniform(rng, 0.5, 2), uniform(rng, 0.5, 2), uniform(rng, 0.5, 2)}),
                                    rotation({uniform(rng, -90, 90), uniform(rng, -90, 90), uniform(rng, -90, 90)})),
                               translation(rand_point(rng, 0.5)));
      const int id = add(set, solids[k], t);
      CsgProgram prog;
      const int node = compile_shape(set, id, CompileParent{}, false, prog);
      CsgScratch sc;
      const Aabb box = prog.nodes[node].box;
      const Vec3 centre = 0.5 * (box.lo + box.hi);
      const double size = glm::length(box.hi - box.lo);
      for (int r = 0; r < 150; r++) {
        const Vec3 o = centre + 2.0 * size * random_dir(rng);
        const Ray ray{o, glm::normalize(centre + 0.4 * size * Vec3(uniform(rng, -1, 1), uniform(rng, -1, 1),
                                                                  uniform(rng, -1, 1)) - o)};
        const CsgSpans s = evaluate(prog, node, make_csg_ray(ray), 0.0, kInfinity, 0, sc);
        std::vector<CsgEvent> ev(sc.events.begin() + s.begin, sc.events.begin() + s.end);
        sc.events.resize(s.begin);
        INFO("solid " << k << " rep " << rep << " ray " << r);
        CHECK_FALSE(s.starts_inside);
        bool state = s.starts_inside;
        double prev = 0.0;
        for (size_t i = 0; i <= ev.size(); i++) {
          REQUIRE((i == 0 || i == ev.size() || ev[i - 1].t <= ev[i].t));
          const double next = i < ev.size() ? ev[i].t : prev + 3.0 * size;
          if (next - prev > 1e-6) {
            CHECK(inside(prog, node, ray_at(ray, 0.5 * (prev + next))) == state);
            checked++;
          }
          if (i < ev.size()) {
            // Outward normals: against the ray where it enters, along it where it leaves.
            if (ev[i].leaf_node != kNoNode && ev[i].inside_after != state) {
              Vec3 n, shading;
              event_normals(prog, ev[i], n, shading);
              CHECK((glm::dot(n, ray.dir) < 0.0) == ev[i].inside_after);
            }
            state = ev[i].inside_after;
            prev = ev[i].t;
          }
        }
        // The nearest surface and the shadow query agree with the events.
        const auto near = nearest_surface(prog, node, make_csg_ray(ray), kMinIsectDepth, kInfinity, 0, sc);
        const auto any = nearest_surface(prog, node, make_csg_ray(ray), kMinIsectDepth, kInfinity, 0, sc, true);
        double first = kInfinity;
        for (const CsgEvent& e : ev)
          if (e.leaf_node != kNoNode && e.t > kMinIsectDepth) first = std::min(first, e.t);
        CHECK(bool(near) == (first < kInfinity));
        CHECK(bool(any) == bool(near));
        if (near) CHECK(near->t == Approx(first));
        hits += bool(near);
      }
    }
  }
  CHECK(checked > 20000);
  CHECK(hits > 2000);
}

TEST_CASE("extrusions property: prisms and glyphs in CSG with a box and a sphere", "[geometry]") {
  SOLIDRAY_SKIP_IF(!have_fonts(), "POV-Ray's fonts not found in /usr/share/povray-3.7/include");
  const uint64_t seed = 424242;
  INFO("seed " << seed);
  std::mt19937_64 rng(seed);
  const auto word = glyphs_of("timrom.ttf", "Ag");
  Prism cubic;
  cubic.spline = PrismSpline::cubic;
  cubic.points = {{0, -1}, {1, 0}, {0, 1.2}, {-1, 0}, {0, -1}, {1, 0}, {0, 1.2}, {-1, 0}};
  const CsgOp ops[] = {CsgOp::union_op, CsgOp::merge_op, CsgOp::intersection_op, CsgOp::difference_op};
  int checked = 0;
  for (int scene = 0; scene < 120; scene++) {
    ShapeSet set;
    std::vector<int> kids;
    if (scene % 2 == 0) {
      kids.push_back(add(set, cubic, rotation({uniform(rng, -60, 60), uniform(rng, -60, 60), 0})));
    } else {
      std::vector<int> letters;
      for (const PlacedGlyph& g : word)
        letters.push_back(add(set, Glyph{g.shape, 0.4}, then(translation(Vec3(g.origin, 0.0)), scaling(Vec3(1.5)))));
      kids.push_back(add_csg(set, CsgOp::union_op, letters));
    }
    kids.push_back(add(set, Box{rand_point(rng, 0.4) - Vec3(0.5), rand_point(rng, 0.4) + Vec3(0.6)}));
    kids.push_back(add(set, Sphere{rand_point(rng, 0.6), uniform(rng, 0.3, 0.8)}));
    if (rng() % 2) std::swap(kids[0], kids[1 + rng() % 2]);
    const int root = add_csg(set, ops[rng() % 4], kids);
    CsgProgram prog;
    const int node = compile_shape(set, root, CompileParent{}, false, prog);
    CsgScratch sc;
    for (int r = 0; r < 80; r++) {
      const Vec3 o = 5.0 * random_dir(rng);
      const Ray ray{o, glm::normalize(rand_point(rng, 1.0) - o)};
      const CsgSpans s = evaluate(prog, node, make_csg_ray(ray), 0.0, kInfinity, 0, sc);
      std::vector<CsgEvent> ev(sc.events.begin() + s.begin, sc.events.begin() + s.end);
      sc.events.resize(s.begin);
      INFO("scene " << scene << " ray " << r);
      bool state = s.starts_inside;
      double prev = 0.0;
      for (size_t i = 0; i <= ev.size(); i++) {
        const double next = i < ev.size() ? ev[i].t : prev + 10.0;
        if (next - prev > 1e-6) {
          CHECK(inside(prog, node, ray_at(ray, 0.5 * (prev + next))) == state);
          checked++;
        }
        if (i < ev.size()) state = ev[i].inside_after, prev = ev[i].t;
      }
    }
  }
  CHECK(checked > 15000);
}
