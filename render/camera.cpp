#include "render/camera.h"
#include "render/chi_square.h"

#include "render/pattern.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace solidray {

// POV-Ray's EPSILON, used to detect a degenerate sky × direction.
constexpr double kCameraEpsilon = 1e-10;

namespace {


// POV-Ray's standard 2×2 lens grid: the four cell centres of the square, top row first.
const glm::dvec2 kSquareGrid[] = {{-0.25, 0.25}, {0.25, 0.25}, {-0.25, -0.25}, {0.25, -0.25}};

// A hexagonal lattice of `rings` rings around the centre (7, 19 or 37 points), its spacing
// 1/(√3·(rings + 1)) so that it sits inside the aperture as POV-Ray's hex grids do, ordered
// coarse to fine: each next point the one farthest from those already taken, so that every
// round of samples covers the whole lens.
std::vector<glm::dvec2> hex_grid(int rings) {
  const double a = 1.0 / (std::sqrt(3.0) * (rings + 1));
  std::vector<glm::dvec2> points;
  for (int j = -rings; j <= rings; j++)
    for (int i = -rings; i <= rings; i++)
      if (std::abs(i + j) <= rings) points.push_back({a * (i + 0.5 * j), a * (std::sqrt(3.0) / 2.0) * j});
  std::vector<glm::dvec2> ordered;
  std::vector<double> nearest(points.size(), 1e30);
  size_t pick = 0;
  for (size_t k = 0; k < points.size(); k++) {
    if (k == 0) {
      for (size_t i = 0; i < points.size(); i++)
        if (glm::length(points[i]) < 1e-12) pick = i;
    }
    ordered.push_back(points[pick]);
    nearest[pick] = -1.0;
    size_t best = 0;
    for (size_t i = 0; i < points.size(); i++) {
      if (nearest[i] < 0.0) continue;
      nearest[i] = std::min(nearest[i], glm::length(points[i] - points[pick]));
      if (nearest[best] < 0.0 || nearest[i] > nearest[best] + 1e-12) best = i;
    }
    pick = best;
  }
  return ordered;
}

// The radical inverse of n in the given base (Halton's sequence).
double radical_inverse(uint32_t n, uint32_t base) {
  double inv = 1.0 / base, f = inv, r = 0.0;
  for (; n > 0; n /= base, f *= inv) r += f * (n % base);
  return r;
}

// Lens positions past the standard grid: points of the Halton (2, 3) sequence inside the disc of
// radius 0.5, each in a cell of a (2·⌈√(n/π)⌉ + 1)² grid that no sample holds yet while a budget
// of 10·n draws lasts (POV-Ray's rule; its points are its own sub-random sequence).
void add_disc_samples(std::vector<glm::dvec2>& grid, int total) {
  const int size = 2 * int(std::ceil(std::sqrt(total / kPi))) + 1;
  std::vector<uint8_t> taken(size_t(size) * size, 0);
  auto cell = [&](const glm::dvec2& v) {
    const int xi = std::min(int((v.x + 0.5) * size), size - 1), yi = std::min(int((v.y + 0.5) * size), size - 1);
    return size_t(yi) * size + xi;
  };
  for (const glm::dvec2& v : grid) taken[cell(v)] = 1;
  uint32_t index = 0;
  auto draw = [&] {
    for (;;) {
      // The base-3 coordinate takes the index before the step, the base-2 one after it (the order
      // GCC gave the two calls when they were one expression; now written out for every compiler).
      const double v3 = radical_inverse(index, 3) - 0.5;
      const glm::dvec2 v(radical_inverse(++index, 2) - 0.5, v3);
      if (glm::dot(v, v) <= 0.25) return v;
    }
  };
  int remain = 10 * total;
  for (int i = int(grid.size()); i < total; i++) {
    glm::dvec2 v = draw();
    remain--;
    while (taken[cell(v)] && remain > total - i) {
      v = draw();
      remain--;
    }
    grid.push_back(v);
    taken[cell(v)] = 1;
  }
}

// POV-Ray's focal blur set-up; `focal_distance` as its parser leaves it.
FocalBlur make_focal_blur(const CameraDesc& desc, const Camera& cam, double focal_distance) {
  FocalBlur b;
  const int n = desc.blur_samples;
  b.radius = desc.aperture * 0.5;
  b.samples_max = n;
  b.samples_min = desc.blur_samples_min;
  // Variance bounds from the chi-square distribution: n samples do once the variance of their
  // mean is below variance · chdtri(n, confidence) / chdtri(max - 1, confidence).
  b.threshold.assign(size_t(n), 0.0);
  if (n > 1) {
    const double t1 = desc.variance / inverse_chi_square_complement(n - 1, desc.confidence);
    for (int i = 0; i < n; i++) b.threshold[size_t(i)] = t1 * inverse_chi_square_complement(i + 1, desc.confidence);
  }
  // The standard grid: hexagonal from 7, 19 and 37 samples on (traced in rounds of 7, 6, ...),
  // else the 2×2 square; the jitter is half the hex spacing when the count is exactly a hex
  // grid's, else 0.5/√n.
  const int rings = n >= 37 ? 3 : n >= 19 ? 2 : n >= 7 ? 1 : 0;
  if (rings > 0) {
    b.grid = hex_grid(rings);
    static const std::vector<int> kRounds[] = {{}, {7}, {7, 6, 6}, {7, 6, 6, 4, 4, 4, 4, 2}};
    b.rounds = kRounds[rings];
  } else {
    b.grid.assign(std::begin(kSquareGrid), std::end(kSquareGrid));
  }
  const bool exact_hex = n == 7 || n == 19 || n == 37;
  b.max_jitter = exact_hex ? 0.5 / (std::sqrt(3.0) * (rings + 1)) : 0.5 / std::sqrt(double(n));
  if (int(b.grid.size()) > n) b.grid.resize(size_t(n));
  add_disc_samples(b.grid, n);
  b.x_perp = glm::normalize(glm::cross(cam.up, cam.direction));
  b.y_perp = glm::normalize(glm::cross(cam.direction, b.x_perp));
  b.focal_scale = focal_distance / glm::length(cam.direction);
  return b;
}

}  // namespace



namespace {

// POV-Ray's cell of a uv coordinate for distribution 3 (it truncates u·10, at most 9).
int uv_cell(double t) { return std::min(int(t * 10.0), 9); }

// A camera mesh's faces as POV-Ray numbers them, and the mesh face of number i.
int face_count(const MeshCameraMesh& m) { return m.faces.empty() ? int(m.mesh->faces.size()) : int(m.faces.size()); }
int face_at(const MeshCameraMesh& m, int i) { return m.faces.empty() ? i : m.faces[size_t(i)]; }

// The mesh_camera's parts that do not change from ray to ray (POV-Ray's Parse_Mesh_Camera).
void set_up_mesh_camera(const std::shared_ptr<const MeshCameraDesc>& shared, Camera& cam) {
  const MeshCameraDesc& desc = *shared;
  cam.mesh = shared;
  cam.mesh_offset = cam.location.z;
  cam.mesh_reverse = cam.direction.z < -kCameraEpsilon;
  int faces = 0;
  for (const MeshCameraMesh& m : desc.meshes) cam.mesh_face_ends.push_back(faces += face_count(m));
  if (desc.distribution != 3) return;
  cam.mesh_uv_cells.assign(100, {});
  const MeshCameraMesh& m = desc.meshes.front();
  for (int i = 0; i < face_count(m); i++) {
    const int face = face_at(m, i);
    // Without uv_vectors all corners are <0, 0> and POV-Ray's barycentrics divide by zero: the
    // face is left out.
    if (size_t(face) >= m.mesh->uv_faces.size()) continue;
    int lo[2] = {9, 9}, hi[2] = {0, 0};
    for (int c = 0; c < 3; c++) {
      const Vec2& uv = m.mesh->uvs[size_t(m.mesh->uv_faces[size_t(face)][c])];
      for (int a = 0; a < 2; a++) {
        lo[a] = std::min(lo[a], uv_cell(uv[a]));
        hi[a] = std::max(hi[a], uv_cell(uv[a]));
      }
    }
    for (int cu = std::max(lo[0], 0); cu <= hi[0]; cu++)
      for (int cv = std::max(lo[1], 0); cv <= hi[1]; cv++) cam.mesh_uv_cells[size_t(cu * 10 + cv)].push_back(i);
  }
}

}  // namespace

Camera make_camera(const CameraDesc& desc, const std::vector<NormalDesc>& normal_pool) {
  Camera cam;
  cam.kind = desc.kind;
  cam.angle = desc.angle;
  cam.h_angle = desc.h_angle;
  cam.v_angle = desc.v_angle;
  cam.location = desc.location;
  cam.direction = desc.direction;
  cam.right = desc.right;
  cam.up = desc.up;

  // POV-Ray's parser keeps a direction length that only angle and look_at set (1 otherwise):
  // the focal distance without a focal_point.
  double focal_distance = 1.0;
  const bool planar = desc.kind == CameraKind::perspective || desc.kind == CameraKind::orthographic;
  if (planar && desc.has_angle && desc.angle > 0.0 && desc.angle < 180.0) {
    const double half = glm::radians(desc.angle) / 2.0;
    cam.direction = glm::normalize(cam.direction) * (0.5 * glm::length(cam.right) / std::tan(half));
    focal_distance = glm::length(cam.direction);
  }

  if (desc.has_look_at) {
    const double direction_length = glm::length(cam.direction);
    focal_distance = direction_length;
    const double up_length = glm::length(cam.up);
    const double right_length = glm::length(cam.right);
    // The sign of (up × direction)·right records whether the user asked for a left- or
    // right-handed frame (right = -x flips it); look_at keeps that choice.
    const double handedness = glm::dot(glm::cross(cam.up, cam.direction), cam.right);
    Vec3 dir = desc.look_at - cam.location;
    if (glm::dot(dir, dir) >= kCameraEpsilon) {
      dir = glm::normalize(dir);
      Vec3 right = glm::cross(desc.sky, dir);
      if (glm::all(glm::lessThan(glm::abs(right), Vec3(kCameraEpsilon)))) right = cam.right;
      right = glm::normalize(right);
      cam.up = glm::cross(dir, right) * up_length;
      cam.direction = dir * direction_length;
      cam.right = right * (handedness > 0.0 ? right_length : -right_length);
    }
  }

  if (cam.kind == CameraKind::orthographic && ((!desc.has_up && !desc.has_right) || desc.has_angle)) {
    // Without explicit up/right (or with an angle) an orthographic view is as wide at the
    // look_at distance as the perspective one would be.
    const double scale = glm::length(desc.look_at - desc.location) / glm::length(cam.direction);
    if (std::isfinite(scale) && scale > 0.0) {
      cam.right *= scale;
      cam.up *= scale;
    }
  }

  if (desc.focal_point) focal_distance = glm::length(*desc.focal_point - cam.location);
  if (focal_distance == 0.0) focal_distance = 1.0;

  const Mat4& m = desc.transform.m;
  cam.location = apply_point(m, cam.location);
  cam.direction = apply_vector(m, cam.direction);
  cam.right = apply_vector(m, cam.right);
  cam.up = apply_vector(m, cam.up);
  if (desc.aperture != 0.0 && desc.blur_samples > 0) cam.blur = make_focal_blur(desc, cam, focal_distance);
  if (desc.normal) {
    cam.normal = desc.normal;
    cam.normal_pool = normal_pool;
  }
  if (desc.mesh_camera) set_up_mesh_camera(desc.mesh_camera, cam);
  return cam;
}

bool camera_ray(const Camera& cam, double px, double py, int width, int height, Ray& ray, const glm::dvec2* lens) {
  // Image position in [-0.5, 0.5], y up.
  double x0 = px / width - 0.5;
  double y0 = 0.5 - py / height;
  ray.origin = cam.location;
  // The angular projections use unit axes and POV-Ray's aspect ratio of their lengths.
  const double right_length = glm::length(cam.right), up_length = glm::length(cam.up);
  const Vec3 r = cam.right / right_length, u = cam.up / up_length, d = glm::normalize(cam.direction);
  switch (cam.kind) {
    case CameraKind::perspective:
      ray.dir = cam.direction + x0 * cam.right + y0 * cam.up;
      break;
    case CameraKind::orthographic:
      ray.origin = cam.location + x0 * cam.right + y0 * cam.up;
      ray.dir = cam.direction;
      break;
    case CameraKind::fisheye:
    case CameraKind::omnimax: {
      x0 *= 2.0, y0 *= 2.0;
      if (cam.kind == CameraKind::fisheye) {
        x0 *= right_length, y0 *= up_length;
      } else {
        const double aspect = right_length / up_length;
        if (aspect > 1.0) {
          if (aspect > 1.283458) {
            x0 *= aspect / 1.283458;
            y0 = (y0 - 1.0) / 1.283458 + 1.0;
          } else {
            y0 = (y0 - 1.0) / aspect + 1.0;
          }
        } else {
          y0 /= aspect;
        }
      }
      const double rad = std::sqrt(x0 * x0 + y0 * y0);
      if (rad > 1.0) return false;
      const double phi = rad == 0.0 ? 0.0 : (x0 < 0.0 ? kPi - std::asin(y0 / rad) : std::asin(y0 / rad));
      const double theta = cam.kind == CameraKind::fisheye
                               ? rad * glm::radians(cam.angle) / 2.0
                               : 1.411269 * rad - 0.09439 * std::pow(rad, 3) + 0.25674 * std::pow(rad, 5);
      if (cam.kind == CameraKind::omnimax && std::sin(phi) * std::sin(theta) < std::tan(glm::radians(135.0)) * std::cos(theta))
        return false;
      ray.dir = std::cos(phi) * std::sin(theta) * r + std::sin(phi) * std::sin(theta) * u + std::cos(theta) * d;
      break;
    }
    case CameraKind::ultra_wide_angle: {
      const double ax = x0 * glm::radians(cam.angle), ay = y0 * glm::radians(cam.angle) * (up_length / right_length);
      ray.dir = std::sin(ax) * r + std::sin(ay) * u + std::cos(ax) * std::cos(ay) * d;
      break;
    }
    case CameraKind::panoramic: {
      const double ax = (1.0 - (x0 + 0.5)) * kPi, ay = kPi * y0;
      const double ty = std::abs(kPi / 2.0 - std::abs(ay)) < 1e-10 ? (ay > 0.0 ? 2e10 : -2e10) : std::tan(ay);
      ray.dir = std::cos(ax) * cam.right + ty * cam.up + std::sin(ax) * cam.direction;
      break;
    }
    case CameraKind::spherical: {
      // Latitude about right, then longitude about up (POV's axis rotations).
      const double lat = y0 * glm::radians(cam.v_angle), lon = x0 * glm::radians(cam.h_angle);
      const Vec3 v = glm::cos(-lat) * cam.direction + glm::sin(-lat) * glm::cross(r, cam.direction) +
                     (1.0 - glm::cos(-lat)) * glm::dot(r, cam.direction) * r;
      ray.dir = glm::cos(lon) * v + glm::sin(lon) * glm::cross(u, v) + (1.0 - glm::cos(lon)) * glm::dot(u, v) * u;
      break;
    }
    case CameraKind::cylinder1:
      ray.dir = std::sin(x0 * glm::radians(cam.angle)) * r + y0 * up_length * u + std::cos(x0 * glm::radians(cam.angle)) * d;
      break;
    case CameraKind::cylinder2:
      ray.dir = x0 * right_length * r + std::sin(y0 * glm::radians(cam.angle)) * u + std::cos(y0 * glm::radians(cam.angle)) * d;
      break;
    case CameraKind::cylinder3:
      ray.dir = std::sin(x0 * glm::radians(cam.angle)) * r + std::cos(x0 * glm::radians(cam.angle)) * d;
      ray.origin = cam.location + y0 * up_length * u;
      break;
    case CameraKind::cylinder4:
      ray.dir = std::sin(y0 * glm::radians(cam.angle)) * u + std::cos(y0 * glm::radians(cam.angle)) * d;
      ray.origin = cam.location + x0 * right_length * r;
      break;
  }
  if (lens && cam.blur) {
    // The eye moves across the aperture and the ray turns back toward the point it would have
    // met on the focal plane (POV-Ray's JitterCameraRay, for every projection).
    const FocalBlur& b = *cam.blur;
    const Vec3 deflection = b.radius * (lens->x * b.x_perp - lens->y * b.y_perp);
    ray.origin = cam.location + deflection;
    ray.dir = ray.dir * b.focal_scale - deflection;
  }
  ray.dir = glm::normalize(ray.dir);
  // A camera normal bends the ray as a surface normal is bent, at the point (x0, y0, 0).
  if (cam.normal) ray.dir = glm::normalize(perturb_normal(*cam.normal, cam.normal_pool, Vec3(x0, y0, 0.0), ray.dir));
  return true;
}

}  // namespace solidray

namespace solidray {
namespace {

// POV-Ray keeps a mesh's vertices and normals in single precision.
Vec3 single(const Vec3& v) { return Vec3(glm::vec3(v)); }

// A face's corners in object space, as POV-Ray stores them, and its normal.
struct MeshCameraFace {
  Vec3 p[3];
  Vec3 normal{0.0};
  int face = 0;
};

MeshCameraFace camera_face(const MeshCameraMesh& m, int index) {
  MeshCameraFace f;
  f.face = face_at(m, index);
  Vec3 exact[3];
  for (int c = 0; c < 3; c++) {
    exact[c] = m.mesh->vertices[size_t(m.mesh->faces[size_t(f.face)].v[c])];
    f.p[c] = single(exact[c]);
  }
  // POV-Ray's face normal, from the corners as written: (p3 - p1) × (p2 - p1), normalised.
  const Vec3 n = glm::cross(exact[2] - exact[0], exact[1] - exact[0]);
  const double len = glm::length(n);
  f.normal = single(len > 0.0 ? n / len : n);
  return f;
}

// The ray from a point of a face along a direction: moved off it by location z along the
// direction, reversed when direction z < 0, then through the mesh's transform.
void finish_mesh_ray(const Camera& cam, const MeshCameraMesh& m, const Vec3& point, const Vec3& dir, Ray& ray) {
  Vec3 origin = point + cam.mesh_offset * dir;
  Vec3 d = cam.mesh_reverse ? -dir : dir;
  ray.origin = apply_point(m.transform.m, origin);
  ray.dir = glm::normalize(apply_normal(m.transform, d));
}

// Distribution 3: the first face of the first mesh whose uv triangle holds (u, v), and the point
// there by POV-Ray's barycentrics from the uvs.
bool uv_face_ray(const Camera& cam, double u, double v, Ray& ray) {
  const MeshCameraMesh& m = cam.mesh->meshes.front();
  const std::vector<int>& cell = cam.mesh_uv_cells[size_t(uv_cell(u) * 10 + uv_cell(v))];
  for (int index : cell) {
    const MeshCameraFace f = camera_face(m, index);
    const std::array<int, 3>& t = m.mesh->uv_faces[size_t(f.face)];
    const Vec2 a = m.mesh->uvs[size_t(t[0])], b = m.mesh->uvs[size_t(t[1])], c = m.mesh->uvs[size_t(t[2])];
    const double scale = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    const double w1 = ((b.x - u) * (c.y - v) - (c.x - u) * (b.y - v)) / scale;
    const double w2 = ((c.x - u) * (a.y - v) - (a.x - u) * (c.y - v)) / scale;
    const double w3 = ((a.x - u) * (b.y - v) - (b.x - u) * (a.y - v)) / scale;
    if (w1 < 0.0 || w2 < 0.0 || w3 < 0.0) continue;
    const Vec3 point = w1 * f.p[0] + w2 * f.p[1] + w3 * f.p[2];
    Vec3 dir = f.normal;
    const MeshFace& mf = m.mesh->faces[size_t(f.face)];
    if (cam.mesh->smooth && mf.n[0] != kNoNormal && mf.n[1] != kNoNormal && mf.n[2] != kNoNormal) {
      // POV-Ray's Smooth_Mesh_Normal: the unit vertex normals, interpolated over the face.
      const auto normal = [&](int c) { return single(unit_or_up(m.mesh->normals[size_t(mf.n[c])])); };
      dir = w1 * normal(0) + w2 * normal(1) + w3 * normal(2);
    }
    finish_mesh_ray(cam, m, point, dir, ray);
    return true;
  }
  return false;
}

}  // namespace

bool mesh_camera_ray(const Camera& cam, double px, double py, int width, int height, int number, Ray& ray) {
  const MeshCameraDesc& mc = *cam.mesh;
  // POV-Ray 3.7's pixel position (x + 0.5, y - 0.5 for pixel x, y), kept inside the picture.
  const double x = std::clamp(px, 0.0, width - 1.0), y = std::clamp(py - 1.0, 0.0, height - 1.0);
  const unsigned ux = unsigned(x), uy = unsigned(y), uw = unsigned(width);
  const MeshCameraMesh* mesh = nullptr;
  unsigned face = 0;
  switch (mc.distribution) {
    case 0:  // ray n from mesh n, a face per pixel
      mesh = &mc.meshes[size_t(number)];
      face = uy * uw + ux;
      break;
    case 1: {  // the meshes' faces one after the other; POV-Ray adds n · all faces for ray n
      const unsigned total = unsigned(cam.mesh_face_ends.back());
      face = uy * uw + ux + unsigned(number) * total;
      if (face >= total) return false;
      unsigned start = 0;
      for (size_t k = 0; k < mc.meshes.size(); start = unsigned(cam.mesh_face_ends[k++])) {
        if (unsigned(cam.mesh_face_ends[k]) > face) {
          mesh = &mc.meshes[k];
          face -= start;
          break;
        }
      }
      if (!mesh) return false;
      break;
    }
    case 2: {  // meshes side by side; the face index counts from the picture's left edge
      const size_t n = mc.meshes.size();
      const size_t k = size_t(x / (double(width) / double(n)));
      if (k >= n) return false;
      mesh = &mc.meshes[k];
      face = uy * (uw / unsigned(n)) + ux;
      break;
    }
    case 3:  // by the faces' uv
      return uv_face_ray(cam, (x - 0.5) / width, 1.0 - (y + 0.5) / height, ray);
  }
  if (!mesh || face >= unsigned(face_count(*mesh))) return false;
  const MeshCameraFace f = camera_face(*mesh, int(face));
  finish_mesh_ray(cam, *mesh, (f.p[0] + f.p[1] + f.p[2]) / 3.0, f.normal, ray);
  return true;
}

}  // namespace solidray
