// Scene checks against the real POV-Ray: each ShapeSet is written out as POV-Ray syntax with one
// flat colour per primitive (ambient 1, no lights), rendered by `povray` without anti-aliasing,
// and compared pixel by pixel with our closest hits through the same camera rays.
#include "geometry/scene_geometry.h"

#include "tests/geometry/scene_builder.h"
#include "tests/oracle.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>

using namespace solidray;
using namespace solidray::test;

namespace {

constexpr int kWidth = 160, kHeight = 120;

// Primary colours only (components 0 or 1) so that no gamma handling can change them.
Vec3 palette(int shape) {
  const int k = 1 + shape % 7;
  return {double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)};
}

std::string vec(const Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << "<" << v.x << "," << v.y << "," << v.z << ">";
  return s.str();
}

std::string matrix(const Transform& t) {
  std::ostringstream s;
  s.precision(17);
  s << " matrix <";
  for (int c = 0; c < 4; c++)
    for (int r = 0; r < 3; r++) s << t.m[c][r] << (c == 3 && r == 2 ? ">" : ",");
  return s.str();
}

// POV-Ray syntax of one shape and its subtree.
std::string to_pov(const ShapeSet& set, int index, bool clip = false) {
  const Shape& sh = set.shapes[index];
  std::ostringstream o;
  o.precision(17);
  std::visit(
      [&](const auto& g) {
        using T = std::decay_t<decltype(g)>;
        if constexpr (std::is_same_v<T, Sphere>) o << "sphere{" << vec(g.center) << "," << g.radius;
        else if constexpr (std::is_same_v<T, Box>) o << "box{" << vec(g.lo) << "," << vec(g.hi);
        else if constexpr (std::is_same_v<T, Plane>) o << "plane{" << vec(g.normal) << "," << g.distance;
        else if constexpr (std::is_same_v<T, Cylinder>)
          o << "cylinder{" << vec(g.base) << "," << vec(g.cap) << "," << g.radius << (g.open ? " open" : "");
        else if constexpr (std::is_same_v<T, Cone>)
          o << "cone{" << vec(g.base) << "," << g.base_radius << "," << vec(g.cap) << "," << g.cap_radius
            << (g.open ? " open" : "");
        else if constexpr (std::is_same_v<T, Disc>)
          o << "disc{" << vec(g.center) << "," << vec(g.normal) << "," << g.radius << "," << g.hole_radius;
        else if constexpr (std::is_same_v<T, Torus>) o << "torus{" << g.major << "," << g.minor;
        else if constexpr (std::is_same_v<T, Quadric>)
          o << "quadric{" << vec(g.squares) << "," << vec(g.mixed) << "," << vec(g.linear) << "," << g.constant;
        else if constexpr (std::is_same_v<T, Triangle>)
          o << "triangle{" << vec(g.p0) << "," << vec(g.p1) << "," << vec(g.p2);
        else if constexpr (std::is_same_v<T, SmoothTriangle>)
          o << "smooth_triangle{" << vec(g.p0) << "," << vec(g.n0) << "," << vec(g.p1) << "," << vec(g.n1) << ","
            << vec(g.p2) << "," << vec(g.n2);
        else if constexpr (std::is_same_v<T, Polygon>) {
          o << "polygon{" << g.points.size();
          for (const Vec3& p : g.points) o << "," << vec(p);
        } else if constexpr (std::is_same_v<T, Mesh>) {
          o << "mesh{";
          for (const MeshFace& f : g.faces)
            o << "triangle{" << vec(g.vertices[f.v[0]]) << "," << vec(g.vertices[f.v[1]]) << ","
              << vec(g.vertices[f.v[2]]) << "}";
          if (g.has_inside_vector) o << " inside_vector " << vec(g.inside_vector);
        } else if constexpr (std::is_same_v<T, Csg>) {
          const char* names[] = {"union", "merge", "intersection", "difference"};
          o << names[int(g.op)] << "{";
          for (int c : g.children) o << to_pov(set, c, clip) << "\n";
        }
      },
      sh.geom);
  if (!std::holds_alternative<Csg>(sh.geom) && !clip)
    o << " pigment{rgb " << vec(palette(index)) << "} finish{ambient 1 diffuse 0}";
  if (sh.inverse) o << " inverse";
  if (!sh.clipped_by.empty()) {
    o << " clipped_by{";
    for (int c : sh.clipped_by) o << to_pov(set, c, true);
    o << "}";
  }
  if (!sh.bounded_by.empty()) {
    o << " bounded_by{";
    for (int c : sh.bounded_by) o << to_pov(set, c, true);
    o << "}";
  }
  if (!is_identity(transform_of(set, sh))) o << matrix(transform_of(set, sh));
  o << "}";
  return o.str();
}

struct Camera {
  Vec3 location{0, 2, -6};
  Vec3 look_at{0, 0, 0};
};

// POV-Ray 3.7's default perspective camera after look_at (right 1.33, up 1, direction 1).
Ray camera_ray(const Camera& cam, int i, int j) {
  const Vec3 dir = glm::normalize(cam.look_at - cam.location);
  const Vec3 right = glm::normalize(glm::cross(Vec3(0, 1, 0), dir)) * 1.33;
  const Vec3 up = glm::normalize(glm::cross(dir, right));
  const double x = (i + 0.5) / kWidth - 0.5, y = 0.5 - (j + 0.5) / kHeight;
  return {cam.location, glm::normalize(dir + x * right + y * up)};
}

// Reads a binary PPM (P6, 8 bits) into rgb bytes; empty on failure.
std::vector<unsigned char> read_ppm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  in >> magic;
  auto next_int = [&]() {
    int v = 0;
    while (in >> std::ws && in.peek() == '#') in.ignore(1 << 20, '\n');
    in >> v;
    return v;
  };
  const int w = next_int(), h = next_int(), maxv = next_int();
  in.get();
  if (magic != "P6" || w != kWidth || h != kHeight || maxv != 255) return {};
  std::vector<unsigned char> px(size_t(w) * h * 3);
  in.read(reinterpret_cast<char*>(px.data()), std::streamsize(px.size()));
  return px;
}

// Fraction of pixels whose colour differs between POV-Ray and us (all of them when povray fails).
double compare_with_povray(const std::string& name, const ShapeSet& set, const Camera& cam) {
  const std::string dir = std::string(SOLIDRAY_BINARY) + "-pov";
  std::system(("mkdir -p '" + dir + "'").c_str());
  const std::string pov = dir + "/" + name + ".pov", ppm = dir + "/" + name + ".ppm";
  {
    std::ofstream f(pov);
    f << "#version 3.7;\nglobal_settings{assumed_gamma 1}\n";
    f << "camera{location " << vec(cam.location) << " look_at " << vec(cam.look_at) << "}\n";
    for (int r : set.roots) f << to_pov(set, r) << "\n";
  }
  const std::string cmd = "povray +I'" + pov + "' +O'" + ppm + "' +FP8 +W" + std::to_string(kWidth) + " +H" +
                          std::to_string(kHeight) + " -A -D -GA -V +WT1 >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return 1.0;
  const std::vector<unsigned char> px = read_ppm(ppm);
  if (px.empty()) return 1.0;
  const SceneGeometry geo = build_geometry(set);
  int differ = 0;
  std::ostringstream where;
  for (int j = 0; j < kHeight; j++) {
    for (int i = 0; i < kWidth; i++) {
      const auto h = intersect(geo, camera_ray(cam, i, j), kMinIsectDepth, kInfinity);
      const Vec3 c = h ? palette(h->shape) : Vec3(0.0);
      const unsigned char* p = &px[(size_t(j) * kWidth + i) * 3];
      bool same = true;
      for (int k = 0; k < 3; k++) same &= std::abs(int(p[k]) - int(c[k] * 255)) <= 2;
      if (!same) {
        if (differ < 8)
          where << " (" << i << "," << j << " pov " << int(p[0]) << "," << int(p[1]) << "," << int(p[2]) << " us "
                << c.x << "," << c.y << "," << c.z << ")";
        differ++;
      }
    }
  }
  if (differ > 0) std::printf("%s: %d pixels differ:%s\n", name.c_str(), differ, where.str().c_str());
  return double(differ) / (kWidth * kHeight);
}

struct Case {
  const char* name;
  std::function<ShapeSet()> build;
  Camera cam;
  double tolerance = 0.005;  // the scene-test bar: 0.5 % of pixels
};

Case make_case(const char* name, std::function<ShapeSet()> build, Camera cam = {}) {
  return Case{name, std::move(build), cam, 0.005};
}

Mesh octahedron_mesh(double r) {
  Mesh m;
  m.vertices = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  const int f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (auto& t : f) m.faces.push_back(MeshFace{{t[0], t[1], t[2]}, {kNoNormal, kNoNormal, kNoNormal}});
  m.has_inside_vector = true;
  m.inside_vector = {0.3, 0.5, 0.7};
  return m;
}

std::vector<Case> cases() {
  std::vector<Case> cs;
  cs.push_back(make_case("difference_spheres", [] {
                  ShapeSet s;
                  s.roots = {add_csg(s, CsgOp::difference_op, {add(s, Sphere{{0, 0, 0}, 1.5}), add(s, Sphere{{0.8, 0.5, -0.8}, 1})})};
                  return s;
                }));
  cs.push_back(make_case("intersection_sphere_box_cylinder", [] {
                  ShapeSet s;
                  const int i = add_csg(s, CsgOp::intersection_op, {add(s, Sphere{{0, 0, 0}, 1.4}), add(s, Box{{-1, -1, -1}, {1, 1, 1}})});
                  s.roots = {add_csg(s, CsgOp::difference_op, {i, add(s, Cylinder{{0, -2, 0}, {0, 2, 0}, 0.5, false}),
                                                               add(s, Cylinder{{-2, 0, 0}, {2, 0, 0}, 0.5, false})})};
                  set_transform(s, s.roots[0], rotation({20, 30, 0}));
                  return s;
                }));
  // POV-Ray speckles on this one (about 0.25 % of pixels, the cutter's faces flush with the cube's
  // are computed a rounding error off the face after the translation); we never do.
  cs.push_back(make_case("coincident_flush_difference", [] {
                  ShapeSet s;
                  s.roots = {add_csg(s, CsgOp::difference_op, {add(s, Box{{0, 0, 0}, {1, 1, 1}}), add(s, Box{{0.5, 0, 0}, {1, 1, 1}}),
                                                               add(s, Box{{0.2, 0.2, -1}, {0.4, 0.4, 0}})})};
                  set_transform(s, s.roots[0], translation({-0.5, -0.5, -0.5}));
                  return s;
                }, Camera{{3, 2, -3}, {0, 0, 0}}));
  cs.push_back(make_case("coincident_merge_and_union", [] {
                  ShapeSet s;
                  const int a = add(s, Box{{-1, 0, 0}, {0, 1, 1}}), b = add(s, Box{{0, 0, 0}, {1, 1, 1}});
                  const int c = add(s, Box{{-1, -1.5, 0}, {0, -0.5, 1}}), d = add(s, Box{{0, -1.5, 0}, {1, -0.5, 1}});
                  s.roots = {add_csg(s, CsgOp::merge_op, {a, b}), add_csg(s, CsgOp::union_op, {c, d}), add(s, Plane{{0, 1, 0}, -1.5})};
                  return s;
                }, Camera{{2, 2, -4}, {0, -0.2, 0.5}}));
  cs.push_back(make_case("plate_with_holes", [] {
                  ShapeSet s;
                  std::vector<int> ops{add(s, Box{{-2, -0.3, -2}, {2, 0.3, 2}})};
                  for (int i = 0; i < 7; i++)
                    for (int j = 0; j < 7; j++) {
                      const double x = -1.5 + 0.5 * i, z = -1.5 + 0.5 * j;
                      ops.push_back(add(s, Cylinder{{x, -1, z}, {x, 1, z}, 0.15, (i + j) % 2 == 0}));
                    }
                  s.roots = {add_csg(s, CsgOp::difference_op, ops), add(s, Plane{{0, 1, 0}, -1})};
                  return s;
                }, Camera{{1, 4, -4}, {0, 0, 0}}));
  cs.push_back(make_case("inverse_and_nested", [] {
                  ShapeSet s;
                  const int sp = add(s, Sphere{{0, 0, 0}, 1.2});
                  s.shapes[sp].inverse = true;
                  const int inner = add_csg(s, CsgOp::union_op, {add(s, Sphere{{0.6, 0, 0}, 0.6}), add(s, Sphere{{-0.6, 0, 0}, 0.6})});
                  s.shapes[inner].inverse = true;
                  const int i = add_csg(s, CsgOp::intersection_op, {add(s, Box{{-1, -1, -1}, {1, 1, 1}}), sp});
                  s.roots = {i, add_csg(s, CsgOp::intersection_op, {add(s, Box{{-1.2, -0.5, -0.5}, {1.2, 0.5, 0.5}}), inner})};
                  set_transform(s, s.roots[1], translation({0, 2, 0}));
                  set_transform(s, i, rotation({0, 30, 0}));
                  return s;
                }, Camera{{1, 2, -6}, {0, 0.8, 0}}));
  cs.push_back(make_case("clipped_and_bounded", [] {
                  ShapeSet s;
                  const int sp = add(s, Sphere{{-1, 0, 0}, 1});
                  s.shapes[sp].clipped_by = {add(s, Plane{{0.3, 1, -0.4}, 0.2})};
                  const int sp2 = add_csg(s, CsgOp::difference_op, {add(s, Sphere{{1.3, 0, 0}, 1}), add(s, Sphere{{1.3, -1, 0}, 0.3})});
                  s.shapes[sp2].bounded_by = {add(s, Box{{0.3, -0.5, -1}, {2.3, 1, 1}})};
                  // On a primitive POV-Ray removes the bound (Remove_Bounds): this one is ignored.
                  const int sp3 = add(s, Sphere{{0, 1.5, 1}, 0.5});
                  s.shapes[sp3].bounded_by = {add(s, Box{{-1, 1.6, 0}, {1, 3, 2}})};
                  s.roots = {sp, sp2, sp3};
                  return s;
                }));
  cs.push_back(make_case("torus_cone_disc", [] {
                  ShapeSet s;
                  const int t = add(s, Torus{1, 0.3}, rotation({60, 0, 20}));
                  const int k = add_csg(s, CsgOp::difference_op, {t, add(s, Box{{0, -2, -2}, {2, 2, 2}})});
                  const int c = add(s, Cone{{1.5, -1, 0}, 0.6, {1.5, 1, 0.3}, 0.1, false});
                  const int d = add(s, Disc{{-1.2, 1, 1}, {0, 0.5, -1}, 0.8, 0.3});
                  s.roots = {k, c, d};
                  return s;
                }));
  cs.push_back(make_case("polygon_quadric_mesh", [] {
                  ShapeSet s;
                  Polygon poly;
                  poly.points = {{-2, -1, 1}, {0, -1, 1}, {0, 1, 1}, {-2, 1, 1}, {-2, -1, 1},
                                 {-1.5, -0.5, 1}, {-0.5, -0.5, 1}, {-0.5, 0.5, 1}, {-1.5, 0.5, 1}, {-1.5, -0.5, 1}};
                  const int p = add(s, poly);
                  const int q = add(s, Quadric{{1, 4, 1}, {0, 0, 0}, {0, 0, 0}, -1});
                  const int qi = add_csg(s, CsgOp::intersection_op, {q, add(s, Box{{-0.5, -1, -2}, {2, 1, 2}})});
                  set_transform(s, qi, translation({1.2, 0.8, 0}));
                  const int m = add(s, octahedron_mesh(0.9));
                  const int md = add_csg(s, CsgOp::difference_op, {m, add(s, Sphere{{0.4, 0.4, -0.4}, 0.5})});
                  set_transform(s, md, translation({1, -0.9, -0.5}));
                  s.roots = {p, qi, md};
                  return s;
                }));
  // Random CSG trees of every primitive (no exact coincidences): the general semantics.
  for (int seed = 1; seed <= 16; seed++) {
    static char names[16][24];
    std::snprintf(names[seed - 1], sizeof names[0], "random_%02d", seed);
    cs.push_back(make_case(names[seed - 1], [seed] {
      std::mt19937_64 rng(uint64_t(seed) * 7919);
      ShapeSet s;
      s.roots = {random_tree(s, rng, 3, true)};
      return s;
    }));
  }
  // Deviations seen while developing, both POV-Ray's and so within tolerance here: rays grazing
  // the top of a torus tube, whose two close roots POV-Ray's quartic solver loses (with or
  // without sturm; ours lie on the surface to 1e-6), and rays near a tilted disc in an
  // intersection, which POV-Ray culls by a box of the disc whose orientation is its own (we use
  // the largest such box).
  return cs;
}

}  // namespace

TEST_CASE("pov: CSG scenes render as POV-Ray renders them", "[geometry][pov]") {
  SOLIDRAY_SKIP_IF(!have_povray(), "povray not found on PATH; no comparison with POV-Ray");
  for (const Case& c : cases()) {
    const double frac = compare_with_povray(c.name, c.build(), c.cam);
    INFO(c.name << ": " << frac * 100 << " % of pixels differ");
    CHECK(frac <= c.tolerance);
  }
}

// Shrinks a mismatching random scene to a small one that still mismatches (hidden; set
// SOLIDRAY_POVMIN_SEED=n to pick the random case).
TEST_CASE("pov: minimise a mismatching random scene", "[.povmin]") {
  SOLIDRAY_SKIP_IF(!have_povray(), "povray not found on PATH");
  const char* env = std::getenv("SOLIDRAY_POVMIN_SEED");
  const int seed = env ? std::atoi(env) : 2;
  std::mt19937_64 rng(uint64_t(seed) * 7919);
  ShapeSet s;
  s.roots = {random_tree(s, rng, 3, true)};
  const Camera cam;
  auto bad = [&](const ShapeSet& t) { return compare_with_povray("min", t, cam) * kWidth * kHeight >= 3; };
  REQUIRE(bad(s));
  bool changed = true;
  while (changed) {
    changed = false;
    // Try each simplification; keep the first that still mismatches.
    std::vector<ShapeSet> tries;
    for (int k = 0; k < int(s.shapes.size()); k++) {
      const Shape& sh = s.shapes[k];
      if (const Csg* c = std::get_if<Csg>(&sh.geom)) {
        for (size_t i = 0; i < c->children.size(); i++) {
          if (k == s.roots[0]) {
            ShapeSet t = s;
            t.roots = {c->children[i]};
            tries.push_back(t);
          }
          if (c->children.size() > 1) {
            ShapeSet t = s;
            auto& ch = std::get<Csg>(t.shapes[k].geom).children;
            ch.erase(ch.begin() + long(i));
            tries.push_back(t);
          }
        }
      }
      if (sh.inverse) {
        ShapeSet t = s;
        t.shapes[k].inverse = false;
        tries.push_back(t);
      }
      if (!sh.clipped_by.empty()) {
        ShapeSet t = s;
        t.shapes[k].clipped_by.clear();
        tries.push_back(t);
      }
      if (!is_identity(transform_of(s, sh))) {
        ShapeSet t = s;
        set_transform(t, k, Transform{});
        tries.push_back(t);
      }
    }
    for (const ShapeSet& t : tries) {
      if (bad(t)) {
        s = t;
        changed = true;
        break;
      }
    }
  }
  std::printf("minimal scene:\n%s\n", to_pov(s, s.roots[0]).c_str());
  compare_with_povray("min", s, cam);
}
