// POV-Ray 3.7's uv coordinates of surface points (its UVCoord functions), which `uv_mapping`
// textures are evaluated at as the point <u, v, 0>. Each solid's formula is read from POV-Ray's
// source (source/backend/shape/*.cpp, 3.7-stable) and checked against renders of `povray`
// (tests/scenes/uv_*.scene). Solids POV-Ray gives no uv of their own answer the world point's
// x and y, as POV-Ray's default does. Computed at shading time only, from the hit's point.
#pragma once

#include "geometry/primitives.h"

namespace solidray {

struct SceneGeometry;
struct Hit;

// Sphere: longitude from +x towards +z over 2π, latitude from the south pole, about the centre,
// at an object-space point (POV-Ray's Sphere::UVCoord).
Vec2 sphere_uv(const Sphere& s, const Vec3& p);
// Box: POV-Ray's cube map of the six faces onto one picture (a cross 4 wide and 3 high), the
// face being the one nearest the object-space point.
Vec2 box_uv(const Box& b, const Vec3& p);
// Torus: u around the y axis (from -x, clockwise seen from +y), v around the tube.
Vec2 torus_uv(const Torus& t, const Vec3& p);
// Lathe: u the longitude as a sphere's, v = (segment + spline parameter) / segments.
Vec2 lathe_uv(const PreparedLathe& l, const Vec3& p);
// Sor: u the longitude, v rising over the segments from 0 to 1; the base cap from 0 at its rim
// to -1 at the axis, the top cap from 1 at its rim to 2 at the axis.
Vec2 sor_uv(const PreparedSor& s, const Vec3& p);
// Ovus: a sphere's uv about <0, top_radius / 2, 0>.
Vec2 ovus_uv(const PreparedOvus& o, const Vec3& p);
// Mesh: the face's uv_vectors interpolated by the barycentrics (u of corner 1, v of corner 2).
Vec2 mesh_uv(const PreparedMesh& m, int face, double u, double v);
// Bicubic patch: the patch parameters, through its uv_vectors corners (bilinear).
Vec2 patch_uv(const PatchLeaf& p, int face, double u, double v);

// POV-Ray's uv of a hit: its solid's own, or the world point's x and y for solids without one.
Vec2 surface_uv(const SceneGeometry& geo, const Hit& hit);

}  // namespace solidray
