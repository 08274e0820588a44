// The compiled primitive of a CSG leaf and the one place that dispatches over the solids: every
// query the CSG evaluator, the bounds and the inside tests ask of a leaf goes through these
// functions. The leaf variant is derived from SolidList, and the static_assert below names a solid
// that lacks one of the required parts (geometry/primitives.h lists them).
#pragma once

#include "geometry/primitives.h"

#include <concepts>
#include <optional>

namespace solidray {

// A solid with at most kMaxCrossings crossings per line, returned by value.
template <class P>
concept FixedCrossings = requires(const Ray& ray, const P& p) {
  { line_crossings(ray, p) } -> std::same_as<LineCrossings>;
};
// A solid with any number of crossings, listed into caller memory.
template <class P>
concept ListedCrossings = requires(const Ray& ray, const P& p, double t, CrossingList& out) {
  line_crossings(ray, p, t, t, out);
};
// Everything CSG needs of a prepared solid.
template <class P>
concept LeafSolid = requires(const P& p, const Vec3& q) {
  { bounds(p) } -> std::same_as<Aabb>;
  { inside(q, p) } -> std::same_as<bool>;
  { solid_rules(p) } -> std::same_as<SolidRules>;
} && (FixedCrossings<P> || ListedCrossings<P>);

// The prepared form of every solid (cylinders, cones, ... as they are; polygons projected, meshes
// with their hierarchy).
using LeafGeom = SolidList::variant_of<LeafOf>;

template <class... Ts>
constexpr bool all_leaf_solids(const std::variant<Ts...>*) {
  return (LeafSolid<Ts> && ...);
}
static_assert(all_leaf_solids(static_cast<const LeafGeom*>(nullptr)),
              "every solid needs bounds, inside, solid_rules and a line_crossings (geometry/primitives.h)");
static_assert(std::variant_size_v<LeafGeom> == SolidList::size);

// A leaf's crossings with a line, wherever they were put.
struct CrossingView {
  bool starts_inside = false;
  const Crossing* begin = nullptr;
  const Crossing* end = nullptr;
};

// Object-space box of the leaf's surfaces.
inline Aabb leaf_bounds(const LeafGeom& g) {
  return std::visit([](const auto& p) { return bounds(p); }, g);
}

// POV-Ray's own box of a prepared solid (what it culls top-level rays by), object space: the
// surface's box unless the solid says otherwise.
template <class P>
Aabb culling_box(const P& p) {
  if constexpr (requires { culling_bounds(p); }) return culling_bounds(p);
  else return bounds(p);
}
inline Aabb leaf_culling_bounds(const LeafGeom& g) {
  return std::visit([](const auto& p) { return culling_box(p); }, g);
}

// POV-Ray's rules for the leaf's solid.
inline SolidRules leaf_rules(const LeafGeom& g) {
  return std::visit([](const auto& p) { return solid_rules(p); }, g);
}

// POV-Ray's inside test of the leaf's solid at an object-space point.
inline bool leaf_inside(const LeafGeom& g, const Vec3& p) {
  return std::visit([&](const auto& s) { return inside(p, s); }, g);
}

// Builds a solid's LineCrossings in place (emplace through it): the value line_crossings returns
// is constructed right where it is kept, neither default-constructed first nor copied.
template <class P>
struct FixedCrossingsOf {
  const Ray& ray;
  const P& solid;
  operator LineCrossings() const { return line_crossings(ray, solid); }
};

// The leaf's crossings with the (object-space) line: all of them sorted by t with the state at
// -inf; a solid with listed crossings may leave out non-toggling ones outside (t_lo, t_hi).
// Fixed crossings are kept in `fixed`, listed ones in `list`.
inline CrossingView leaf_crossings(const LeafGeom& g, const Ray& ray, double t_lo, double t_hi,
                                   std::optional<LineCrossings>& fixed, CrossingList& list) {
  return std::visit(
      [&](const auto& p) -> CrossingView {
        using P = std::decay_t<decltype(p)>;
        if constexpr (FixedCrossings<P>) {
          const LineCrossings& lc = fixed.emplace(FixedCrossingsOf<P>{ray, p});
          return {lc.starts_inside, lc.c, lc.c + lc.count};
        } else {
          line_crossings(ray, p, t_lo, t_hi, list);
          return {list.starts_inside, list.items.data(), list.items.data() + list.items.size()};
        }
      },
      g);
}

// The nearest visible crossing in (t_lo, t_hi) (with `any_hit`, some visible crossing there).
inline std::optional<Crossing> leaf_first_crossing(const LeafGeom& g, const Ray& ray, double t_lo, double t_hi,
                                                   bool any_hit, CrossingList& list) {
  return std::visit(
      [&](const auto& p) -> std::optional<Crossing> {
        if constexpr (requires { first_crossing(ray, p, t_lo, t_hi, any_hit, list); }) {
          return first_crossing(ray, p, t_lo, t_hi, any_hit, list);  // with working memory
        } else if constexpr (requires { first_crossing(ray, p, t_lo, t_hi, any_hit); }) {
          return first_crossing(ray, p, t_lo, t_hi, any_hit);
        } else {
          std::optional<LineCrossings> fixed;
          const CrossingView v = leaf_crossings(g, ray, t_lo, t_hi, fixed, list);
          for (const Crossing* c = v.begin; c != v.end; c++)
            if (c->visible && c->t > t_lo && c->t < t_hi) return *c;
          return std::nullopt;
        }
      },
      g);
}

// The interpolated shading normal at a crossing (object space) for solids that have one
// (smooth triangles, meshes with normals); nothing for the others.
inline std::optional<Vec3> leaf_shading_normal(const LeafGeom& g, int face, double u, double v) {
  return std::visit(
      [&](const auto& p) -> std::optional<Vec3> {
        if constexpr (requires { shading_normal(p, face, u, v); }) return shading_normal(p, face, u, v);
        else return std::nullopt;
      },
      g);
}

}  // namespace solidray
