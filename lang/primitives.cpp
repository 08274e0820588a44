// The syntax of every solid: one parameter reader per keyword and the table of them (kSolids).
// Each reads the solid's own parameters; the object modifiers that follow are read by parse_object.
#include "lang/solids.h"

#include "func/function.h"
#include "geometry/font.h"
#include "lang/expressions.h"
#include "lang/images.h"
#include "lang/patterns.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace solidray {

namespace {

// A number for a message: "-0.5", "0", "1e+300".
std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// An optional comma between list items: POV-Ray's commas between parameters are all optional.
void optional_comma(Parser& p) { p.accept_symbol(","); }

// A float that a vector may follow without a comma: a literal number is read alone, so that in
// "v_steps 8 <0, 0, 2>" or "poly { 4 <1, ...> }" the '<' starts the vector instead of a comparison.
double parse_number_before_vector(Parser& p) {
  const PToken at = p.peek();
  if (at.tok.kind != TokenKind::number) return p.parse_float();
  p.next();
  return at.tok.number;
}

// True when the corners lie on one line (or coincide): the triangle has no surface.
bool is_degenerate(const Triangle& t) {
  const Vec3 e1 = t.p1 - t.p0, e2 = t.p2 - t.p0;
  return glm::length(glm::cross(e1, e2)) <= 1e-12 * glm::length(e1) * glm::length(e2);
}

// triangle = "triangle" "{" vector "," vector "," vector ;
Triangle parse_triangle_points(Parser& p) {
  Triangle t;
  t.p0 = p.parse_vector();
  p.accept_symbol(",");
  t.p1 = p.parse_vector();
  p.accept_symbol(",");
  t.p2 = p.parse_vector();
  return t;
}

// smooth_triangle = "smooth_triangle" "{" vector "," vector { "," vector } ;  (3 points, 3 normals)
SmoothTriangle parse_smooth_triangle_points(Parser& p) {
  SmoothTriangle t;
  Vec3* slots[6] = {&t.p0, &t.n0, &t.p1, &t.n1, &t.p2, &t.n2};
  for (int i = 0; i < 6; i++) {
    if (i > 0) p.accept_symbol(",");
    *slots[i] = p.parse_vector();
  }
  // POV-Ray normalises the vertex normals before interpolating between them.
  for (Vec3* n : {&t.n0, &t.n1, &t.n2})
    if (glm::dot(*n, *n) > 0.0) *n = glm::normalize(*n);
  return t;
}

// The texture list of a mesh being read: each distinct texture once (POV-Ray's
// Mesh_Hash_Texture), in the order first met.
struct MeshTextures {
  std::vector<std::shared_ptr<const TextureValue>> list;
  int index_of(const std::shared_ptr<const TextureValue>& t) {
    for (size_t i = 0; i < list.size(); i++)
      if (list[i] == t) return int(i);
    list.push_back(t);
    return int(list.size()) - 1;
  }
};

// A declared texture named in a mesh triangle's texture or texture_list (POV-Ray takes
// identifiers only there).
std::shared_ptr<const TextureValue> parse_texture_identifier(Parser& p, const PToken& keyword) {
  const PToken t = p.next();
  const auto* tex = t.tok.kind == TokenKind::identifier && t.sym
                        ? std::get_if<std::shared_ptr<const TextureValue>>(&t.sym->data)
                        : nullptr;
  if (!tex) p.fail(t.tok, "expected a texture identifier in '" + std::string(keyword.tok.text) + "' of a mesh triangle, found " + p.describe(t.tok));
  return *tex;
}

// What may follow a mesh triangle's corners: `uv_vectors` uv, uv, uv (into `uvs`) and its
// texture: `texture { T }` (one) or `texture_list { T1, T2, T3 }` (one per corner, blended).
void finish_mesh_triangle(Parser& p, const PToken& keyword, std::optional<std::array<Vec2, 3>>& uvs,
                          std::array<int, 3>& textures, MeshTextures& list) {
  for (;;) {
    PToken k = p.next();
    if (is_text(k, "}")) return;
    if (is_text(k, "uv_vectors")) {
      std::array<Vec2, 3> corners;
      for (int i = 0; i < 3; i++) {
        if (i > 0) p.accept_symbol(",");
        const Vec3 v = p.parse_vector();
        corners[i] = Vec2(v.x, v.y);
      }
      uvs = corners;
      continue;
    }
    if (is_text(k, "texture") || is_text(k, "texture_list")) {
      p.expect_open(k);
      const int count = is_text(k, "texture") ? 1 : 3;
      textures = {-1, -1, -1};
      for (int i = 0; i < count; i++) {
        if (i > 0) p.accept_symbol(",");
        textures[size_t(i)] = list.index_of(parse_texture_identifier(p, k));
      }
      p.expect_symbol("}", "to close '" + std::string(k.tok.text) + "'");
      continue;
    }
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in '" + std::string(keyword.tok.text) + "' of a mesh");
  }
}

// The order of a poly (POV-Ray's range). Orders above kMaxPolynomialOrder parse but make the
// object unsupported, so that include files declaring them still load.
int parse_polynomial_order(Parser& p, std::string_view keyword, ObjectNode& node) {
  const PToken at = p.peek();
  const double order = parse_number_before_vector(p);
  if (order < 2 || order > 35 || order != std::floor(order))
    p.fail(at.tok, "the order of '" + std::string(keyword) + "' must be a whole number from 2 to 35, found " +
                       p.describe(at.tok));
  if (order > kMaxPolynomialOrder)
    node.unsupported = Unsupported{std::string(keyword), at.tok.loc, "order " + std::to_string(int(order))};
  return int(order);
}

// coefficients = "<" float { "," float } ">" ;  exactly polynomial_terms(order) of them
std::vector<double> parse_coefficients(Parser& p, std::string_view keyword, int order) {
  const int count = polynomial_terms(order);
  const PToken open = p.next();
  if (!is_text(open, "<"))
    p.fail(open.tok, "expected '<' and the " + std::to_string(count) + " coefficients of '" + std::string(keyword) +
                         "', found " + p.describe(open.tok));
  std::vector<double> coeffs;
  Parser::AngleContext angle(p, true);
  for (;;) {
    coeffs.push_back(p.parse_float());
    if (p.accept_symbol(">")) break;
    p.accept_symbol(",");
    if (p.accept_symbol(">")) break;  // a trailing comma
  }
  if (int(coeffs.size()) != count)
    p.fail(open.tok, "'" + std::string(keyword) + "' of order " + std::to_string(order) + " needs " +
                         std::to_string(count) + " coefficients, found " + std::to_string(coeffs.size()));
  return coeffs;
}

int add_vertex(Mesh& m, const Vec3& v) {
  m.vertices.push_back(v);
  return int(m.vertices.size()) - 1;
}

int add_normal(Mesh& m, const Vec3& n) {
  m.normals.push_back(n);
  return int(m.normals.size()) - 1;
}

// POV-Ray makes a mesh face whose three (unit) vertex normals are equal a flat one, shaded with
// the face's own normal (|n1 - n2|² and |n1 - n3|² at most its EPSILON, 1e-10).
void flatten_equal_normals(Mesh& m) {
  for (MeshFace& f : m.faces) {
    if (f.n[0] == kNoNormal || f.n[1] == kNoNormal || f.n[2] == kNoNormal) continue;
    const Vec3 d1 = m.normals[size_t(f.n[0])] - m.normals[size_t(f.n[1])];
    const Vec3 d2 = m.normals[size_t(f.n[0])] - m.normals[size_t(f.n[2])];
    if (glm::dot(d1, d1) <= 1e-10 && glm::dot(d2, d2) <= 1e-10) f.n[0] = f.n[1] = f.n[2] = kNoNormal;
  }
}

// mesh = "mesh" "{" { triangle | smooth_triangle } [ "inside_vector" vector ] [ "hierarchy" bool ] ;
Mesh parse_mesh(Parser& p, const PToken& keyword, ObjectNode& node) {
  Mesh m;
  MeshTextures textures;
  int surfaces = 0;  // triangles that are not degenerate
  // Each triangle's uv_vectors (POV-Ray: <0, 0> at the corners of those without).
  std::vector<std::array<Vec2, 3>> face_uvs;
  bool any_uv = false;
  for (;;) {
    PToken k = p.next();
    if (is_text(k, "triangle") || is_text(k, "smooth_triangle")) {
      p.expect_open(k);
      MeshFace f;
      if (is_text(k, "triangle")) {
        const Triangle t = parse_triangle_points(p);
        surfaces += !is_degenerate(t);
        f.v[0] = add_vertex(m, t.p0), f.v[1] = add_vertex(m, t.p1), f.v[2] = add_vertex(m, t.p2);
      } else {
        const SmoothTriangle t = parse_smooth_triangle_points(p);
        surfaces += !is_degenerate(Triangle{.p0 = t.p0, .p1 = t.p1, .p2 = t.p2});
        f.v[0] = add_vertex(m, t.p0), f.v[1] = add_vertex(m, t.p1), f.v[2] = add_vertex(m, t.p2);
        f.n[0] = add_normal(m, t.n0), f.n[1] = add_normal(m, t.n1), f.n[2] = add_normal(m, t.n2);
      }
      std::optional<std::array<Vec2, 3>> uvs;
      std::array<int, 3> face_textures = {-1, -1, -1};
      finish_mesh_triangle(p, k, uvs, face_textures, textures);
      any_uv = any_uv || uvs.has_value();
      face_uvs.push_back(uvs.value_or(std::array<Vec2, 3>{}));
      m.faces.push_back(f);
      m.face_textures.push_back(face_textures);
      continue;
    }
    // POV-Ray drops degenerate triangles from a mesh and refuses one left with none.
    if (surfaces == 0 && is_text(k, "}")) p.fail(keyword.tok, "no triangles in 'mesh' (POV-Ray refuses an empty mesh)");
    if (is_text(k, "inside_vector")) {
      m.inside_vector = p.parse_vector();
      m.has_inside_vector = true;
      continue;
    }
    if (is_text(k, "hierarchy")) {
      p.parse_bool_optional();
      continue;
    }
    p.unget(k);
    for (size_t i = 0; i < face_uvs.size() && any_uv; i++) {
      const int base = int(m.uvs.size());
      m.uvs.insert(m.uvs.end(), face_uvs[i].begin(), face_uvs[i].end());
      m.uv_faces.push_back({base, base + 1, base + 2});
    }
    flatten_equal_normals(m);
    if (textures.list.empty()) m.face_textures.clear();
    node.part_textures = std::move(textures.list);
    return m;
  }
}

// True when the token starts a float rather than a vector (POV-Ray's CASE_FLOAT): a number, a sign
// or '(', a float identifier, a float function.
bool starts_float(const PToken& t) {
  if (t.tok.kind == TokenKind::number || is_text(t, "-") || is_text(t, "+") || is_text(t, "(")) return true;
  if (t.tok.kind == TokenKind::identifier) return t.sym && std::holds_alternative<double>(t.sym->data);
  if (t.tok.kind != TokenKind::keyword || (t.tok.role != KeywordRole::constant && t.tok.role != KeywordRole::function))
    return false;
  const std::string_view w = t.tok.text;
  static constexpr std::string_view kVectors[] = {"x", "y", "z", "t", "u", "v", "min_extent", "max_extent", "trace"};
  if (std::find(std::begin(kVectors), std::end(kVectors), w) != std::end(kVectors)) return false;
  return w[0] != 'v';  // vrotate, vcross, vnormalize, ... return vectors
}

// A counted list "{ n, item, item, ... }" of vectors (vertex_vectors, normal_vectors, uv_vectors).
std::vector<Vec3> parse_vector_list(Parser& p, const PToken& keyword) {
  p.expect_open(keyword);
  // A literal count is read alone: in "14 <-1, ...>" the '<' starts the first vector, not a comparison.
  const PToken count = p.peek();
  int n;
  if (count.tok.kind == TokenKind::number) {
    p.next();
    n = int(count.tok.number);
  } else {
    n = int(p.parse_float());
  }
  std::vector<Vec3> list;
  list.reserve(size_t(std::max(0, n)));
  for (int i = 0; i < n; i++) {
    optional_comma(p);
    list.push_back(p.parse_vector());
  }
  optional_comma(p);  // a trailing comma before '}' is accepted (objects/mesh2.pov has one)
  p.expect_symbol("}", "to close '" + std::string(keyword.tok.text) + "'");
  return list;
}

// POV-Ray's corner uvs of a mesh2: uv_indices (one per face, in range), else the vertex indices
// when there are as many uv_vectors as vertices, else the one uv (<0, 0> when none is given).
void mesh2_uv_faces(Parser& p, const PToken& keyword, const std::optional<PToken>& uv_indices,
                    const std::vector<std::array<int, 3>>& uv_faces, Mesh& m) {
  if (uv_indices) {
    if (uv_faces.size() != m.faces.size())
      p.fail(uv_indices->tok, "'uv_indices' of 'mesh2' must list one entry per face (" + std::to_string(m.faces.size()) +
                                  "), found " + std::to_string(uv_faces.size()));
    for (const auto& f : uv_faces)
      for (int c : f)
        if (c < 0 || c >= int(m.uvs.size()))
          p.fail(uv_indices->tok, "'uv_indices' of 'mesh2' names uv " + std::to_string(c) + ", but there are " +
                                      std::to_string(m.uvs.size()));
    m.uv_faces = uv_faces;
    return;
  }
  if (m.uvs.empty()) return;
  if (m.uvs.size() == m.vertices.size()) {
    for (const MeshFace& f : m.faces) m.uv_faces.push_back({f.v[0], f.v[1], f.v[2]});
  } else if (m.uvs.size() == 1) {
    m.uv_faces.assign(m.faces.size(), {0, 0, 0});
  } else {
    p.fail(keyword.tok, "'mesh2' has " + std::to_string(m.uvs.size()) + " uv_vectors for " +
                            std::to_string(m.vertices.size()) + " vertices and no 'uv_indices' (POV-Ray: Missing uv_indicies section in mesh2)");
  }
}

// texture_list = "texture_list" "{" count { "texture" "{" ... "}" [ "," ] } "}" ;
std::vector<std::shared_ptr<const TextureValue>> parse_mesh2_texture_list(Parser& p, const PToken& keyword) {
  p.expect_open(keyword);
  const int n = int(p.parse_float());
  std::vector<std::shared_ptr<const TextureValue>> list;
  for (int i = 0; i < n; i++) {
    optional_comma(p);
    const PToken t = p.next();
    if (!is_text(t, "texture"))
      p.fail(t.tok, "expected 'texture' (entry " + std::to_string(i + 1) + " of " + std::to_string(n) +
                        " in 'texture_list'), found " + p.describe(t.tok));
    list.push_back(p.parse_texture(t));
  }
  optional_comma(p);
  p.expect_symbol("}", "to close 'texture_list'");
  return list;
}

// The texture indices after a face of face_indices: none, one (the face's texture) or three
// (one per corner); a following value is one when it starts a float, as POV-Ray decides
// ("F1+A, F2+A" with vectors F1, F2 are two faces). Indices must name texture_list entries.
std::array<int, 3> parse_face_textures(Parser& p, int count) {
  std::array<int, 3> t = {-1, -1, -1};
  for (int i = 0; i < 3 && p.at_symbol(","); i++) {
    PToken comma = p.next();
    if (!starts_float(p.peek())) {
      p.unget(comma);
      break;
    }
    const PToken at = p.peek();
    const double index = p.parse_float();
    if (index < 0 || int(index) >= count)
      p.fail(at.tok, "texture index " + format_number(index) + " is out of range in 'mesh2' (its texture_list has " +
                         std::to_string(count) + (count == 1 ? " entry)" : " entries)"));
    t[size_t(i)] = int(index);
  }
  return t;
}

// mesh2 = "mesh2" "{" vertex_vectors [ normal_vectors ] [ uv_vectors ] [ texture_list ]
//         face_indices [ normal_indices ] [ uv_indices ] [ "inside_vector" vector ] ;
Mesh parse_mesh2(Parser& p, const PToken& keyword, ObjectNode& node) {
  Mesh m;
  std::vector<std::array<int, 3>> faces, normal_faces, uv_faces;
  bool any_face_texture = false;
  std::optional<PToken> uv_indices;
  for (;;) {
    PToken k = p.next();
    if (is_text(k, "vertex_vectors")) {
      m.vertices = parse_vector_list(p, k);
    } else if (is_text(k, "normal_vectors")) {
      m.normals = parse_vector_list(p, k);
      // POV-Ray normalises them, and makes a zero one <1, 0, 0> (with a warning).
      bool zero = false;
      for (Vec3& n : m.normals) {
        if (std::abs(n.x) < 1e-10 && std::abs(n.y) < 1e-10 && std::abs(n.z) < 1e-10) n = Vec3(1.0, 0.0, 0.0), zero = true;
        n = glm::normalize(n);
      }
      if (zero) p.warn(k.tok, "a normal vector in 'mesh2' is zero; POV-Ray makes it <1, 0, 0>");
    } else if (is_text(k, "uv_vectors")) {
      m.uvs.clear();
      for (const Vec3& v : parse_vector_list(p, k)) m.uvs.push_back(Vec2(v.x, v.y));
    } else if (is_text(k, "texture_list")) {
      node.part_textures = parse_mesh2_texture_list(p, k);
    } else if (is_text(k, "face_indices") || is_text(k, "normal_indices") || is_text(k, "uv_indices")) {
      if (is_text(k, "uv_indices")) uv_indices = k;
      auto& list = is_text(k, "face_indices") ? faces : is_text(k, "normal_indices") ? normal_faces : uv_faces;
      p.expect_open(k);
      const int n = int(p.parse_float());
      for (int i = 0; i < n; i++) {
        optional_comma(p);
        const VecValue v = p.parse_vector_n(3);
        list.push_back({int(v.c[0]), int(v.c[1]), int(v.c[2])});
        if (&list == &faces) {
          m.face_textures.push_back(parse_face_textures(p, int(node.part_textures.size())));
          any_face_texture = any_face_texture || m.face_textures.back()[0] >= 0;
        }
      }
      optional_comma(p);  // shapes.inc's mesh2 macros leave one before '}'
      p.expect_symbol("}", "to close '" + std::string(k.tok.text) + "'");
    } else if (is_text(k, "inside_vector")) {
      m.inside_vector = p.parse_vector();
      m.has_inside_vector = true;
    } else {
      p.unget(k);
      break;
    }
  }
  for (size_t i = 0; i < faces.size(); i++) {
    MeshFace f;
    for (int c = 0; c < 3; c++) {
      if (faces[i][c] < 0 || faces[i][c] >= int(m.vertices.size()))
        p.fail(keyword.tok, "face " + std::to_string(i) + " of 'mesh2' names vertex " + std::to_string(faces[i][c]) +
                                ", but there are " + std::to_string(m.vertices.size()));
      f.v[c] = faces[i][c];
    }
    // Without normal_indices, normal_vectors pair with the vertices one to one (POV-Ray).
    const bool smooth = !m.normals.empty();
    for (int c = 0; c < 3 && smooth; c++) {
      const int n = i < normal_faces.size() ? normal_faces[i][c] : f.v[c];
      f.n[c] = n >= 0 && n < int(m.normals.size()) ? n : kNoNormal;
    }
    m.faces.push_back(f);
  }
  mesh2_uv_faces(p, keyword, uv_indices, uv_faces, m);
  flatten_equal_normals(m);
  if (!any_face_texture) m.face_textures.clear();
  if (m.face_textures.size() != m.faces.size()) m.face_textures.clear();
  return m;
}

// sphere = "sphere" "{" vector "," float ;
std::optional<ShapeGeom> parse_sphere(Parser& p, const PToken&, ObjectNode&) {
  Sphere s;
  s.center = p.parse_vector();
  if (!p.accept_symbol(",") && !p.starts_value(p.peek())) p.expect_symbol(",", "after the centre of 'sphere'");
  const PToken at = p.peek();
  s.radius = p.parse_float();
  if (!(s.radius > 0.0)) p.warn_once(at.tok, "sphere radius " + format_number(s.radius) + " is not positive");
  return s;
}

// box = "box" "{" vector "," vector ;  corners sorted per axis
std::optional<ShapeGeom> parse_box(Parser& p, const PToken&, ObjectNode&) {
  const Vec3 a = p.parse_vector();
  if (!p.accept_symbol(",") && !p.starts_value(p.peek())) p.expect_symbol(",", "between the corners of 'box'");
  const Vec3 b = p.parse_vector();
  return Box{glm::min(a, b), glm::max(a, b)};
}

// plane = "plane" "{" vector "," float ;  normal normalised, distance kept
std::optional<ShapeGeom> parse_plane(Parser& p, const PToken&, ObjectNode&) {
  const PToken at = p.peek();
  const Vec3 n = p.parse_vector();
  if (!p.accept_symbol(",") && !p.starts_value(p.peek())) p.expect_symbol(",", "after the normal of 'plane'");
  const double d = p.parse_float();
  const double len = glm::length(n);
  if (len == 0.0) p.fail(at.tok, "the normal of 'plane' is the zero vector");
  return Plane{n / len, d};
}

// cylinder = "cylinder" "{" vector "," vector "," float [ "open" ] ;
std::optional<ShapeGeom> parse_cylinder(Parser& p, const PToken&, ObjectNode&) {
  Cylinder c;
  c.base = p.parse_vector();
  p.accept_symbol(",");
  c.cap = p.parse_vector();
  p.accept_symbol(",");
  c.radius = p.parse_float();
  c.open = p.accept_keyword("open");
  return c;
}

// cone = "cone" "{" vector "," float "," vector "," float [ "open" ] ;
std::optional<ShapeGeom> parse_cone(Parser& p, const PToken&, ObjectNode&) {
  Cone c;
  c.base = p.parse_vector();
  p.accept_symbol(",");
  c.base_radius = p.parse_float();
  p.accept_symbol(",");
  c.cap = p.parse_vector();
  p.accept_symbol(",");
  c.cap_radius = p.parse_float();
  c.open = p.accept_keyword("open");
  return c;
}

// disc = "disc" "{" vector "," vector "," float [ "," float ] ;
std::optional<ShapeGeom> parse_disc(Parser& p, const PToken&, ObjectNode&) {
  Disc d;
  d.center = p.parse_vector();
  p.accept_symbol(",");
  d.normal = p.parse_vector();
  p.accept_symbol(",");
  d.radius = p.parse_float();
  if (p.accept_symbol(",")) d.hole_radius = p.parse_float();
  return d;
}

// torus = "torus" "{" float "," float ;
std::optional<ShapeGeom> parse_torus(Parser& p, const PToken&, ObjectNode&) {
  Torus t;
  const PToken at = p.peek();
  t.major = p.parse_float();
  p.accept_symbol(",");
  t.minor = p.parse_float();
  if (t.major < 0.0 || t.minor < 0.0) {
    p.warn(at.tok, "negative radii of 'torus' are taken as positive");
    t.major = std::abs(t.major), t.minor = std::abs(t.minor);
  }
  return t;
}

// quadric = "quadric" "{" vector "," vector "," vector "," float ;
std::optional<ShapeGeom> parse_quadric(Parser& p, const PToken&, ObjectNode&) {
  Quadric q;
  q.squares = p.parse_vector();
  p.accept_symbol(",");
  q.mixed = p.parse_vector();
  p.accept_symbol(",");
  q.linear = p.parse_vector();
  p.accept_symbol(",");
  q.constant = p.parse_float();
  return q;
}

// cubic = "cubic" "{" coefficients ;  quartic = "quartic" "{" coefficients ;
// poly = "poly" "{" float "," coefficients ;
std::optional<ShapeGeom> parse_poly(Parser& p, const PToken& keyword, ObjectNode& node) {
  const std::string_view w = keyword.tok.text;
  Polynomial poly;
  if (w == "poly") {
    poly.order = parse_polynomial_order(p, w, node);
    p.accept_symbol(",");
  } else {
    poly.order = w == "cubic" ? 3 : 4;
  }
  poly.coeffs = parse_coefficients(p, w, poly.order);
  if (node.unsupported) return std::nullopt;
  return poly;
}

// polynomial = "polynomial" "{" float [","] { "xyz" "(" float "," float "," float ")" ":" float [","] } ;
std::optional<ShapeGeom> parse_polynomial(Parser& p, const PToken& keyword, ObjectNode& node) {
  Polynomial poly;
  poly.order = parse_polynomial_order(p, keyword.tok.text, node);
  poly.coeffs.assign(polynomial_terms(poly.order), 0.0);
  p.accept_symbol(",");
  while (is_text(p.peek(), "xyz")) {
    p.next();
    p.expect_symbol("(", "after 'xyz'");
    const PToken at = p.peek();
    const double i = p.parse_float();
    p.accept_symbol(",");
    const double j = p.parse_float();
    p.accept_symbol(",");
    const double k = p.parse_float();
    p.expect_symbol(")", "to close 'xyz('");
    p.expect_symbol(":", "after 'xyz(...)'");
    const double value = p.parse_float();
    const int index = i < 0 || j < 0 || k < 0 ? -1 : polynomial_term_index(poly.order, int(i), int(j), int(k));
    if (index < 0)
      p.fail(at.tok, "the term xyz(" + std::to_string(int(i)) + "," + std::to_string(int(j)) + "," +
                         std::to_string(int(k)) + ") is beyond the order " + std::to_string(poly.order) +
                         " of the polynomial");
    poly.coeffs[index] = value;
    p.accept_symbol(",");
  }
  if (node.unsupported) return std::nullopt;
  return poly;
}

std::optional<ShapeGeom> parse_triangle(Parser& p, const PToken& keyword, ObjectNode&) {
  const Triangle t = parse_triangle_points(p);
  if (is_degenerate(t)) p.warn_once(keyword.tok, "degenerate triangle: its corners lie on one line, so it is never seen");
  return t;
}

std::optional<ShapeGeom> parse_smooth_triangle(Parser& p, const PToken&, ObjectNode&) {
  return parse_smooth_triangle_points(p);
}

// polygon = "polygon" "{" float { [","] vector } ;  2-D points lie in z = 0
std::optional<ShapeGeom> parse_polygon(Parser& p, const PToken&, ObjectNode&) {
  Polygon poly;
  const PToken at = p.peek();
  const double count = p.parse_float();
  // Checked before it becomes an int: a count past int's range is undefined to convert.
  if (!(count >= 3.0)) p.fail(at.tok, "'polygon' needs at least 3 points, found " + format_count(count));
  if (count > 1e9) p.fail(at.tok, "'polygon' has too many points: " + format_count(count));
  const int n = int(count);
  size_t start = 0;  // first point of the sub-polygon being read
  for (int i = 0; i < n; i++) {
    optional_comma(p);
    poly.points.push_back(p.parse_vector());
    // A sub-polygon ends where its first point comes again.
    if (poly.points.size() - 1 > start && poly.points.back() == poly.points[start]) start = poly.points.size();
  }
  if (start < poly.points.size()) {
    p.warn(at.tok, "the last sub-polygon of 'polygon' is not closed (its first point does not come again); "
                   "closing it");
    poly.points.push_back(poly.points[start]);
  }
  return poly;
}

// ---- solids of revolution and sweeps (geometry/revolution.cpp, superellipsoid.cpp, sweeps.cpp) ----

// A count of points (or spheres): a whole number of at least `least`. `with` names the spline.
int parse_point_count(Parser& p, std::string_view keyword, int least, std::string_view with, std::string_view noun) {
  const PToken at = p.peek();
  const double n = p.parse_float();
  if (n != std::floor(n) || n < least)
    p.fail(at.tok, "'" + std::string(keyword) + "'" + (with.empty() ? "" : " with " + std::string(with)) +
                       " needs at least " + std::to_string(least) + " " + std::string(noun) + ", found " +
                       p.describe(at.tok));
  return int(n);
}

// lathe = "lathe" "{" [ "linear_spline" | "quadratic_spline" | "cubic_spline" | "bezier_spline" ]
//         float { [","] vector2 } ;
std::optional<ShapeGeom> parse_lathe(Parser& p, const PToken& keyword, ObjectNode&) {
  static constexpr std::pair<std::string_view, LatheSpline> kSplines[] = {
      {"linear_spline", LatheSpline::linear},
      {"quadratic_spline", LatheSpline::quadratic},
      {"cubic_spline", LatheSpline::cubic},
      {"bezier_spline", LatheSpline::bezier}};
  Lathe l;
  std::string_view kind = "linear_spline";  // POV-Ray's default
  for (const auto& [word, spline] : kSplines)
    if (p.accept_keyword(word)) l.spline = spline, kind = word;
  const int least = l.spline == LatheSpline::linear ? 2 : l.spline == LatheSpline::quadratic ? 3 : 4;
  const PToken at = p.peek();
  const int n = parse_point_count(p, keyword.tok.text, least, kind, "points");
  if (l.spline == LatheSpline::bezier && n % 4 != 0)
    p.fail(at.tok, "'lathe' with bezier_spline needs four points per segment, found " + std::to_string(n) + " points");
  for (int i = 0; i < n; i++) {
    optional_comma(p);
    const PToken pt = p.peek();
    const VecValue v = p.parse_vector_n(2);
    // POV-Ray: only the first and last point (which may be control points) may lie at x < 0.
    if (i > 0 && i < n - 1 && v.c[0] < 0.0)
      p.fail(pt.tok, "point " + std::to_string(i + 1) + " of 'lathe' has x < 0 (only the first and last may)");
    l.points.push_back({v.c[0], v.c[1]});
  }
  return l;
}

// sor = "sor" "{" float { [","] vector2 } [ "open" ] ;  heights rising from point 2 to N-1
std::optional<ShapeGeom> parse_sor(Parser& p, const PToken& keyword, ObjectNode&) {
  Sor s;
  const int n = parse_point_count(p, keyword.tok.text, 4, "", "points");
  std::vector<PToken> at;
  for (int i = 0; i < n; i++) {
    optional_comma(p);
    at.push_back(p.peek());
    const VecValue v = p.parse_vector_n(2);
    s.points.push_back({v.c[0], v.c[1]});
  }
  s.open = p.accept_keyword("open");
  const int bad = sor_bad_point(s);
  if (bad >= 0)
    p.fail(at[bad].tok, "point " + std::to_string(bad + 1) + " of 'sor' is not allowed: every x must be >= 0 and the "
                        "heights must rise from the second point to the one before last (POV-Ray: incorrect point)");
  return s;
}

// superellipsoid = "superellipsoid" "{" vector2 ;  <e, n>
std::optional<ShapeGeom> parse_superellipsoid(Parser& p, const PToken&, ObjectNode&) {
  const PToken at = p.peek();
  const VecValue v = p.parse_vector_n(2);
  if (v.c[0] < 0.0 || v.c[1] < 0.0)
    p.fail(at.tok, "the exponents <e, n> of 'superellipsoid' must not be negative");
  return Superellipsoid{v.c[0], v.c[1]};
}

// ovus = "ovus" "{" float [","] float ;  bottom and top radius
std::optional<ShapeGeom> parse_ovus(Parser& p, const PToken& keyword, ObjectNode&) {
  const PToken at = p.peek();
  Ovus o;
  o.bottom_radius = p.parse_float();
  optional_comma(p);
  o.top_radius = p.parse_float();
  if (o.bottom_radius < 0.0 || o.top_radius < 0.0) p.fail(at.tok, "both radii of 'ovus' must be positive");
  if (o.top_radius >= 2.0 * o.bottom_radius) {
    // POV-Ray's "possible parse error": it renders the top sphere alone.
    p.warn(keyword.tok, "the top radius of 'ovus' is at least twice its bottom radius; it is a sphere (as in POV-Ray)");
    return Sphere{Vec3(0.0, o.bottom_radius, 0.0), o.top_radius};
  }
  return o;
}

// sphere_sweep = "sphere_sweep" "{" ( "linear_spline" | "b_spline" | "cubic_spline" ) [","] float
//                { [","] vector [","] float } [ "tolerance" float ] ;
std::optional<ShapeGeom> parse_sphere_sweep(Parser& p, const PToken& keyword, ObjectNode&) {
  static constexpr std::pair<std::string_view, SweepSpline> kSplines[] = {
      {"linear_spline", SweepSpline::linear}, {"b_spline", SweepSpline::b_spline}, {"cubic_spline", SweepSpline::cubic}};
  SphereSweep s;
  std::string_view kind;
  for (const auto& [word, spline] : kSplines)
    if (kind.empty() && p.accept_keyword(word)) s.spline = spline, kind = word;
  if (kind.empty())
    p.fail(p.peek().tok, "expected linear_spline, b_spline or cubic_spline after 'sphere_sweep {', found " +
                             p.describe(p.peek().tok));
  optional_comma(p);
  const int least = s.spline == SweepSpline::linear ? 2 : 4;
  const int n = parse_point_count(p, keyword.tok.text, least, kind, "spheres");
  for (int i = 0; i < n; i++) {
    optional_comma(p);
    s.centers.push_back(p.parse_vector());
    optional_comma(p);
    s.radii.push_back(p.parse_float());
  }
  if (p.accept_keyword("tolerance")) s.tolerance = p.parse_float();
  return s;
}

std::optional<ShapeGeom> parse_mesh_object(Parser& p, const PToken& keyword, ObjectNode& node) {
  return parse_mesh(p, keyword, node);
}
std::optional<ShapeGeom> parse_mesh2_object(Parser& p, const PToken& keyword, ObjectNode& node) {
  return parse_mesh2(p, keyword, node);
}

// POV-Ray's least number of points of a prism per spline (Bézier: one segment).
int least_prism_points(PrismSpline s) {
  switch (s) {
    case PrismSpline::linear: return 3;
    case PrismSpline::quadratic: return 5;
    case PrismSpline::cubic: return 6;
    case PrismSpline::bezier: return 4;
  }
  return 0;
}

const char* spline_name(PrismSpline s) {
  switch (s) {
    case PrismSpline::linear: return "linear";
    case PrismSpline::quadratic: return "quadratic";
    case PrismSpline::cubic: return "cubic";
    case PrismSpline::bezier: return "Bezier";
  }
  return "";
}

// prism = "prism" "{" { "linear_sweep" | "conic_sweep" | "linear_spline" | "quadratic_spline"
//         | "cubic_spline" | "bezier_spline" } float [","] float [","] float { [","] uv_vector }
//         [ "open" ] ;  heights sorted; the count and closing rules are POV-Ray's
std::optional<ShapeGeom> parse_prism(Parser& p, const PToken& keyword, ObjectNode&) {
  Prism prism;
  for (;;) {
    const PToken& k = p.peek();
    if (is_text(k, "linear_sweep")) prism.sweep = PrismSweep::linear;
    else if (is_text(k, "conic_sweep")) prism.sweep = PrismSweep::conic;
    else if (is_text(k, "linear_spline")) prism.spline = PrismSpline::linear;
    else if (is_text(k, "quadratic_spline")) prism.spline = PrismSpline::quadratic;
    else if (is_text(k, "cubic_spline")) prism.spline = PrismSpline::cubic;
    else if (is_text(k, "bezier_spline")) prism.spline = PrismSpline::bezier;
    else break;
    p.next();
  }
  prism.height1 = p.parse_float();
  optional_comma(p);
  prism.height2 = p.parse_float();
  optional_comma(p);
  if (prism.height1 > prism.height2) std::swap(prism.height1, prism.height2);
  const PToken count_at = p.peek();
  // A literal count is read alone: in "4 <-1, -0.3>" the '<' starts the first point.
  double count;
  if (count_at.tok.kind == TokenKind::number) {
    p.next();
    count = count_at.tok.number;
  } else {
    count = p.parse_float();
  }
  const int n = int(count);
  const int least = least_prism_points(prism.spline);
  if (prism.spline != PrismSpline::bezier && n < least)
    p.fail(count_at.tok, "a 'prism' with " + std::string(spline_name(prism.spline)) + " splines needs at least " +
                             std::to_string(least) + " points, found " + std::to_string(n));
  if (prism.spline == PrismSpline::bezier && (n < least || n % 4 != 0))
    p.fail(count_at.tok, "a 'prism' with Bezier splines must have four points per segment, found " + std::to_string(n));
  for (int i = 0; i < n; i++) {
    optional_comma(p);
    const VecValue v = p.parse_vector_n(2);
    prism.points.emplace_back(v.c[0], v.c[1]);
  }
  prism.open = p.accept_keyword("open");
  PrismCurves curves = prism_curves(prism);
  if (!curves.closed && prism.spline == PrismSpline::linear) {
    p.warn(keyword.tok, "the last sub-prism of 'prism' is not closed (its first point does not come again); "
                        "closing it, as POV-Ray does");
    prism.points.push_back(curves.restart);
    curves = prism_curves(prism);
  } else if (!curves.closed) {
    p.warn(keyword.tok, "'prism' is not closed (a sub-prism does not end at its first point); POV-Ray ignores it, "
                        "so it has no surface");
  }
  if (curves.too_few_points)
    p.fail(count_at.tok, "too few points in 'prism': the last spline segment needs points beyond the " +
                             std::to_string(n) + " given (is a sub-prism not closed, or a control point missing?)");
  return prism;
}

// The characters of a text string as POV-Ray 3.7 reads them: with charset ascii (the default)
// every byte, a non-ASCII byte becoming a space from #version 3.5 on; with charset utf8 the UTF-8
// sequences. (solidray's strings hold \uXXXX escapes as UTF-8, so in ascii mode they become spaces
// too, where POV-Ray would look the code up in the font.)
std::vector<uint32_t> text_characters(Parser& p, const std::string& text, const PToken& at) {
  std::vector<uint32_t> out;
  if (p.charset() == 2)
    p.fail(at.tok, "cannot convert a string of charset 'sys' to Unicode (POV-Ray on Unix cannot either)");
  if (p.charset() == 0) {
    bool replaced = false;
    for (const unsigned char c : text) {
      if (c >= 0x80 && p.version() >= 3.5) {
        replaced = true;
        out.push_back(' ');
      } else {
        out.push_back(c);
      }
    }
    if (replaced)
      p.warn(at.tok, "non-ASCII characters of the text are replaced by spaces (charset ascii; use "
                     "global_settings { charset utf8 })");
    return out;
  }
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = text[i];
    const int extra = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : -1;
    bool valid = extra >= 0 && i + extra < text.size();
    uint32_t code = extra <= 0 ? c : c & (0x3F >> extra);
    for (int k = 1; valid && k <= extra; k++) {
      const unsigned char next = text[i + k];
      valid = (next & 0xC0) == 0x80;
      code = (code << 6) | (next & 0x3F);
    }
    if (!valid) p.fail(at.tok, "the text is not valid UTF-8 (charset utf8)");
    out.push_back(code);
    i += 1 + extra;
  }
  return out;
}

// A string term (POV-Ray reads a string, not an expression, so in `"A" -1` the -1 comes next).
std::string parse_string_term(Parser& p) {
  const PToken at = p.peek();
  const Value v = ExprParser(p).postfix();
  if (const auto* s = std::get_if<std::string>(&v.data)) return *s;
  p.fail(at.tok, std::string("expected a string, found a ") + type_name(v));
}

// POV-Ray's built-in fonts (internal 1, 2, 3; anything else is the logo font), compiled into it
// from the same files as its include folder holds.
std::string internal_font(int id) {
  const char* name = id == 1 ? "timrom.ttf" : id == 2 ? "cyrvetic.ttf" : id == 3 ? "crystal.ttf" : "povlogo.ttf";
  return std::string("/usr/share/povray-3.7/include/") + name;
}

// text = "text" "{" ( "ttf" string | "internal" float ) [","] string [","] float [","] vector ;
// POV-Ray's text is a union of one solid per character, turned by 0.001 degrees about each axis
// (against cracks along the axes) before the object's own modifiers. That turn moves the union's
// box as a step of its own (POV-Ray boxes the turned box), so the glyphs sit in an inner union
// that carries it.
std::optional<ShapeGeom> parse_text(Parser& p, const PToken&, ObjectNode& node) {
  const PToken kind = p.next();
  std::string font;
  const PToken font_at = p.peek();
  if (is_text(kind, "ttf")) {
    font = parse_string_term(p);
  } else if (is_text(kind, "internal")) {
    font = internal_font(int(p.parse_float()));
  } else {
    p.fail(kind.tok, "expected 'ttf' or 'internal' and a font in 'text', found " + p.describe(kind.tok));
  }
  optional_comma(p);
  const PToken text_at = p.peek();
  const std::string text = parse_string_term(p);
  optional_comma(p);
  const double depth = p.parse_float();
  optional_comma(p);
  const Vec3 offset = p.parse_vector();
  FontFile& file = p.font_file(font, font_at.tok);
  auto glyphs = std::make_shared<ObjectNode>();
  glyphs->loc = node.loc;
  glyphs->keyword = node.keyword;
  glyphs->geom = Csg{};
  glyphs->transform = rotation(Vec3(0.001));
  for (const PlacedGlyph& g : file.layout(text_characters(p, text, text_at), offset)) {
    auto child = std::make_shared<ObjectNode>();
    child->loc = node.loc;
    child->keyword = node.keyword;
    child->geom = Glyph{g.shape, depth};
    child->transform = translation(Vec3(g.origin, 0.0));
    glyphs->children.push_back(std::move(child));
  }
  node.children.push_back(std::move(glyphs));
  return Csg{};
}

// ---- blob ----

// One modifier of a blob component, if one is next: a transform (as POV-Ray applies it to the
// component and to the texture written before it) or a texture item (POV-Ray blends the
// components' textures by their share of the field at each hit: geometry/texture_weights.h).
bool parse_component_modifier(Parser& p, BlobComponent& c, std::shared_ptr<const TextureValue>& texture) {
  const PToken k = p.peek();
  const std::string_view w = k.tok.text;
  Transform t;
  if (p.parse_transform_item(&t)) {
    // A sphere stays one under moves, turns and uniform scales (its centre and radius change).
    const bool uniform = t.m[0][0] == t.m[1][1] && t.m[1][1] == t.m[2][2];
    transform_component(c, t, w == "translate" || w == "rotate" || (w == "scale" && uniform));
    texture = transform_texture(texture, t);
    return true;
  }
  if (k.tok.kind == TokenKind::keyword && (w == "texture" || w == "pigment" || w == "normal" || w == "finish")) {
    p.next();
    return p.parse_part_surface_item(k, texture);
  }
  return false;
}

// The rest of a sphere or cylinder component after its radius: "," [ "strength" ] float, the
// modifiers and the closing brace; returns the component's texture (null: the blob's).
std::shared_ptr<const TextureValue> parse_component_end(Parser& p, const PToken& keyword, BlobComponent& c) {
  optional_comma(p);
  p.accept_keyword("strength");
  c.strength = p.parse_float();
  std::shared_ptr<const TextureValue> texture;
  while (parse_component_modifier(p, c, texture)) {
  }
  p.expect_symbol("}", "to close the blob component '" + std::string(keyword.tok.text) + "'");
  return texture;
}

// blob = "blob" "{" { "threshold" float | blob_component } ;
// blob_component = "sphere" "{" vector "," float "," [ "strength" ] float { component_mod } "}"
//                | "cylinder" "{" vector "," vector "," float "," [ "strength" ] float { component_mod } "}"
//                | "component" float "," float "," vector ;
// component_mod = transform_item | "texture" "{" ... "}" | "pigment" ... | "normal" ... | "finish" ... ;
std::optional<ShapeGeom> parse_blob(Parser& p, const PToken& keyword, ObjectNode& node) {
  Blob b;
  std::vector<std::shared_ptr<const TextureValue>> parts;  // per component
  for (;;) {
    const PToken k = p.next();
    BlobComponent c;
    std::shared_ptr<const TextureValue> texture;
    if (is_text(k, "threshold")) {
      b.threshold = p.parse_float();
      continue;
    }
    if (is_text(k, "component")) {  // the old syntax: strength, radius, centre
      c.strength = p.parse_float();
      optional_comma(p);
      c.radius = p.parse_float();
      optional_comma(p);
      c.center = p.parse_vector();
    } else if (is_text(k, "sphere")) {
      p.expect_open(k);
      c.center = p.parse_vector();
      optional_comma(p);
      c.radius = p.parse_float();
      texture = parse_component_end(p, k, c);
    } else if (is_text(k, "cylinder")) {
      p.expect_open(k);
      c.kind = BlobKind::cylinder;
      c.base = p.parse_vector();
      optional_comma(p);
      c.apex = p.parse_vector();
      optional_comma(p);
      c.radius = p.parse_float();
      if (glm::length(c.apex - c.base) < 1e-10) p.fail(k.tok, "degenerate cylindrical component in 'blob': its ends coincide");
      texture = parse_component_end(p, k, c);
    } else {
      p.unget(k);
      break;
    }
    b.components.push_back(c);
    parts.push_back(std::move(texture));
  }
  if (b.components.empty()) p.fail(keyword.tok, "'blob' needs at least one component");
  // Only a blob with some component texture is multi-textured (POV-Ray's MULTITEXTURE_FLAG).
  if (std::any_of(parts.begin(), parts.end(), [](const auto& t) { return t != nullptr; }))
    node.part_textures = std::move(parts);
  return b;
}

// ---- isosurface ----

// The float function of x, y, z after 'function' (an isosurface's or a parametric's part).
std::shared_ptr<const CompiledFunction> parse_point_function(Parser& p, const PToken& keyword, int params) {
  const Value v = p.parse_function(keyword);
  const FunctionDef& def = **std::get_if<std::shared_ptr<const FunctionDef>>(&v.data);
  if (!def.compiled) p.fail_unsupported(keyword.tok, Unsupported{"function", def.loc, def.not_computed + " function"});
  if (def.compiled->vector_body || def.compiled->param_count() != params)
    p.fail(keyword.tok, "expected a float function of " + std::string(params == 3 ? "x, y, z" : "u, v") + " here");
  return def.compiled;
}

// contained_by { box { A, B } | sphere { C, R } } of an isosurface or a parametric.
template <class Contained>
void parse_contained_by(Parser& p, const PToken& keyword, Contained& solid) {
  p.expect_open(keyword);
  const PToken shape = p.next();
  p.expect_open(shape);
  if (is_text(shape, "box")) {
    const Vec3 a = p.parse_vector();
    optional_comma(p);
    const Vec3 b = p.parse_vector();
    solid.sphere_container = false;
    solid.box_lo = glm::min(a, b);
    solid.box_hi = glm::max(a, b);
  } else if (is_text(shape, "sphere")) {
    solid.sphere_center = p.parse_vector();
    optional_comma(p);
    solid.sphere_radius = p.parse_float();
    solid.sphere_container = true;
  } else {
    p.fail(shape.tok, "expected 'box' or 'sphere' in 'contained_by', found " + p.describe(shape.tok));
  }
  p.expect_symbol("}", "to close the container's shape");
  p.expect_symbol("}", "to close 'contained_by'");
}

// isosurface = "isosurface" "{" "function" "{" body "}" { iso_item } ;
// iso_item = "contained_by" "{" ( "box" "{" vector "," vector "}" | "sphere" "{" vector "," float "}" ) "}"
//          | "threshold" float | "accuracy" float | "max_gradient" float | "evaluate" float "," float "," float
//          | "open" | "max_trace" float | "all_intersections" ;
std::optional<ShapeGeom> parse_isosurface(Parser& p, const PToken& keyword, ObjectNode&) {
  Isosurface iso;
  const PToken fn = p.next();
  if (!is_text(fn, "function")) p.fail(fn.tok, "expected 'function' to start the 'isosurface', found " + p.describe(fn.tok));
  iso.function = parse_point_function(p, fn, 3);
  for (;;) {
    const PToken k = p.next();
    if (is_text(k, "contained_by")) {
      parse_contained_by(p, k, iso);
    } else if (is_text(k, "threshold")) {
      iso.threshold = p.parse_float();
    } else if (is_text(k, "accuracy")) {
      iso.accuracy = p.parse_float();
      if (iso.accuracy <= 0.0) {
        p.warn(k.tok, "isosurface 'accuracy' is not positive; using 0.001 (the default), as POV-Ray does");
        iso.accuracy = 0.001;
      }
    } else if (is_text(k, "max_gradient")) {
      iso.max_gradient = p.parse_float();
      if (iso.max_gradient <= 0.0) {
        p.warn(k.tok, "isosurface 'max_gradient' is not positive; using 1.1 (the default), as POV-Ray does");
        iso.max_gradient = 1.1;
      }
    } else if (is_text(k, "evaluate")) {
      iso.evaluate = true;
      for (int i = 0; i < 3; i++) {
        if (i) optional_comma(p);
        iso.eval[i] = p.parse_float();
      }
    } else if (is_text(k, "open")) {
      iso.open = true;
    } else if (is_text(k, "max_trace")) {
      iso.max_trace = static_cast<int>(static_cast<short>(p.parse_float()));
      if (iso.max_trace > kIsosurfaceMaxTrace) {
        p.warn(k.tok, "isosurface 'max_trace' exceeds the maximum of 10; using 10, as POV-Ray does");
        iso.max_trace = kIsosurfaceMaxTrace;
      }
      if (iso.max_trace < 1) {
        p.warn(k.tok, "isosurface 'max_trace' is not positive; using 1 (the default), as POV-Ray does");
        iso.max_trace = 1;
      }
    } else if (is_text(k, "all_intersections")) {
      iso.max_trace = kIsosurfaceMaxTrace;
    } else {
      p.unget(k);
      break;
    }
  }
  (void)keyword;
  return iso;
}

// ---- parametric ----

// One of a parametric's three functions: `function { ... }` of u and v (u is x, v is y; a
// function declared with two parameters takes u, v).
std::shared_ptr<const CompiledFunction> parse_uv_function(Parser& p) {
  const PToken fn = p.next();
  if (!is_text(fn, "function")) p.fail(fn.tok, "expected 'function' in 'parametric', found " + p.describe(fn.tok));
  const Value v = p.parse_function(fn);
  const FunctionDef& def = **std::get_if<std::shared_ptr<const FunctionDef>>(&v.data);
  if (!def.compiled) p.fail_unsupported(fn.tok, Unsupported{"function", def.loc, def.not_computed + " function"});
  const int n = def.compiled->param_count();
  if (def.compiled->vector_body || n < 2 || n > 3) p.fail(fn.tok, "expected a float function of u, v here");
  return def.compiled;
}

// The x, y or z after `precompute D`, each optional, in that order.
bool take_precompute_axis(Parser& p, std::string_view axis) {
  optional_comma(p);
  const PToken t = p.next();
  if (is_text(t, axis)) return true;
  p.unget(t);
  return false;
}

// parametric = "parametric" "{" uv_function [","] uv_function [","] uv_function vector2 [","] vector2
//              { par_item } ;
// par_item = "contained_by" "{" ( "box" "{" vector "," vector "}" | "sphere" "{" vector "," float "}" ) "}"
//          | "accuracy" float | "max_gradient" float | "precompute" float [","] ["x"] [","] ["y"] [","] ["z"] ;
std::optional<ShapeGeom> parse_parametric(Parser& p, const PToken&, ObjectNode&) {
  Parametric par;
  for (int a = 0; a < 3; a++) {
    if (a) optional_comma(p);
    par.functions[a] = parse_uv_function(p);
  }
  const VecValue lo = p.parse_vector_n(2);
  optional_comma(p);
  const VecValue hi = p.parse_vector_n(2);
  par.u_lo = std::min(lo.c[0], hi.c[0]);
  par.u_hi = std::max(lo.c[0], hi.c[0]);
  par.v_lo = std::min(lo.c[1], hi.c[1]);
  par.v_hi = std::max(lo.c[1], hi.c[1]);
  for (;;) {
    const PToken k = p.next();
    if (is_text(k, "contained_by")) {
      parse_contained_by(p, k, par);
    } else if (is_text(k, "accuracy")) {
      par.accuracy = p.parse_float();
    } else if (is_text(k, "max_gradient")) {
      par.max_gradient = p.parse_float();
    } else if (is_text(k, "precompute")) {
      const double depth = p.parse_float();
      if (!(depth >= 1 && depth < 21)) p.fail(k.tok, "parametric 'precompute' depth must be 1 to 20 (POV-Ray's limit)");
      par.precompute_depth = static_cast<int>(depth);
      par.precompute[0] = take_precompute_axis(p, "x");
      par.precompute[1] = take_precompute_axis(p, "y");
      par.precompute[2] = take_precompute_axis(p, "z");
    } else {
      p.unget(k);
      break;
    }
  }
  return par;
}

// ---- julia_fractal ----

// The function keywords of julia_fractal (pwr takes its exponent after it).
struct FractalFunctionName {
  std::string_view keyword;
  FractalFunction function;
};
constexpr FractalFunctionName kFractalFunctions[] = {
    {"sqr", FractalFunction::sqr},     {"cube", FractalFunction::cube},   {"reciprocal", FractalFunction::reciprocal},
    {"exp", FractalFunction::exp},     {"ln", FractalFunction::ln},       {"sin", FractalFunction::sin},
    {"asin", FractalFunction::asin},   {"cos", FractalFunction::cos},     {"acos", FractalFunction::acos},
    {"tan", FractalFunction::tan},     {"atan", FractalFunction::atan},   {"sinh", FractalFunction::sinh},
    {"asinh", FractalFunction::asinh}, {"cosh", FractalFunction::cosh},   {"acosh", FractalFunction::acosh},
    {"tanh", FractalFunction::tanh},   {"atanh", FractalFunction::atanh}, {"pwr", FractalFunction::pwr},
};
static_assert(std::size(kFractalFunctions) == size_t(FractalFunction::count), "a fractal function without a keyword");

// A 4-D vector.
Vec4 parse_vector4(Parser& p) {
  const VecValue v = p.parse_vector_n(4);
  return {v.c[0], v.c[1], v.c[2], v.c[3]};
}

// julia_fractal = "julia_fractal" "{" vector4 { "quaternion" | "hypercomplex" | function
//                 | "max_iteration" float | "precision" float | "slice" vector4 "," float } ;
// function = "sqr" | "cube" | "reciprocal" | "exp" | ... | "pwr" "(" float "," float ")" ;
std::optional<ShapeGeom> parse_julia_fractal(Parser& p, const PToken& keyword, ObjectNode&) {
  JuliaFractal f;
  f.julia = parse_vector4(p);
  PToken function_at = keyword;
  for (;;) {
    const PToken k = p.next();
    const std::string_view w = k.tok.text;
    const auto named = std::find_if(std::begin(kFractalFunctions), std::end(kFractalFunctions),
                                    [&](const FractalFunctionName& n) { return k.tok.kind == TokenKind::keyword && w == n.keyword; });
    if (named != std::end(kFractalFunctions)) {
      f.function = named->function;
      function_at = k;
      if (f.function == FractalFunction::pwr) {
        p.expect_symbol("(", "after 'pwr'");
        f.exponent.x = p.parse_float();
        p.expect_symbol(",", "between the two parts of the exponent of 'pwr'");
        f.exponent.y = p.parse_float();
        p.expect_symbol(")", "to close 'pwr('");
      }
    } else if (w == "quaternion" || w == "hypercomplex") {
      f.algebra = w == "quaternion" ? FractalAlgebra::quaternion : FractalAlgebra::hypercomplex;
    } else if (w == "max_iteration") {
      f.max_iteration = std::max(1, int(std::floor(p.parse_float())));
    } else if (w == "precision") {
      f.precision = 1.0 / std::max(1.0, p.parse_float());
    } else if (w == "slice") {
      const Vec4 n = parse_vector4(p);
      optional_comma(p);
      f.slice_distance = p.parse_float();
      if (glm::dot(n, n) < 1e-10) p.fail(k.tok, "the slice vector of 'julia_fractal' is zero");
      if (std::abs(n.w) < 1e-10) p.fail(k.tok, "the fourth component of the slice vector of 'julia_fractal' is zero");
      f.slice = n / glm::length(n);
    } else {
      p.unget(k);
      break;
    }
  }
  if (f.algebra == FractalAlgebra::quaternion && f.function != FractalFunction::sqr && f.function != FractalFunction::cube)
    p.fail(function_at.tok, "a quaternion 'julia_fractal' takes only 'sqr' and 'cube', found '" +
                                std::string(function_at.tok.text) + "' (the other functions need 'hypercomplex')");
  return f;
}

// ---- bicubic_patch ----

// bicubic_patch = "bicubic_patch" "{" { "type" float | "flatness" float | "u_steps" float | "v_steps" float
//                 | "accuracy" float | "uv_vectors" uv "," uv "," uv "," uv } vector { [","] vector } ;
//                 (16 control points, row by row; an old form puts type, [flatness], u_steps and
//                 v_steps first as bare numbers)
std::optional<ShapeGeom> parse_bicubic_patch(Parser& p, const PToken& keyword, ObjectNode&) {
  BicubicPatch b;
  b.type = -1;  // POV-Ray's default: none, which it refuses
  for (bool more = true; more;) {
    const PToken k = p.next();
    const std::string_view w = k.tok.text;
    if (k.tok.kind == TokenKind::number) {
      p.warn(k.tok, "should use keywords for the parameters of 'bicubic_patch'");
      p.unget(k);
      b.type = int(parse_number_before_vector(p));
      optional_comma(p);
      b.flatness = 0.1;
      if (b.type == 2 || b.type == 3) b.flatness = parse_number_before_vector(p), optional_comma(p);
      b.u_steps = int(parse_number_before_vector(p));
      optional_comma(p);
      b.v_steps = int(parse_number_before_vector(p));
      more = false;
    } else if (w == "type") {
      b.type = int(parse_number_before_vector(p));
    } else if (w == "flatness") {
      b.flatness = parse_number_before_vector(p);
    } else if (w == "u_steps") {
      b.u_steps = int(parse_number_before_vector(p));
    } else if (w == "v_steps") {
      b.v_steps = int(parse_number_before_vector(p));
    } else if (w == "accuracy") {
      parse_number_before_vector(p);  // POV-Ray 3.7 reads it and does not use it
    } else if (w == "uv_vectors") {
      for (int i = 0; i < 4; i++) {
        if (i > 0) optional_comma(p);
        const VecValue uv = p.parse_vector_n(2);
        b.uv_corners[i] = Vec2(uv.c[0], uv.c[1]);
      }
      more = false;
    } else {
      p.unget(k);
      more = false;
    }
  }
  if (b.type > 1) {
    p.warn(keyword.tok, "patch type " + std::to_string(b.type) + " is no longer supported; using type 1");
    b.type = 1;
  }
  if (b.type < 0) p.fail(keyword.tok, "'bicubic_patch' needs 'type 0' or 'type 1'");
  for (int i = 0; i < 16; i++) {
    optional_comma(p);
    b.points[i / 4][i % 4] = p.parse_vector();
  }
  return b;
}

// ---- height_field ----

// POV-Ray's image_height_at: a pixel's height 0..65535. Palette images give index × 256, grey
// images their value, 16-bit colour images their brightness, 8-bit colour images red as the high
// byte and green as the low byte.
uint16_t image_height(const DecodedImage& img, int x, int y) {
  const size_t at = size_t(y) * img.width + x;
  if (img.indexed) return uint16_t(img.indices[at] * 256);
  const float* px = &img.rgba[4 * at];
  if (img.grayscale) return uint16_t(px[0] * 65535.0f);
  if (img.max_value > 255) return uint16_t((0.297 * px[0] + 0.589 * px[1] + 0.114 * px[2]) * 65535.0f);
  return uint16_t((px[0] * 256.0 + px[1]) * 255.0);
}

// function_image = float [","] float "{" body "}" ;  after "function": POV-Ray's image of a function,
// sampled at x = i / (W - 1), y = j / (H - 1), z = 0 into 16-bit pixels (a float function gives a
// grey image, a pigment function a colour one), then read as an image file's heights.
void height_field_function(Parser& p, HeightField& h, ObjectNode& node) {
  const PToken at = p.peek();
  const int w = int(p.parse_float() + 0.5);
  optional_comma(p);
  const int d = int(p.parse_float() + 0.5);
  const PToken open = p.peek();
  const Value v = p.parse_function(open);
  const FunctionDef& def = **std::get_if<std::shared_ptr<const FunctionDef>>(&v.data);
  if (!def.compiled) {
    node.unsupported = Unsupported{"function", def.loc, def.not_computed + " function in a height_field"};
    return;
  }
  if (w < 2 || d < 2 || double(w) * d > double(kMaxScenePixels))
    p.fail(at.tok, "a height_field function image needs 2x2 to 2^26 pixels, not " + std::to_string(w) + "x" + std::to_string(d));
  const CompiledFunction& f = *def.compiled;
  if (!f.vector_body && f.param_count() != 3) p.fail(open.tok, "a height_field function needs a function of x, y, z");
  if (f.vector_body && !f.vector_is_colour) p.fail(open.tok, "a height_field function needs a float or pigment function");
  DecodedImage img;
  img.width = w;
  img.height = d;
  img.grayscale = !f.vector_body;
  img.max_value = 65535;
  img.rgba.resize(size_t(w) * d * 4);
  // POV-Ray stores v as unsigned short(float(v) * 65535) with no clipping: on x86 the conversion
  // goes through a 32-bit integer (INT_MIN when out of range) and keeps its low 16 bits, so values
  // outside [0, 1] wrap around (measured: 1.1 is low, -0.2 high, as in povray's renders).
  auto encode = [](double x) {
    const float f = float(x) * 65535.0f;
    const int32_t i = (f >= -2147483648.0f && f < 2147483648.0f) ? int32_t(f) : INT32_MIN;
    return float(uint16_t(uint32_t(i))) / 65535.0f;
  };
  for (int j = 0; j < d; j++)
    for (int i = 0; i < w; i++) {
      const double x = double(i) / (w - 1), y = double(j) / (d - 1);
      float* px = &img.rgba[(size_t(j) * w + i) * 4];
      if (f.vector_body) {
        double c[5] = {0, 0, 0, 0, 0};
        f.vector_body->evaluate(x, y, 0.0, c);
        for (int k = 0; k < 3; k++) px[k] = encode(c[k]);
      } else {
        px[0] = px[1] = px[2] = encode(evaluate_at(f, x, y, 0.0));
      }
    }
  h.width = w;
  h.depth = d;
  auto heights = std::make_shared<std::vector<uint16_t>>(size_t(w) * d);
  // Row j of the function image is read as an image file's row j (the first is the far edge).
  for (int z = 0; z < d; z++)
    for (int x = 0; x < w; x++) (*heights)[size_t(z) * w + x] = image_height(img, x, d - z - 1);
  h.heights = heights;
}

// height_field = "height_field" "{" ( image_spec | "function" float "," float "{" body "}" )
//                { "water_level" float | "smooth" | "hierarchy" [ bool ] } ;
std::optional<ShapeGeom> parse_height_field(Parser& p, const PToken& keyword, ObjectNode& node) {
  HeightField h;
  if (is_text(p.peek(), "function")) {
    p.next();
    height_field_function(p, h, node);  // sets node.unsupported when the function is not computed
  } else {
    const PToken at = p.peek();
    const std::shared_ptr<const DecodedImage> img = parse_image_spec(p, keyword, false);
    if (img->width < 2 || img->height < 2)
      p.fail(at.tok, "a height_field image needs at least 2x2 pixels, not " + std::to_string(img->width) + "x" +
                         std::to_string(img->height));
    h.width = img->width;
    h.depth = img->height;
    auto heights = std::make_shared<std::vector<uint16_t>>(size_t(h.width) * h.depth);
    for (int z = 0; z < h.depth; z++)
      for (int x = 0; x < h.width; x++) (*heights)[size_t(z) * h.width + x] = image_height(*img, x, h.depth - z - 1);
    h.heights = heights;
  }
  for (;;) {
    const PToken& k = p.peek();
    if (is_text(k, "water_level")) {
      p.next();
      h.water_level = p.parse_float();
    } else if (is_text(k, "smooth")) {
      p.next();
      h.smooth = true;
    } else {
      break;
    }
  }
  if (node.unsupported) return std::nullopt;
  return h;
}

// The index of a description type in ShapeGeom.
template <class T, size_t I = 0>
constexpr size_t geom_index() {
  if constexpr (std::is_same_v<std::variant_alternative_t<I, ShapeGeom>, T>) return I;
  else return geom_index<T, I + 1>();
}

// One row per solid keyword: the parameters' parser and the description it makes.
struct SolidRow {
  SolidSyntax syntax;
  size_t makes;  // the ShapeGeom alternative (for the coverage check below)
};

constexpr size_t kNotRendered = std::variant_size_v<ShapeGeom>;

constexpr SolidRow kSolids[] = {
    {{"sphere", parse_sphere}, geom_index<Sphere>()},
    {{"box", parse_box}, geom_index<Box>()},
    {{"plane", parse_plane}, geom_index<Plane>()},
    {{"cylinder", parse_cylinder}, geom_index<Cylinder>()},
    {{"cone", parse_cone}, geom_index<Cone>()},
    {{"disc", parse_disc}, geom_index<Disc>()},
    {{"torus", parse_torus}, geom_index<Torus>()},
    {{"quadric", parse_quadric}, geom_index<Quadric>()},
    {{"poly", parse_poly}, geom_index<Polynomial>()},
    {{"cubic", parse_poly}, geom_index<Polynomial>()},
    {{"quartic", parse_poly}, geom_index<Polynomial>()},
    {{"polynomial", parse_polynomial}, geom_index<Polynomial>()},
    {{"triangle", parse_triangle}, geom_index<Triangle>()},
    {{"smooth_triangle", parse_smooth_triangle}, geom_index<SmoothTriangle>()},
    {{"polygon", parse_polygon}, geom_index<Polygon>()},
    {{"mesh", parse_mesh_object}, geom_index<Mesh>()},
    {{"mesh2", parse_mesh2_object}, geom_index<Mesh>()},
    {{"prism", parse_prism}, geom_index<Prism>()},
    {{"text", parse_text}, geom_index<Glyph>()},  // a union of glyphs
    {{"lathe", parse_lathe}, geom_index<Lathe>()},
    {{"sor", parse_sor}, geom_index<Sor>()},
    {{"ovus", parse_ovus}, geom_index<Ovus>()},
    {{"superellipsoid", parse_superellipsoid}, geom_index<Superellipsoid>()},
    {{"sphere_sweep", parse_sphere_sweep}, geom_index<SphereSweep>()},
    {{"blob", parse_blob}, geom_index<Blob>()},
    {{"julia_fractal", parse_julia_fractal}, geom_index<JuliaFractal>()},
    {{"bicubic_patch", parse_bicubic_patch}, geom_index<BicubicPatch>()},
    {{"height_field", parse_height_field}, geom_index<HeightField>()},
    {{"isosurface", parse_isosurface}, geom_index<Isosurface>()},
    {{"parametric", parse_parametric}, geom_index<Parametric>()},
};

// Every solid of ShapeGeom (all alternatives but Csg) has a row that makes it.
constexpr bool every_solid_has_syntax() {
  for (size_t alt = 0; alt < std::variant_size_v<ShapeGeom>; alt++) {
    if (alt == geom_index<Csg>()) continue;
    bool found = false;
    for (const SolidRow& row : kSolids) found = found || row.makes == alt;
    if (!found) return false;
  }
  return true;
}
static_assert(every_solid_has_syntax(), "a solid of SolidList has no parser row in kSolids");

// ---- items only some solids take after their parameters ----

bool take_item(Parser&, const PToken& item, Cylinder& c) {
  if (!is_text(item, "open")) return false;
  c.open = true;
  return true;
}
bool take_item(Parser&, const PToken& item, Cone& c) {
  if (!is_text(item, "open")) return false;
  c.open = true;
  return true;
}
// Roots are always isolated robustly (POV-Ray's Sturm sequences ask for the same), so `sturm`
// changes nothing.
bool take_item(Parser&, const PToken& item, Polynomial&) { return is_text(item, "sturm"); }
bool take_item(Parser&, const PToken& item, Torus&) { return is_text(item, "sturm"); }
bool take_item(Parser& p, const PToken& item, Prism&) {
  if (!is_text(item, "sturm")) return false;
  p.parse_bool_optional();
  return true;
}
bool take_item(Parser&, const PToken& item, Lathe&) { return is_text(item, "sturm"); }
bool take_item(Parser&, const PToken& item, Ovus&) { return is_text(item, "sturm"); }
bool take_item(Parser&, const PToken& item, Sor& s) {
  if (is_text(item, "open")) s.open = true;
  return is_text(item, "open") || is_text(item, "sturm");
}
bool take_item(Parser& p, const PToken& item, Blob& b) {
  if (is_text(item, "hierarchy")) {
    b.hierarchy = p.parse_bool_optional();
    return true;
  }
  return is_text(item, "sturm");
}
bool take_item(Parser& p, const PToken& item, HeightField& h) {
  // POV-Ray takes smooth and water_level among the object modifiers too.
  if (is_text(item, "hierarchy")) {
    h.hierarchy = p.parse_bool_optional();
    return true;
  }
  if (is_text(item, "smooth")) {
    h.smooth = true;
    return true;
  }
  if (is_text(item, "water_level")) {
    h.water_level = p.parse_float();
    return true;
  }
  return false;
}
// The other solids take no items of their own.
template <class Geom>
bool take_item(Parser&, const PToken&, Geom&) {
  return false;
}

}  // namespace

const SolidSyntax* find_solid_syntax(std::string_view keyword) {
  for (const SolidRow& row : kSolids)
    if (row.syntax.keyword == keyword) return &row.syntax;
  return nullptr;
}

std::vector<std::string_view> solid_keywords() {
  std::vector<std::string_view> out;
  for (const SolidRow& row : kSolids) out.push_back(row.syntax.keyword);
  return out;
}

FontFile& Parser::font_file(const std::string& name, const Token& at) {
  // POV-Ray tries the name with ".ttf" and ".TTF" appended, after the name itself when it ends in
  // one of them, before it otherwise; each in the scene folder, the library paths, its includes.
  const bool has_ext = name.size() > 4 && (name.ends_with(".ttf") || name.ends_with(".TTF"));
  std::vector<std::string> names = {name + ".ttf", name + ".TTF"};
  names.insert(has_ext ? names.begin() : names.end(), name);
  std::vector<std::string> dirs = {main_dir_.empty() ? "." : main_dir_};
  dirs.insert(dirs.end(), options_.library_paths.begin(), options_.library_paths.end());
  dirs.push_back("/usr/share/povray-3.7/include");
  std::string found = name;
  for (size_t i = 0; i < names.size() && found == name; i++)
    for (const std::string& d : dirs) {
      std::error_code ec;
      const std::filesystem::path candidate =
          std::filesystem::path(names[i]).is_absolute() ? std::filesystem::path(names[i]) : std::filesystem::path(d) / names[i];
      // Only places the scene may read are looked at (what exists elsewhere is not its business).
      if (path_allowed(candidate.string()) && std::filesystem::is_regular_file(candidate, ec)) {
        found = names[i];
        break;
      }
    }
  const std::string path = resolve_include(found, at, "font file");
  for (const auto& [opened, file] : fonts_)
    if (opened == path) return *file;
  std::string why;
  std::unique_ptr<FontFile> file = FontFile::open(path, charset_ == 1 ? FontCharset::utf8 : FontCharset::ascii, why);
  if (!file) fail(at, "cannot use font file '" + name + "': " + why);
  fonts_.emplace_back(path, std::shared_ptr<FontFile>(std::move(file)));
  return *fonts_.back().second;
}

bool take_solid_item(Parser& p, const PToken& item, ShapeGeom& geom) {
  return std::visit([&](auto& g) { return take_item(p, item, g); }, geom);
}

}  // namespace solidray
