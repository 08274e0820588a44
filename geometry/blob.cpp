// Blobs: fields of sphere and cylinder components summed, the solid where the sum exceeds the
// threshold (POV-Ray's blob). Along a ray each component's field is a quartic within the interval
// where the ray is inside the component's support, and zero elsewhere; the sum is continuous, so
// the crossings are the sign changes of (sum - threshold) over the pieces between consecutive
// interval ends, found by the polynomial solver (geometry/polynomial.h).
#include "geometry/polynomial.h"
#include "geometry/primitives.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// POV-Ray's blob tolerances (blob.cpp): hits closer to the ray origin than DEPTH_TOLERANCE are
// ignored, and the inside test accepts a field just below the threshold.
constexpr double kBlobDepthTolerance = 1e-2;
constexpr double kBlobInsideTolerance = 1e-6;
// POV-Ray's EPSILON, which pads the bounding spheres of transformed components.
constexpr double kPovEpsilon = 1e-10;
// Below this many pieces a ray tests them all; above, it walks the hierarchy over their boxes.
constexpr size_t kBlobBvhMinPieces = 8;
// One piece met by a ray, kept in CrossingList::values: its interval along the line (s_enter,
// s_exit), the five coefficients of its field there (in s) and its index.
constexpr int kPieceValues = 8;

// r² of a piece along the line of local points a + s b: alpha + beta s + gamma s².
struct LineSquare {
  double alpha = 0.0, beta = 0.0, gamma = 0.0;
};

// The interval of s where a x² + b x + c < 0 with a > 0, if any.
bool below_zero(double a, double b, double c, double& lo, double& hi) {
  if (!(a > 0.0)) {
    if (c < 0.0 && b == 0.0) {
      lo = -kInfinity, hi = kInfinity;
      return true;
    }
    return false;
  }
  double r[2];
  if (b * b - 4.0 * a * c <= 0.0 || solve_quadratic(a, b, c, r) < 2) return false;
  lo = r[0], hi = r[1];
  return lo < hi;
}

// Clips [lo, hi] to the half-line where z0 + s dz <= bound (below) or >= bound (above).
bool clip_half(double z0, double dz, double bound, bool below, double& lo, double& hi) {
  if (dz == 0.0) return below ? z0 <= bound : z0 >= bound;
  const double s = (bound - z0) / dz;
  if ((dz > 0.0) == below) hi = std::min(hi, s);
  else lo = std::max(lo, s);
  return lo < hi;
}

// The interval of the line a + s b (piece space) inside the piece's support, and r² there.
bool piece_interval(const BlobPiece& pc, const Vec3& a, const Vec3& b, double& lo, double& hi, LineSquare& q) {
  if (pc.kind == BlobPieceKind::body) {
    q = {a.x * a.x + a.y * a.y, 2.0 * (a.x * b.x + a.y * b.y), b.x * b.x + b.y * b.y};
    if (!below_zero(q.gamma, q.beta, q.alpha - pc.radius2, lo, hi)) return false;
    return clip_half(a.z, b.z, 0.0, false, lo, hi) && clip_half(a.z, b.z, pc.length, true, lo, hi);
  }
  const Vec3 v = a - pc.centre;
  q = {glm::dot(v, v), 2.0 * glm::dot(v, b), glm::dot(b, b)};
  if (!below_zero(q.gamma, q.beta, q.alpha - pc.radius2, lo, hi)) return false;
  if (pc.kind == BlobPieceKind::base_cap) return clip_half(a.z, b.z, 0.0, true, lo, hi);
  if (pc.kind == BlobPieceKind::apex_cap) return clip_half(a.z, b.z, pc.length, false, lo, hi);
  return true;
}

// The piece's field S (1 - r²/R²)² along the line as coefficients of s^0 .. s^4, from
// u = r²/R² = a + b s + g s² (this form stays accurate near the support's edge, where u ~ 1).
void piece_polynomial(const BlobPiece& pc, const LineSquare& q, double* k) {
  const double strength = pc.c[2];
  const double a = q.alpha / pc.radius2, b = q.beta / pc.radius2, g = q.gamma / pc.radius2;
  const double m = 1.0 - a;
  k[0] = strength * m * m;
  k[1] = -2.0 * strength * m * b;
  k[2] = strength * (b * b - 2.0 * m * g);
  k[3] = 2.0 * strength * b * g;
  k[4] = strength * g * g;
}

// The piece's field at a blob-space point, its gradient added to *gradient when given.
double piece_field(const BlobPiece& pc, const Vec3& p, Vec3* gradient) {
  Vec3 v = pc.linear * p + pc.offset - pc.centre;
  switch (pc.kind) {
    case BlobPieceKind::sphere: break;
    case BlobPieceKind::body:
      if (v.z < 0.0 || v.z > pc.length) return 0.0;
      v.z = 0.0;
      break;
    case BlobPieceKind::base_cap:
      if (v.z >= 0.0) return 0.0;
      break;
    case BlobPieceKind::apex_cap:
      if (v.z <= 0.0) return 0.0;
      break;
  }
  const double r2 = glm::dot(v, v);
  if (r2 >= pc.radius2) return 0.0;
  // c0 r⁴ + c1 r² + c2, whose gradient is (2 c0 r² + c1) ∇r² with ∇r² = 2 linearᵀ v.
  if (gradient) *gradient += (2.0 * pc.c[0] * r2 + pc.c[1]) * 2.0 * (glm::transpose(pc.linear) * v);
  return r2 * (r2 * pc.c[0] + pc.c[1]) + pc.c[2];
}

// p(x + u) as a polynomial in u (repeated synthetic division).
Poly shifted(const double* k, double x) {
  Poly p;
  p.degree = 4;
  for (int i = 0; i <= 4; i++) p.c[i] = k[i];
  for (int i = 0; i < 4; i++)
    for (int j = 3; j >= i; j--) p.c[j] += x * p.c[j + 1];
  while (p.degree > 0 && p.c[p.degree] == 0.0) p.degree--;
  return p;
}

// POV-Ray's frame of a cylinder component (Compute_Coordinate_Transform): the rotation taking z
// to the unit axis about (-a.y, a.x, 0) by acos(a.z), or about x when the axis is along z.
glm::dmat3 cylinder_frame(const Vec3& a) {
  Vec3 k;
  double c;
  if (std::abs(a.z) > 1.0 - kPovEpsilon) {
    k = Vec3(1.0, 0.0, 0.0);
    c = a.z < 0.0 ? -1.0 : 1.0;
  } else {
    k = glm::normalize(Vec3(-a.y, a.x, 0.0));
    c = a.z;
  }
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  // Rodrigues: R = c I + s [k]x + (1 - c) k kᵀ (glm is column-major: m[column][row]).
  glm::dmat3 r(c);
  const glm::dmat3 cross(0.0, k.z, -k.y, -k.z, 0.0, k.x, k.y, -k.x, 0.0);
  r += s * cross + (1.0 - c) * glm::outerProduct(k, k);
  return r;
}

// The box of a sphere of radius r around piece-space point c, in blob space.
Aabb piece_sphere_box(const BlobPiece& pc, const Vec3& c, double r) {
  const glm::dmat3 a = glm::inverse(pc.linear);  // piece space to blob space
  const Vec3 centre = a * (c - pc.offset);
  Vec3 e;
  for (int i = 0; i < 3; i++) e[i] = r * std::sqrt(a[0][i] * a[0][i] + a[1][i] * a[1][i] + a[2][i] * a[2][i]);
  return {centre - e, centre + e};
}

// The box of a POV-Ray bounding sphere: centre c and radius r in a component's space, through its
// linear part `a` as POV-Ray does it (the widest extent of the cube [0, r]³, plus EPSILON).
Aabb pov_sphere_box(const Vec3& c, double r, const glm::dmat3* a) {
  if (a) {
    double widest = 0.0;
    for (int i = 0; i < 3; i++) widest = std::max(widest, std::abs((*a)[0][i]) + std::abs((*a)[1][i]) + std::abs((*a)[2][i]));
    r = std::sqrt(r * widest * r * widest + kPovEpsilon);
  }
  return {c - Vec3(r), c + Vec3(r)};
}

// Adds a component's pieces and its share of POV-Ray's box.
void add_component(const BlobComponent& comp, int index, PreparedBlob& out) {
  const double r2 = comp.radius * comp.radius;
  const double s = comp.strength;
  BlobPiece pc;
  pc.component = index;
  pc.radius2 = r2;
  pc.c[0] = s / (r2 * r2);
  pc.c[1] = -2.0 * s / r2;
  pc.c[2] = s;
  const glm::dmat3 inv(comp.transform.inv);
  const Vec3 inv_t(comp.transform.inv[3]);
  const glm::dmat3 lin(comp.transform.m);
  if (comp.kind == BlobKind::sphere) {
    pc.linear = comp.has_transform ? inv : glm::dmat3(1.0);
    pc.offset = (comp.has_transform ? inv_t : Vec3(0.0)) - comp.center;
    pc.box = piece_sphere_box(pc, Vec3(0.0), comp.radius);
    if (r2 > 0.0) out.pieces.push_back(pc);
    if (s > 0.0) {
      const Vec3 c = comp.has_transform ? apply_point(comp.transform.m, comp.center) : comp.center;
      out.pov_box = merge(out.pov_box, pov_sphere_box(c, comp.radius, comp.has_transform ? &lin : nullptr));
    }
    return;
  }
  const Vec3 axis = comp.apex - comp.base;
  const double len = glm::length(axis);
  const glm::dmat3 frame = cylinder_frame(axis / len);
  // Piece space: the frame's inverse after the component's own inverse, base at the origin.
  pc.linear = glm::transpose(frame) * inv;
  pc.offset = glm::transpose(frame) * (inv_t - comp.base);
  pc.length = len;
  BlobPiece base = pc, apex = pc, body = pc;
  base.kind = BlobPieceKind::base_cap;
  apex.kind = BlobPieceKind::apex_cap;
  apex.centre = Vec3(0.0, 0.0, len);
  body.kind = BlobPieceKind::body;
  base.box = piece_sphere_box(base, base.centre, comp.radius);
  apex.box = piece_sphere_box(apex, apex.centre, comp.radius);
  body.box = merge(base.box, apex.box);  // the body lies in the hull of the two end spheres
  if (r2 > 0.0) out.pieces.insert(out.pieces.end(), {body, base, apex});
  if (s > 0.0) {
    // POV-Ray bounds the body by the sphere around its middle through the base and apex rims.
    const glm::dmat3 whole = lin * frame;
    auto at = [&](double z) { return apply_point(comp.transform.m, comp.base + frame * Vec3(0.0, 0.0, z)); };
    out.pov_box = merge(out.pov_box, pov_sphere_box(at(0.5 * len), std::sqrt(r2 + 0.25 * len * len), &whole));
    out.pov_box = merge(out.pov_box, pov_sphere_box(at(0.0), comp.radius, &whole));
    out.pov_box = merge(out.pov_box, pov_sphere_box(at(len), comp.radius, &whole));
  }
}

// The crossings of the sweep, from the pieces the line meets in the window. With `first_only`
// it stops at the first crossing and returns it.
std::optional<Crossing> sweep(const Ray& ray, const PreparedBlob& blob, double t_lo, double t_hi, bool first_only,
                              CrossingList& out) {
  out.items.clear();
  out.values.clear();
  out.order.clear();
  const double threshold = blob.threshold;
  out.starts_inside = threshold < 0.0;  // no piece: a field of 0
  t_lo = std::max(t_lo, kBlobDepthTolerance);
  const auto line = centred_line(ray, blob.centre);
  if (!line || !(t_lo < t_hi)) return std::nullopt;
  // Plain names, not a structured binding: clang 14 (the fuzz build) cannot capture those.
  const double speed = line->speed, s0 = line->s0;
  const Vec3 o = line->o, d = line->d;
  const double s_lo = t_lo * speed - s0, s_hi = t_hi * speed - s0;
  const Vec3 origin = blob.centre + o;
  auto gather = [&](int i) {
    const BlobPiece& pc = blob.pieces[i];
    const Vec3 a = pc.linear * origin + pc.offset, b = pc.linear * d;
    double lo, hi;
    LineSquare q;
    if (!piece_interval(pc, a, b, lo, hi, q)) return;
    lo = std::max(lo, s_lo), hi = std::min(hi, s_hi);
    if (!(lo < hi)) return;
    const size_t at = out.values.size();
    out.values.resize(at + kPieceValues);
    out.values[at] = lo;
    out.values[at + 1] = hi;
    piece_polynomial(pc, q, &out.values[at + 2]);
    out.values[at + 7] = i;
  };
  if (blob.use_bvh) {
    double far = t_hi;
    traverse_bvh(blob.bvh, make_bvh_ray(ray), t_lo, far, [&](int i, double&) {
      gather(i);
      return false;
    });
  } else {
    for (int i = 0; i < int(blob.pieces.size()); i++) gather(i);
  }
  const int n = int(out.values.size()) / kPieceValues;
  for (int e = 0; e < 2 * n; e++) out.order.push_back(e);  // event e: piece e / 2, its exit if odd
  auto position = [&](int e) { return out.values[(e / 2) * kPieceValues + (e % 2)]; };
  std::sort(out.order.begin(), out.order.end(), [&](int a, int b) { return position(a) < position(b); });

  std::optional<Crossing> first;
  auto emit = [&](double s) {
    Crossing c;
    c.t = std::max((s + s0) / speed, std::nextafter(t_lo, kInfinity));
    const Vec3 p = ray_at(ray, c.t);
    Vec3 gradient(0.0);
    for (int i = 0; i < n; i++) piece_field(blob.pieces[int(out.values[i * kPieceValues + 7])], p, &gradient);
    c.normal = -gradient;  // the field falls outwards
    if (first_only) first = c;
    else out.items.push_back(c);
  };
  double sum[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  int active = 0;
  bool state = out.starts_inside;
  for (size_t e = 0; e < out.order.size() && !first;) {
    const double x = position(out.order[e]);
    for (; e < out.order.size() && position(out.order[e]) == x; e++) {
      const int ev = out.order[e];
      const double* k = &out.values[(ev / 2) * kPieceValues + 2];
      const double sign = ev % 2 == 0 ? 1.0 : -1.0;
      for (int j = 0; j < 5; j++) sum[j] += sign * k[j];
      active += ev % 2 == 0 ? 1 : -1;
    }
    if (active == 0) std::fill(sum, sum + 5, 0.0);  // no rounding residue between pieces
    const bool last = e == out.order.size();
    const double x1 = last ? x : position(out.order[e]);
    // The state at the start of this stretch; it differs from the running one only where a root
    // lies on the boundary (or rounding put it there): a crossing there keeps the list honest.
    double roots[4];
    SignChanges sc;
    bool starts_inside = threshold < 0.0;
    if (active > 0) {
      sum[0] -= threshold;
      const Poly g = shifted(sum, x);
      sum[0] += threshold;
      sc = sign_changes(g, 0.0, x1 - x, roots);
      starts_inside = !sc.starts_negative;
    }
    if (starts_inside != state) {
      if (x <= s_lo) out.starts_inside = starts_inside;
      else emit(x);
      state = starts_inside;
    }
    for (int i = 0; i < sc.count && !first; i++) {
      emit(x + roots[i]);
      state = !state;
    }
    if (last) break;
  }
  return first;
}

}  // namespace

void transform_component(BlobComponent& c, const Transform& t, bool keeps_sphere) {
  if (c.kind == BlobKind::sphere && !c.has_transform && keeps_sphere) {
    c.center = apply_point(t.m, c.center);
    c.radius *= similarity_scale(t);
    return;
  }
  c.transform = then(c.transform, t);
  c.has_transform = true;
}

PreparedBlob prepare_blob(const Blob& b) {
  PreparedBlob out;
  out.threshold = b.threshold;
  for (size_t i = 0; i < b.components.size(); i++) add_component(b.components[i], int(i), out);
  // Only positive components can lift the field over a positive threshold.
  for (const BlobPiece& pc : out.pieces)
    if (pc.c[2] > 0.0) out.box = merge(out.box, pc.box);
  if (!is_empty(out.box)) out.centre = 0.5 * (out.box.lo + out.box.hi);
  out.use_bvh = b.hierarchy && out.pieces.size() >= kBlobBvhMinPieces;
  if (out.use_bvh) {
    std::vector<Aabb> boxes;
    for (const BlobPiece& pc : out.pieces) boxes.push_back(pc.box);
    out.bvh = make_bvh(boxes);
  }
  return out;
}

Prepared<BlobLeaf> prepare(const Blob& b, const Transform&, PrepareContext&) {
  return {BlobLeaf{std::make_shared<const PreparedBlob>(prepare_blob(b))}, false};
}

// The field at a surface point equals the threshold, which the inside test accepts; with a
// threshold at or below 0 the field outside every component (0) is inside too.
SolidRules solid_rules(const BlobLeaf& b) {
  return {.surface_inside = true, .inside_beyond_box = b.prepared->threshold < kBlobInsideTolerance};
}
Aabb bounds(const BlobLeaf& b) { return b.prepared->box; }
Aabb culling_bounds(const BlobLeaf& b) { return b.prepared->pov_box; }

double blob_piece_field(const BlobPiece& piece, const Vec3& p) { return piece_field(piece, p, nullptr); }

double blob_field(const PreparedBlob& b, const Vec3& p, Vec3* gradient) {
  double field = 0.0;
  if (gradient) *gradient = Vec3(0.0);
  if (b.use_bvh) visit_bvh_point(b.bvh, p, [&](int i) { field += piece_field(b.pieces[i], p, gradient); });
  else
    for (const BlobPiece& pc : b.pieces) field += piece_field(pc, p, gradient);
  return field;
}

bool inside(const Vec3& p, const BlobLeaf& b) {
  return blob_field(*b.prepared, p) > b.prepared->threshold - kBlobInsideTolerance;
}

void line_crossings(const Ray& ray, const BlobLeaf& b, double t_lo, double t_hi, CrossingList& out) {
  sweep(ray, *b.prepared, t_lo, t_hi, false, out);
}

std::optional<Crossing> first_crossing(const Ray& ray, const BlobLeaf& b, double t_lo, double t_hi, bool,
                                       CrossingList& scratch) {
  return sweep(ray, *b.prepared, t_lo, t_hi, true, scratch);
}

}  // namespace solidray
