// Texture weights of multi-textured hits (geometry/texture_weights.h).
#include "geometry/texture_weights.h"

#include "geometry/leaf.h"

namespace solidray {

namespace {

// POV-Ray's EPSILON, below which it takes a squared determinant or distance for zero.
constexpr double kPovEpsilon = 1e-10;

void blob_weights(const PreparedBlob& b, const Vec3& p, std::vector<TextureWeight>& out) {
  const size_t first = out.size();
  double sum = 0.0;
  // Negative components count by their magnitude, as POV-Ray weighs them.
  for (const BlobPiece& piece : b.pieces) {
    const double w = std::abs(blob_piece_field(piece, p));
    if (w <= 0.0) continue;
    out.push_back({piece.component, w});
    sum += w;
  }
  if (sum <= 0.0) return;
  for (size_t i = first; i < out.size(); i++) out[i].weight /= sum;
}

void mesh_weights(const PreparedMesh& m, int face, const Vec3& p, std::vector<TextureWeight>& out) {
  if (face < 0 || face >= int(m.mesh.face_textures.size())) return;
  const std::array<int, 3>& t = m.mesh.face_textures[face];
  if (t[1] < 0 && t[2] < 0) {
    out.push_back({t[0] >= 0 ? t[0] : kOwnTexture, 1.0});
    return;
  }
  const MeshFace& f = m.mesh.faces[face];
  const Vec3& a = m.mesh.vertices[f.v[0]];
  const Vec3& b = m.mesh.vertices[f.v[1]];
  const Vec3& c = m.mesh.vertices[f.v[2]];
  const double w[3] = {1.0 - corner_weight(p, a, b, c), 1.0 - corner_weight(p, b, c, a), 1.0 - corner_weight(p, c, a, b)};
  const double scale = 1.0 / (w[0] + w[1] + w[2]);
  for (int k = 0; k < 3; k++) out.push_back({t[k] >= 0 ? t[k] : kOwnTexture, w[k] * scale});
}

}  // namespace

double corner_weight(const Vec3& p, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  // The line from p1 through p meets the edge p2 p3 at q = p2 + s (p3 - p2): solve
  // l (p - p1) + s (p2 - p3) = p2 - p1 in the first coordinate plane (xy, xz, yz) where it is
  // well posed, as POV-Ray does.
  const Vec3 d = p - p1, e = p2 - p3, g = p2 - p1;
  const int planes[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  double s = 0.0;
  bool solved = false;
  for (const auto& pl : planes) {
    const int i = pl[0], j = pl[1];
    const double det = d[i] * e[j] - d[j] * e[i];
    if (det * det < kPovEpsilon) continue;
    s = (d[i] * g[j] - d[j] * g[i]) / det;
    solved = true;
    break;
  }
  if (!solved) return 0.0;
  const Vec3 q = p2 + s * (p3 - p2);
  const Vec3 along = q - p1;
  // The ratio |p - p1| / |q - p1|, read off the first coordinate that is not too small.
  for (int k = 0; k < 3; k++)
    if (along[k] * along[k] >= kPovEpsilon) return d[k] / along[k];
  return 0.0;
}

void texture_weights(const SceneGeometry& geo, const Hit& hit, std::vector<TextureWeight>& out) {
  if (hit.leaf_node < 0) return;
  const CsgLeaf& leaf = geo.program.leaves[geo.program.nodes[hit.leaf_node].leaf];
  const Transform* w = leaf_transform(geo.program, leaf);
  const Vec3 p = w ? apply_point(w->inv, hit.point) : hit.point;
  if (const auto* blob = std::get_if<BlobLeaf>(&leaf.geom)) blob_weights(*blob->prepared, p, out);
  else if (const auto* mesh = std::get_if<MeshLeaf>(&leaf.geom)) mesh_weights(*mesh->prepared, hit.face, p, out);
}

}  // namespace solidray
