#include "render/image_map.h"

#include <cmath>

namespace solidray {

namespace {

constexpr double kEpsilon = 1e-10;  // POV-Ray's EPSILON, added to image coordinates
constexpr double kTwoPi = 2.0 * M_PI;

// POV-Ray's wrap(): v into [0, n), for negative values too.
double wrap(double v, double n) {
  double t = std::fmod(v, n);
  if (t < 0.0) t += n;
  if (t >= n) t = 0.0;
  return t;
}

// The angle of (x, z) from +x about y, in [0, 2pi), POV-Ray's way (acos, z sign).
double angle_xz(double x, double z, double len) {
  if (z == 0.0) return x > 0 ? 0.0 : M_PI;
  const double theta = std::acos(x / len);
  return z < 0.0 ? kTwoPi - theta : theta;
}

// The projections (POV-Ray's planar/spherical/cylindrical/torus_image_map) onto image
// coordinates before offsets and wrapping; false where the point does not map.
bool project(const ImageMapDesc& m, const Vec3& p, double& u, double& v) {
  switch (m.map_type) {
    case ImageMapType::planar:
      // POV's gradient <1,-1,0>: x runs along the width, y up the height.
      if (m.once && (p.x < 0.0 || p.x > 1.0 || p.y < 0.0 || p.y > 1.0)) return false;
      u = std::fmod(p.x * m.width, m.width);
      v = std::fmod(p.y * m.height, m.height);
      return true;
    case ImageMapType::spherical: {
      const double len = glm::length(p);
      if (len == 0.0) return false;
      const Vec3 q = p / len;
      const double phi = 0.5 + std::asin(q.y) / M_PI;
      const double lxz = std::sqrt(q.x * q.x + q.z * q.z);
      const double theta = lxz == 0.0 ? 0.0 : angle_xz(q.x, q.z, lxz) / kTwoPi;
      u = theta * m.width;
      v = phi * m.height;
      return true;
    }
    case ImageMapType::cylindrical: {
      if (m.once && (p.y < 0.0 || p.y > 1.0)) return false;
      v = std::fmod(p.y * m.height, m.height);
      const double len = glm::length(p);
      if (len == 0.0) return false;
      const double x = p.x / len, z = p.z / len;
      const double lxz = std::sqrt(x * x + z * z);
      if (lxz == 0.0) return false;
      u = angle_xz(x, z, lxz) / kTwoPi * m.width;
      return true;
    }
    case ImageMapType::torus: {
      const double len = std::sqrt(p.x * p.x + p.z * p.z);
      if (len == 0.0) return false;
      const double theta = -angle_xz(p.x, p.z, len);
      const double x = len - 1.0;  // the major radius is 1 (POV's Gradient[X])
      const double l2 = std::sqrt(x * x + p.y * p.y);
      double phi = std::acos(-x / l2);
      if (p.y > 0.0) phi = kTwoPi - phi;
      u = -theta / kTwoPi * m.width;
      v = phi / kTwoPi * m.height;
      return true;
    }
  }
  return false;
}

// POV-Ray's map_pos: image coordinates (x right, y down) in [0, w) x [0, h); false outside a
// `once` image or where the projection fails.
bool map_pos(const ImageMapDesc& m, const Vec3& p, double& x, double& y) {
  x = 0.0;
  y = 0.0;
  if (!project(m, p, x, y)) return false;
  const double w = m.image->width, h = m.image->height;
  x += m.offset_u + kEpsilon;
  y += m.offset_v + kEpsilon;
  if (m.once && (x >= w || y >= h || x < 0.0 || y < 0.0)) return false;
  x = wrap(x, w);
  y = wrap(-y, h);  // images are stored top row first
  return true;
}

// A pixel's colour (and palette index, -1 for none) as POV-Ray's no_interpolation fetches it:
// wrapped, or clamped to the edge for `once` images.
Color pixel_at(const ImageMapDesc& m, double x, double y, int& index) {
  const DecodedImage& img = *m.image;
  int ix, iy;
  if (m.once) {
    ix = x < 0.0 ? 0 : x >= img.width ? img.width - 1 : int(x);
    iy = y < 0.0 ? 0 : y >= img.height ? img.height - 1 : int(y);
  } else {
    ix = int(wrap(x, img.width));
    iy = int(wrap(y, img.height));
  }
  const size_t at = size_t(iy) * img.width + ix;
  if (img.indexed) {
    index = img.indices[at];
    const PaletteEntry& e = m.palette[index];
    return Color{Vec3(e.r, e.g, e.b), e.filter, e.transmit};
  }
  index = -1;
  const float* px = &img.rgba[4 * at];
  // Transmit from alpha, then `filter all` / `transmit all` on top.
  const float transmit = (img.has_alpha ? 1.0f - px[3] : 0.0f) + float(m.all_transmit);
  const float filter = float(m.all_filter);
  return Color{Vec3(px[0], px[1], px[2]), filter, transmit};
}

// Accumulates weight × the pixel at (x, y) into sum (colour and index).
void add_pixel(const ImageMapDesc& m, double x, double y, double weight, Color& sum, double& index_sum) {
  int index = -1;
  const Color c = pixel_at(m, x, y, index);
  sum.rgb += weight * c.rgb;
  sum.filter += weight * c.filter;
  sum.transmit += weight * c.transmit;
  index_sum += weight * index;
}

// POV-Ray's cubic weights for the four samples around x.
void cubic_weights(double x, double w[4]) {
  const double p = x - int(x), q = 1 - p;
  w[0] = -0.5 * p * q * q;
  w[1] = 0.5 * q * (q * (3 * p + 1) + 1);
  w[2] = 0.5 * p * (p * (3 * q + 1) + 1);
  w[3] = -0.5 * q * p * p;
}

// POV-Ray's image_colour_at: the colour at image coordinates with the image's interpolation.
Color colour_at(const ImageMapDesc& m, double x, double y, int& index) {
  if (m.interpolate == ImageInterpolation::none) return pixel_at(m, x, y, index);
  x += 0.5;
  y += 0.5;
  const int ix = int(x), iy = int(y);
  Color sum{Vec3(0.0), 0.0, 0.0};
  double index_sum = 0.0;
  if (m.interpolate == ImageInterpolation::bicubic) {
    double wx[4], wy[4];
    cubic_weights(x, wx);
    cubic_weights(y, wy);
    for (int i = 0; i < 4; i++)
      for (int j = 0; j < 4; j++) add_pixel(m, ix + i - 2, iy + j - 2, wx[i] * wy[j], sum, index_sum);
  } else {
    const double p = x - ix, q = y - iy;
    double f[4];
    if (m.interpolate == ImageInterpolation::bilinear) {
      f[0] = p * q;
      f[1] = (1 - p) * q;
      f[2] = p * (1 - q);
      f[3] = (1 - p) * (1 - q);
    } else {
      // Normalised distance: inverse squared distances to the four corners.
      const double w[4] = {1.0 / ((1 - p) * (1 - p) + (1 - q) * (1 - q)), 1.0 / (p * p + (1 - q) * (1 - q)),
                           1.0 / ((1 - p) * (1 - p) + q * q), 1.0 / (p * p + q * q)};
      const double total = w[0] + w[1] + w[2] + w[3];
      for (int i = 0; i < 4; i++) f[i] = w[i] / total;
    }
    add_pixel(m, ix, iy, f[0], sum, index_sum);
    add_pixel(m, ix - 1, iy, f[1], sum, index_sum);
    add_pixel(m, ix, iy - 1, f[2], sum, index_sum);
    add_pixel(m, ix - 1, iy - 1, f[3], sum, index_sum);
  }
  // POV interpolates in double precision and stores the result in single precision.
  for (int c = 0; c < 3; c++) sum.rgb[c] = double(float(sum.rgb[c]));
  sum.filter = double(float(sum.filter));
  sum.transmit = double(float(sum.transmit));
  index = int(index_sum);
  return sum;
}

// POV-Ray's greyscale weights.
double grey(const Color& c) { return 0.297 * c.rgb.r + 0.589 * c.rgb.g + 0.114 * c.rgb.b; }

}  // namespace

Color image_map_color(const ImageMapDesc& m, const Vec3& p) {
  double x, y;
  if (!map_pos(m, p, x, y)) return Color{Vec3(1.0), 0.0, 1.0};
  int index = -1;
  return colour_at(m, x, y, index);
}

double image_pattern_value(const ImageMapDesc& m, const Vec3& p) {
  double x, y;
  if (!map_pos(m, p, x, y)) return 0.0;
  int index = -1;
  const Color c = colour_at(m, x, y, index);
  if (m.use == ImageUse::material) {
    // material_map: the palette index, else red × 255; numbers past the count wrap (POV-Ray).
    int number = index == -1 ? int(c.rgb.r * 255.0) : index;
    if (m.material_count > 0 && number > m.material_count) number %= m.material_count;
    return double(number);
  }
  // POV-Ray tests its `Use` field for non-zero before the index, and image_pattern's use_index
  // sets it to a non-zero value too: the palette index is never the value, the colour is.
  const double v = m.use == ImageUse::alpha ? (m.image->has_alpha ? c.transmit : c.rgb.r) : grey(c);
  return v < 0.0 ? 0.0 : v > 1.0 ? 1.0 : v;
}

Vec3 bump_map_normal(const ImageMapDesc& m, double amount, const Vec3& p, const Vec3& normal) {
  double x, y;
  if (!map_pos(m, p, x, y)) return normal;
  const double w = m.image->width, h = m.image->height;
  int i1 = -1, i2 = -1, i3 = -1;
  const Color c1 = colour_at(m, x, y, i1);
  // Two more samples: one pixel left and down, and one pixel right of that.
  x -= 1.0;
  y += 1.0;
  if (x < 0.0) x += w; else if (x >= w) x -= w;
  if (y < 0.0) y += h; else if (y >= h) y -= h;
  const Color c2 = colour_at(m, x, y, i2);
  x += 2.0;
  if (x < 0.0) x += w; else if (x >= w) x -= w;
  const Color c3 = colour_at(m, x, y, i3);
  const bool by_colour = m.use != ImageUse::index || i1 == -1 || i2 == -1 || i3 == -1;
  const Vec3 p1(0.0, amount * (by_colour ? grey(c1) : i1), 0.0);
  const Vec3 p2(-1.0, amount * (by_colour ? grey(c2) : i2), 1.0);
  const Vec3 p3(1.0, amount * (by_colour ? grey(c3) : i3), 1.0);
  const Vec3 bump = glm::normalize(glm::cross(p3 - p2, p1 - p2));
  // A frame around the normal: x' = n × y, z' = x' × n.
  Vec3 yp = normal, xp = glm::cross(yp, Vec3(0.0, 1.0, 0.0));
  double len = glm::length(xp);
  if (len < kEpsilon) {
    yp = std::fabs(normal.y - 1.0) < kEpsilon ? Vec3(0.0, 1.0, 0.0) : Vec3(0.0, -1.0, 0.0);
    xp = Vec3(1.0, 0.0, 0.0);
    len = 1.0;
  }
  xp /= len;
  const Vec3 zp = glm::normalize(glm::cross(xp, yp));
  return xp * bump.x + yp * bump.y - zp * bump.z;
}

bool image_map_has_filter(const ImageMapDesc& m) {
  if (m.once || m.all_filter != 0.0 || m.all_transmit != 0.0) return true;
  const DecodedImage& img = *m.image;
  if (img.indexed) {
    for (const PaletteEntry& e : m.palette)
      if (e.filter != 0.0f || e.transmit > 0.0f) return true;
    return false;
  }
  if (!img.has_alpha) return false;
  for (size_t i = 3; i < img.rgba.size(); i += 4)
    if (img.rgba[i] < 1.0f) return true;
  return false;
}

}  // namespace solidray
