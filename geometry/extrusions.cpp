// Extruded outlines: prism { } and the glyphs of text { }. Both are a closed 2-D outline of
// polynomial pieces (degree 1 to 3) swept along a third axis between two planes; a prism's sweep
// may also be conic (the outline scaled by the height). Everything here works in the outline's
// frame (u, v along the outline, w along the sweep); prisms map it to (x, z, y), glyphs to (x, y, z).
//
// POV-Ray's rules reproduced (prism.cpp, truetype.cpp in its 3.7 source, and renders of povray):
// a prism's inside is height1 <= y < height2, a glyph's 0 <= z <= depth; the point (divided by y
// for a conic sweep) is inside by the even-odd rule; open prisms lose their caps as surfaces only;
// a conic prism has no cap at a height of 0; a prism that is not closed shows nothing; a glyph of
// negative depth keeps only its two faces. The even-odd rule counts each monotone run of the
// outline on a half-open range of v, so that a line through a joint of two pieces counts once;
// POV-Ray counts roots on closed ranges, which differs only on lines through vertices.
#include "geometry/primitives.h"

#include <algorithm>
#include <cmath>

namespace solidray {
namespace {

// POV-Ray's EPSILON: equal points of a prism, heights treated as zero, rays parallel to a plane.
constexpr double kPovEpsilon = 1e-10;
// POV-Ray's TTF_Tolerance: a glyph's box reaches this far beyond its faces.
constexpr double kGlyphBoxPad = 1e-6;
// Relative padding of the ray's stretch between a linear sweep's caps when pieces are culled by it.
constexpr double kSegmentPad = 1e-9;
// Newton/bisection steps when polishing a root inside a bracket (bisection alone needs ~55).
constexpr int kRootIterations = 80;

// A cubic f(s) = ((a s + b) s + c) s + d.
struct Cubic {
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
  double operator()(double s) const { return ((a * s + b) * s + c) * s + d; }
  double slope(double s) const { return (3.0 * a * s + 2.0 * b) * s + c; }
};

// The root of f in [lo, hi] where f(lo) = flo and f(hi) have opposite signs: Newton steps kept in
// the shrinking bracket, bisection where they leave it.
double bracketed_root(const Cubic& f, double lo, double hi, double flo) {
  double x = 0.5 * (lo + hi);
  for (int i = 0; i < kRootIterations; i++) {
    const double fx = f(x);
    if (fx == 0.0) return x;
    if ((fx < 0.0) == (flo < 0.0)) lo = x, flo = fx;
    else hi = x;
    const double df = f.slope(x);
    double next = df != 0.0 ? x - fx / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == x || hi - lo <= 1e-15) return next;
    x = next;
  }
  return x;
}

// Roots of 3a s² + 2b s + c (where the cubic turns) strictly inside (0, 1), ascending.
int turning_points(const Cubic& f, double out[2]) {
  const double qa = 3.0 * f.a, qb = 2.0 * f.b, qc = f.c;
  int n = 0;
  double r[2];
  if (qa == 0.0) {
    if (qb == 0.0) return 0;
    r[n++] = -qc / qb;
  } else {
    const double disc = qb * qb - 4.0 * qa * qc;
    if (disc <= 0.0) return 0;
    const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
    r[n++] = q / qa;
    if (q != 0.0) r[n++] = qc / q;
  }
  int m = 0;
  for (int i = 0; i < n; i++)
    if (r[i] > 0.0 && r[i] < 1.0) out[m++] = r[i];
  if (m == 2 && out[0] > out[1]) std::swap(out[0], out[1]);
  return m;
}

// The roots of f in (0, 1) where f changes sign, ascending; `f1` is f(1) as the caller knows it
// exactly (from the piece's end point). `leave` gets a value of f with the sign f takes just after
// s = 0 (for a root at the piece's start). Grazing roots give no sign change and are skipped: the
// line only touches the outline there.
int inner_roots(const Cubic& f, double f1, double out[3], double& leave) {
  double at[4], val[4];
  int nb = 0;
  at[nb] = 0.0, val[nb++] = f.d;
  double turns[2];
  const int nt = turning_points(f, turns);
  for (int i = 0; i < nt; i++) at[nb] = turns[i], val[nb++] = f(turns[i]);
  at[nb] = 1.0, val[nb++] = f1;
  leave = 0.0;
  for (int i = 1; i < nb && leave == 0.0; i++) leave = val[i];
  int n = 0;
  for (int i = 0; i + 1 < nb; i++)
    if ((val[i] < 0.0 && val[i + 1] > 0.0) || (val[i] > 0.0 && val[i + 1] < 0.0))
      out[n++] = bracketed_root(f, at[i], at[i + 1], val[i]);
  return n;
}

// A value of f with the sign f takes just before s = 1 where f(1) = 0 (the last turning point's,
// or f(0)).
double before_end(const Cubic& f) {
  double turns[2];
  const int nt = turning_points(f, turns);
  for (int i = nt - 1; i >= 0; i--)
    if (const double v = f(turns[i]); v != 0.0) return v;
  return f.d;
}

Cubic u_of(const OutlinePiece& p) { return {p.a.x, p.b.x, p.c.x, p.d.x}; }
Cubic v_of(const OutlinePiece& p) { return {p.a.y, p.b.y, p.c.y, p.d.y}; }
Vec2 point_at(const OutlinePiece& p, double s) { return ((p.a * s + p.b) * s + p.c) * s + p.d; }
Vec2 tangent_at(const OutlinePiece& p, double s) { return (3.0 * p.a * s + 2.0 * p.b) * s + p.c; }

// The extent of a cubic over [s0, s1] (its ends and turning points there).
void extent(const Cubic& f, double s0, double s1, double f0, double f1, double& lo, double& hi) {
  lo = std::min(f0, f1), hi = std::max(f0, f1);
  double turns[2];
  const int nt = turning_points(f, turns);
  for (int i = 0; i < nt; i++)
    if (turns[i] > s0 && turns[i] < s1) lo = std::min(lo, f(turns[i])), hi = std::max(hi, f(turns[i]));
}

// The end point of a piece, exactly as it was made (not d + c + b + a, which may round away).
Vec2 piece_end(const OutlinePiece& p) { return p.end; }

// The w-sweep of an outline as one solid, in the outline's frame.
struct Sweep {
  const Outline* outline = nullptr;
  bool conic = false;
  double w0 = 0.0, w1 = 1.0;   // heights of the two caps (w0 <= w1)
  bool caps_visible = true;    // false: open prism (the caps still bound the inside)
  bool walls = true;           // false: only the two faces (a glyph of negative depth)
  bool toggles = true;         // false: the faces bound no inside (a glyph of negative depth)
  bool top_inside = true;      // w = w1 is inside (a glyph's back face), or not (a prism's top)
};

// One crossing in the outline's frame before its normal is oriented.
void add_crossing(CrossingList& out, double t, const Vec3& n, bool visible, bool toggles) {
  Crossing c;
  c.t = t;
  c.normal = n;
  c.visible = visible;
  c.toggles = toggles;
  out.items.push_back(c);
}

// Crossings of the cap planes w = w0 and w = w1 where the outline (scaled for a conic sweep) holds
// the point; a conic sweep has no cap at height 0 (POV-Ray).
void cap_crossings(const Vec3& o, const Vec3& d, double dw_unit, const Sweep& sw, double t_hi, CrossingList& out) {
  if (std::abs(dw_unit) < kPovEpsilon) return;
  for (const double w : {sw.w0, sw.w1}) {
    if (sw.conic && std::abs(w) <= kPovEpsilon) continue;
    const double t = (w - o.z) / d.z;
    if (!(t < t_hi)) continue;
    Vec2 q(o.x + t * d.x, o.y + t * d.y);
    if (sw.conic) q /= w;
    if (outline_contains(*sw.outline, q)) add_crossing(out, t, Vec3(0.0, 0.0, 1.0), sw.caps_visible, sw.toggles);
  }
}

// Crossings of the swept pieces. The ray line meets the surface swept by piece p where
// f(s) = k·p(s) + k3 vanishes: for a linear sweep k = (dv, -du), the ray's 2-D normal; for a
// conic one the plane through the origin and the ray gives k and k3 (both reduce to the same at
// w = 1 with dw = 0).
void wall_crossings(const Vec3& o, const Vec3& d, const Sweep& sw, double t_hi, bool visible, CrossingList& out) {
  const Vec2 k = sw.conic ? Vec2(d.y * o.z - o.y * d.z, d.z * o.x - o.z * d.x) : Vec2(d.y, -d.x);
  const double k3 = o.y * d.x - o.x * d.y;
  const double duv2 = d.x * d.x + d.y * d.y;
  const std::vector<OutlinePiece>& pieces = sw.outline->pieces;
  auto f_of = [&](const OutlinePiece& p) {
    return Cubic{k.x * p.a.x + k.y * p.a.y, k.x * p.b.x + k.y * p.b.y, k.x * p.c.x + k.y * p.c.y,
                 k.x * p.d.x + k.y * p.d.y + k3};
  };
  // The ray's plane holds a piece whole: the ray runs along it, meeting only its neighbours.
  auto along = [](const Cubic& f) { return f.a == 0.0 && f.b == 0.0 && f.c == 0.0 && f.d == 0.0; };
  auto add = [&](const OutlinePiece& p, double s) {
    const Vec2 q = s == 1.0 ? p.end : point_at(p, s), tan = tangent_at(p, s);
    double t;
    Vec3 normal(tan.y, -tan.x, 0.0);
    if (!sw.conic) {
      t = ((q.x - o.x) * d.x + (q.y - o.y) * d.y) / duv2;
    } else {
      // The ray meets the ruling line w (q, 1): from the better conditioned of its equations.
      const double du = d.x - d.z * q.x, dv = d.y - d.z * q.y;
      if (du == 0.0 && dv == 0.0) return;
      t = std::abs(du) >= std::abs(dv) ? (o.z * q.x - o.x) / du : (o.z * q.y - o.y) / dv;
      normal.z = -(q.x * tan.y - q.y * tan.x);
    }
    const double w = o.z + t * d.z;
    if (w >= sw.w0 && w <= sw.w1 && t < t_hi) add_crossing(out, t, normal, visible, sw.toggles);
  };
  // A linear sweep's walls lie between the cap planes, so only pieces whose boxes meet the part
  // of the ray between those planes (before t_hi), padded against rounding, can be crossed.
  Vec2 seg_lo(-kInfinity), seg_hi(kInfinity);
  if (!sw.conic && d.z != 0.0) {
    const double ta = (sw.w0 - o.z) / d.z, tb = (sw.w1 - o.z) / d.z;
    const double t0 = std::min(ta, tb), t1 = std::min(std::max(ta, tb), t_hi);
    if (!(t0 <= t1)) return;
    const Vec2 a(o.x + t0 * d.x, o.y + t0 * d.y), b(o.x + t1 * d.x, o.y + t1 * d.y);
    const Vec2 pad = kSegmentPad * (glm::abs(a) + glm::abs(b) + Vec2(1.0));
    seg_lo = glm::min(a, b) - pad, seg_hi = glm::max(a, b) + pad;
  } else if (!sw.conic && (o.z < sw.w0 || o.z > sw.w1)) {
    return;
  }
  for (const OutlinePiece& p : pieces) {
    if (p.hi.x < seg_lo.x || p.lo.x > seg_hi.x || p.hi.y < seg_lo.y || p.lo.y > seg_hi.y) continue;
    // The piece's box against the plane: f is linear in p, so its extremes over the box are at
    // the corners that k points to.
    const double f_lo = std::min(k.x * p.lo.x, k.x * p.hi.x) + std::min(k.y * p.lo.y, k.y * p.hi.y) + k3;
    const double f_hi = std::max(k.x * p.lo.x, k.x * p.hi.x) + std::max(k.y * p.lo.y, k.y * p.hi.y) + k3;
    if (f_lo > 0.0 || f_hi < 0.0) continue;
    const Cubic f = f_of(p);
    if (along(f)) continue;
    double roots[3], leave;
    const int n = inner_roots(f, k.x * p.end.x + k.y * p.end.y + k3, roots, leave);
    if (f.d == 0.0) {
      // The line passes where this piece starts (its end is left to the next piece). It crosses
      // the outline there if the piece before (past any the ray runs along) came from the other
      // side; if it came from the same side the line touches, entering and leaving at once.
      int before = p.prev;
      for (size_t steps = 0; before >= 0 && along(f_of(pieces[before])) && steps < pieces.size(); steps++)
        before = pieces[before].prev;
      const double approach = before >= 0 ? before_end(f_of(pieces[before])) : -leave;
      if (before >= 0 && (approach > 0.0) == (leave > 0.0)) add(pieces[before], 1.0);
      add(p, 0.0);
    }
    for (int i = 0; i < n; i++) add(p, roots[i]);
  }
}

// All crossings of the sweep with the ray line (o, d in the outline's frame) up to t_hi, sorted,
// normals pointing out of the solid (oriented by the inside state, which starts outside).
void sweep_crossings(const Vec3& o, const Vec3& d, const Sweep& sw, double t_hi, CrossingList& out) {
  out.starts_inside = false;
  out.items.clear();
  const double len = glm::length(d);
  if (!(len > 0.0)) return;
  const Vec3 unit = d / len;
  cap_crossings(o, d, unit.z, sw, t_hi, out);
  // POV-Ray tests no wall for a ray along the sweep axis; such a ray still crosses a conic
  // sweep's slanted walls (and a linear sweep's, when it is not quite parallel), so those
  // crossings keep the inside right but show no surface.
  const bool walls_visible = std::abs(unit.x) > kPovEpsilon || std::abs(unit.y) > kPovEpsilon;
  if (sw.walls && (walls_visible || sw.conic || unit.x != 0.0 || unit.y != 0.0))
    wall_crossings(o, d, sw, t_hi, walls_visible, out);
  std::sort(out.items.begin(), out.items.end(), [](const Crossing& a, const Crossing& b) { return a.t < b.t; });
  bool in = false;
  for (Crossing& c : out.items) {
    const double along = glm::dot(c.normal, d);
    if (c.toggles ? (in ? along < 0.0 : along > 0.0) : along > 0.0) c.normal = -c.normal;
    if (c.toggles) in = !in;
    // POV-Ray's inside test on the surface (both solids say "inside" by default): false on a
    // prism's top; on a wall the point's own crossing counts towards +u, so the walls facing +u
    // are inside and the others not (in the mirrored half of a conic sweep, the reverse).
    if (c.normal.z != 0.0 && c.normal.x == 0.0 && c.normal.y == 0.0) {
      c.boundary_flip = !sw.top_inside && c.normal.z > 0.0;
    } else {
      const bool mirrored = sw.conic && o.z + c.t * d.z < 0.0;
      c.boundary_flip = !((c.normal.x > 0.0) != mirrored);
    }
  }
}

// POV-Ray's inside test of the sweep at a point of the outline's frame.
bool sweep_inside(const Vec3& p, const Sweep& sw) {
  if (!sw.toggles) return false;
  if (p.z < sw.w0 || p.z > sw.w1 || (!sw.top_inside && p.z == sw.w1)) return false;
  Vec2 q(p.x, p.y);
  if (sw.conic) {
    if (std::abs(p.z) <= kPovEpsilon) return false;
    q /= p.z;
  }
  return outline_contains(*sw.outline, q);
}

// The ray in a prism's outline frame (u = x, v = z, w = y) and back.
Vec3 prism_frame(const Vec3& p) { return {p.x, p.z, p.y}; }

Sweep prism_sweep(const PreparedPrism& p) {
  Sweep sw;
  sw.outline = p.outline.get();
  sw.conic = p.sweep == PrismSweep::conic;
  sw.w0 = p.height1, sw.w1 = p.height2;
  sw.caps_visible = !p.open;
  sw.top_inside = false;
  return sw;
}

Sweep glyph_sweep(const Glyph& g) {
  Sweep sw;
  sw.outline = &g.shape->outline;
  sw.w0 = std::min(0.0, g.depth), sw.w1 = std::max(0.0, g.depth);
  sw.walls = sw.toggles = g.depth > 0.0;
  return sw;
}

// A prism sub-curve as the spline defines it from its points (POV-Ray's splines: a quadratic from
// p1 to p2 leaving p1 towards p2 - p0, a Catmull-Rom cubic from p1 to p2, a Bézier from p0 to p3).
OutlinePiece spline_piece(PrismSpline spline, const Vec2* p) {
  switch (spline) {
    case PrismSpline::linear: return line_piece(p[0], p[1]);
    case PrismSpline::quadratic: {
      OutlinePiece q;
      q.b = 0.5 * p[0] - p[1] + 0.5 * p[2];
      q.c = 0.5 * (p[2] - p[0]);
      q.d = p[1];
      q.end = p[2];
      return q;
    }
    case PrismSpline::cubic: {
      OutlinePiece q;
      q.a = -0.5 * p[0] + 1.5 * p[1] - 1.5 * p[2] + 0.5 * p[3];
      q.b = p[0] - 2.5 * p[1] + 2.0 * p[2] - 0.5 * p[3];
      q.c = 0.5 * (p[2] - p[0]);
      q.d = p[1];
      q.end = p[2];
      return q;
    }
    case PrismSpline::bezier: return cubic_bezier_piece(p[0], p[1], p[2], p[3]);
  }
  return {};
}

// Points a spline segment reads (from its first) and the index of the point it ends at.
int spline_span(PrismSpline s) { return s == PrismSpline::linear ? 2 : s == PrismSpline::quadratic ? 3 : 4; }
int spline_end(PrismSpline s) { return s == PrismSpline::linear ? 1 : s == PrismSpline::bezier ? 3 : 2; }

bool same_point(const Vec2& a, const Vec2& b) {
  return std::abs(a.x - b.x) < kPovEpsilon && std::abs(a.y - b.y) < kPovEpsilon;
}

}  // namespace

// ---- outlines ------------------------------------------------------------------------------------

OutlinePiece line_piece(const Vec2& p0, const Vec2& p1) {
  OutlinePiece p;
  p.c = p1 - p0;
  p.d = p0;
  p.end = p1;
  return p;
}

OutlinePiece quadratic_bezier_piece(const Vec2& p0, const Vec2& p1, const Vec2& p2) {
  OutlinePiece p;
  p.b = p0 - 2.0 * p1 + p2;
  p.c = 2.0 * (p1 - p0);
  p.d = p0;
  p.end = p2;
  return p;
}

OutlinePiece cubic_bezier_piece(const Vec2& p0, const Vec2& p1, const Vec2& p2, const Vec2& p3) {
  OutlinePiece p;
  p.a = p3 - p0 + 3.0 * (p1 - p2);
  p.b = 3.0 * (p0 - 2.0 * p1 + p2);
  p.c = 3.0 * (p1 - p0);
  p.d = p0;
  p.end = p3;
  return p;
}

Outline make_outline(const std::vector<OutlinePiece>& pieces) {
  Outline out;
  for (OutlinePiece p : pieces) {
    if (p.d == p.end && p.a == Vec2(0.0) && p.b == Vec2(0.0)) continue;  // a point: no curve
    const Vec2 end = piece_end(p);
    extent(u_of(p), 0.0, 1.0, p.d.x, end.x, p.lo.x, p.hi.x);
    extent(v_of(p), 0.0, 1.0, p.d.y, end.y, p.lo.y, p.hi.y);
    out.lo = glm::min(out.lo, p.lo), out.hi = glm::max(out.hi, p.hi);
    // Monotone runs in v between the turning points of v(s); flat runs never cross a line v = c.
    const int index = int(out.pieces.size());
    out.pieces.push_back(p);
    double cuts[4] = {0.0, 0.0, 0.0, 1.0};
    const int nt = turning_points(v_of(p), cuts + 1);
    cuts[nt + 1] = 1.0;
    double v_prev = p.d.y;
    for (int i = 0; i <= nt; i++) {
      const double s0 = cuts[i], s1 = cuts[i + 1];
      const double v_next = i == nt ? end.y : v_of(p)(s1);
      if (v_next != v_prev) {
        OutlineRun r;
        r.piece = index, r.s0 = s0, r.s1 = s1, r.v0 = v_prev, r.v1 = v_next;
        r.v_lo = std::min(v_prev, v_next), r.v_hi = std::max(v_prev, v_next);
        extent(u_of(p), s0, s1, u_of(p)(s0), i == nt ? end.x : u_of(p)(s1), r.u_lo, r.u_hi);
        out.runs.push_back(r);
      }
      v_prev = v_next;
    }
  }
  // Link each piece to the one ending where it starts: the one before it, or for the first piece
  // of a closed curve the curve's last.
  std::vector<OutlinePiece>& ps = out.pieces;
  for (size_t k = 0; k < ps.size(); k++) {
    if (k > 0 && ps[k - 1].end == ps[k].d) {
      ps[k].prev = int(k - 1);
      continue;
    }
    for (size_t j = k; j < ps.size() + k && ps[k].prev < 0; j++)
      if (ps[j % ps.size()].end == ps[k].d) ps[k].prev = int(j % ps.size());
  }
  return out;
}

bool outline_contains(const Outline& o, const Vec2& q) {
  if (!(q.x >= o.lo.x && q.x <= o.hi.x && q.y >= o.lo.y && q.y <= o.hi.y)) return false;
  bool in = false;
  for (const OutlineRun& r : o.runs) {
    if (!(q.y > r.v_lo && q.y <= r.v_hi) || q.x > r.u_hi) continue;
    if (q.x <= r.u_lo) {
      in = !in;
      continue;
    }
    // Where the run reaches height q.y: v - q.y changes sign over the run (or is zero at its end).
    const OutlinePiece& p = o.pieces[r.piece];
    Cubic f = v_of(p);
    f.d -= q.y;
    const double f0 = r.v0 - q.y, f1 = r.v1 - q.y;
    const double s = f1 == 0.0 ? r.s1 : f0 == 0.0 ? r.s0 : bracketed_root(f, r.s0, r.s1, f0);
    if (u_of(p)(s) >= q.x) in = !in;
  }
  return in;
}

// ---- prism ---------------------------------------------------------------------------------------

PrismCurves prism_curves(const Prism& prism) {
  PrismCurves out;
  const std::vector<Vec2>& pts = prism.points;
  const int n = int(pts.size());
  const PrismSpline spline = prism.spline;
  const int span = spline_span(spline), end = spline_end(spline);
  // A sub-prism of linear, quadratic and cubic splines closes where its first curve point (the
  // first point, or the second for the splines that lead in with a control point) comes again;
  // then the curve restarts past the trailing control points. Bézier segments stand alone.
  const int first_at = spline == PrismSpline::linear ? 0 : 1;
  const int skip = spline == PrismSpline::linear ? 1 : spline == PrismSpline::quadratic ? 2 : 3;
  Vec2 first = n > first_at ? pts[first_at] : Vec2(0.0);
  for (int i = 0; i < n - 1; i++) {
    if (i + span - 1 >= n) {
      out.too_few_points = true;
      break;
    }
    OutlinePiece piece = spline_piece(spline, &pts[i]);
    out.pieces.push_back(piece);
    // POV-Ray's rectangle: the control points of a Bézier, the curve's extent otherwise.
    if (spline == PrismSpline::bezier) {
      for (int k = 0; k < 4; k++) out.lo = glm::min(out.lo, pts[i + k]), out.hi = glm::max(out.hi, pts[i + k]);
    } else {
      Vec2 lo, hi;
      extent(u_of(piece), 0.0, 1.0, piece.d.x, pts[i + end].x, lo.x, hi.x);
      extent(v_of(piece), 0.0, 1.0, piece.d.y, pts[i + end].y, lo.y, hi.y);
      out.lo = glm::min(out.lo, lo), out.hi = glm::max(out.hi, hi);
    }
    if (spline == PrismSpline::bezier) {
      i += 3;
    } else if (same_point(pts[i + end], first)) {
      i += skip;
      if (i + first_at + 1 < n) first = pts[i + first_at + 1];
    }
  }
  // Closed, by POV-Ray's parse-time rule: linear, quadratic and cubic splines end with the point
  // that closed the last sub-prism; Bézier segments chain into loops.
  if (spline != PrismSpline::bezier) {
    Vec2 start = n > first_at ? pts[first_at] : Vec2(0.0);
    bool closed = false;
    for (int i = first_at + 1; i < n; i++) {
      closed = false;
      if (same_point(pts[i], start)) {
        i += skip;
        if (i < n) start = pts[i];
        closed = true;
      }
    }
    out.closed = closed;
    out.restart = start;
  } else {
    int loop_start = 0;
    for (int i = 4; i < n && out.closed; i += 4)
      if (!same_point(pts[i], pts[i - 1])) {
        if (!same_point(pts[i - 1], pts[loop_start])) out.closed = false;
        loop_start = i;
      }
    if (n == 0 || !same_point(pts[n - 1], pts[loop_start])) out.closed = false;
  }
  return out;
}

Prepared<PreparedPrism> prepare(const Prism& p, const Transform&, PrepareContext&) {
  const PrismCurves curves = prism_curves(p);
  PreparedPrism out;
  out.outline = std::make_shared<const Outline>(make_outline(curves.pieces));
  out.sweep = p.sweep;
  out.height1 = std::min(p.height1, p.height2);
  out.height2 = std::max(p.height1, p.height2);
  out.open = p.open;
  out.ignored = !curves.closed || curves.too_few_points;
  // POV-Ray's box: the outline's rectangle between the heights (for a conic sweep, the rectangle
  // scaled by either height).
  Vec2 lo = curves.lo, hi = curves.hi;
  if (p.sweep == PrismSweep::conic) {
    const Vec2 c[4] = {lo * out.height1, lo * out.height2, hi * out.height1, hi * out.height2};
    lo = glm::min(glm::min(c[0], c[1]), glm::min(c[2], c[3]));
    hi = glm::max(glm::max(c[0], c[1]), glm::max(c[2], c[3]));
  }
  if (curves.pieces.empty()) lo = hi = Vec2(0.0);
  out.box = Aabb{Vec3(lo.x, out.height1, lo.y), Vec3(hi.x, out.height2, hi.y)};
  return {out, false};
}

// POV-Ray's inside test includes a prism's base and its walls facing +x; the crossings of the top
// and of the other walls say otherwise (Crossing::boundary_flip).
SolidRules solid_rules(const PreparedPrism&) { return {.surface_inside = true}; }

Aabb bounds(const PreparedPrism& p) { return p.box; }

bool inside(const Vec3& p, const PreparedPrism& prism) {
  return sweep_inside(prism_frame(p), prism_sweep(prism));
}

void line_crossings(const Ray& ray, const PreparedPrism& p, double, double t_hi, CrossingList& out) {
  out.starts_inside = false;
  out.items.clear();
  if (p.ignored) return;
  sweep_crossings(prism_frame(ray.origin), prism_frame(ray.dir), prism_sweep(p), t_hi, out);
  for (Crossing& c : out.items) c.normal = prism_frame(c.normal);
}

// ---- text glyphs -----------------------------------------------------------------------------------

Prepared<Glyph> prepare(const Glyph& g, const Transform&, PrepareContext&) { return {g, false}; }

// Both faces of a glyph and its walls facing +x count as inside (see the prism's).
SolidRules solid_rules(const Glyph&) { return {.surface_inside = true}; }

Aabb bounds(const Glyph& g) { return culling_bounds(g); }

Aabb culling_bounds(const Glyph& g) {
  const double z0 = -kGlyphBoxPad, z1 = g.depth + kGlyphBoxPad;
  return Aabb{Vec3(g.shape->lo, std::min(z0, z1)), Vec3(g.shape->hi, std::max(z0, z1))};
}

bool inside(const Vec3& p, const Glyph& g) { return sweep_inside(p, glyph_sweep(g)); }

void line_crossings(const Ray& ray, const Glyph& g, double, double t_hi, CrossingList& out) {
  sweep_crossings(ray.origin, ray.dir, glyph_sweep(g), t_hi, out);
}

}  // namespace solidray
