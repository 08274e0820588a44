#include "render/media.h"
#include "render/chi_square.h"
#include "render/hash.h"

#include "render/pattern.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace solidray {
namespace {

constexpr double kEpsilon = 1e-10;         // POV-Ray's EPSILON
constexpr double kSmallTolerance = 1e-3;   // POV-Ray's SMALL_TOLERANCE
constexpr double kMaxDistance = 1e7;       // POV-Ray's MAX_DISTANCE

double greyscale(const Vec3& c) { return 0.297 * c.r + 0.589 * c.g + 0.114 * c.b; }
double colour_distance(const Vec3& a, const Vec3& b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

// POV-Ray draws its jitter and method-1 positions from a random sequence; a hash of the ray
// seeds ours, so a render does not depend on threads or tiles.
uint64_t seed_of(const MediaSegment& s) {
  uint64_t h = 0x2545f4914f6cdd1dULL;
  for (double c : {s.origin.x, s.origin.y, s.origin.z, s.dir.x, s.dir.y, s.dir.z}) {
    uint64_t bits;
    std::memcpy(&bits, &c, sizeof bits);
    h = mix64(h ^ bits);
  }
  return h;
}

// A uniform number in [0, 1).
double next_random(uint64_t& state) {
  state += 0x9e3779b97f4a7c15ULL;
  return double(mix64(state) >> 11) * (1.0 / 9007199254740992.0);
}

// POV-Ray's phase functions (ComputeMediaScatteringAttenuation), normalised so that the
// isotropic one is 1; `alpha` is the cosine between the view ray and the direction to the light.
double phase(const MediaDesc& m, double alpha) {
  switch (m.type) {
    case ScatteringType::isotropic: return 1.0;
    case ScatteringType::rayleigh: return 0.799372013 * (1.0 + alpha * alpha);
    case ScatteringType::mie_hazy: return 0.576655375 * (1.0 + 9.0 * std::pow(0.5 * (1.0 + alpha), 8.0));
    case ScatteringType::mie_murky: return 0.495714547 * (1.0 + 50.0 * std::pow(0.5 * (1.0 + alpha), 32.0));
    case ScatteringType::henyey_greenstein: {
      const double g = m.eccentricity;
      return (1.0 - g * g) / std::pow(1.0 + g * g - 2.0 * g * alpha, 1.5);
    }
  }
  return 1.0;
}

// The part [t1, t2] of the ray inside a spotlight's cone (POV's ComputeSpotLightInterval): a
// quadratic in t for the cone of half-angle `falloff`; false when the ray misses it.
bool spot_interval(const MediaSegment& ray, const LightDesc& light, double& d1, double& d2) {
  const Vec3 axis = glm::normalize(light.point_at - light.position);
  const double cos_falloff = std::cos(glm::radians(light.falloff));
  const double m = 1.0 / (cos_falloff * cos_falloff);
  const Vec3 v1 = ray.origin - light.position;
  const double k1 = glm::dot(ray.dir, axis), k2 = glm::dot(v1, axis), l = glm::length(v1);
  const bool eye_in_cone = l > kEpsilon && k2 / l >= cos_falloff;
  if (k1 <= 0.0 && k2 < 0.0) return false;
  const double k3 = glm::dot(v1, ray.dir), k4 = glm::dot(v1, v1);
  const double a = 1.0 - k1 * k1 * m, b = k3 - k1 * k2 * m, c = k4 - k2 * k2 * m;
  if (a == 0.0) {
    if (!eye_in_cone) return false;
    d1 = 0.0;
    d2 = -c / b;
    return true;
  }
  double d = b * b - a * c;
  if (d > kEpsilon) {
    d = std::sqrt(d);
    double t1 = (-b + d) / a, t2 = (-b - d) / a;
    if (t1 > t2) std::swap(t1, t2);
    const double l1 = k2 + t1 * k1, l2 = k2 + t2 * k1;  // along the axis: in front of the light?
    if (l1 <= 0.0 && l2 <= 0.0) return false;
    if (l1 <= 0.0) {
      if (eye_in_cone) t1 = 0.0, t2 = t2 > 0.0 ? t2 : kMaxDistance;
      else t1 = t2, t2 = kMaxDistance;
    } else if (l2 <= 0.0) {
      if (eye_in_cone) t2 = t1, t1 = 0.0;
      else t2 = kMaxDistance;
    }
    d1 = t1;
    d2 = t2;
    return true;
  }
  if (d > -kEpsilon) {
    if (eye_in_cone) d1 = 0.0, d2 = -b / a;
    else d1 = -b / a, d2 = kMaxDistance;
    return true;
  }
  return false;
}

// The part of the ray inside a cylinder light's beam of radius `falloff` (POV's
// ComputeCylinderLightInterval).
bool cylinder_interval(const MediaSegment& ray, const LightDesc& light, double& d1, double& d2) {
  const Vec3 axis = glm::normalize(light.point_at - light.position);
  const Vec3 v1 = ray.origin - light.position;
  const double k1 = glm::dot(ray.dir, axis), k2 = glm::dot(v1, axis);
  if (k1 <= 0.0 && k2 < 0.0) return false;
  const double a = 1.0 - k1 * k1;
  if (a == 0.0) return false;
  const double k3 = glm::dot(v1, ray.dir), k4 = glm::dot(v1, v1);
  const double b = k3 - k1 * k2, c = k4 - k2 * k2 - light.falloff * light.falloff;
  double d = b * b - a * c;
  if (d <= kEpsilon) return false;
  d = std::sqrt(d);
  double t1 = (-b + d) / a, t2 = (-b - d) / a;
  if (t1 > t2) std::swap(t1, t2);
  const double l1 = k2 + t1 * k1, l2 = k2 + t2 * k1;
  if (l1 <= 0.0 && l2 <= 0.0) return false;
  if (l1 <= 0.0) t1 = 0.0;
  else if (l2 <= 0.0) t2 = (kMaxDistance - k2) / k1;
  d1 = t1;
  d2 = t2;
  return true;
}

// The lights that interact with media and the stretch of the segment each lights
// (ComputeMediaLightInterval), merged into alternating unlit and lit intervals.
void light_intervals(const MediaSegment& seg, const SceneDesc& scene, MediaScratch& s) {
  s.lights.clear();
  s.light_s0.clear();
  s.light_s1.clear();
  s.lit.clear();
  if (!seg.shadow) {
    for (int i = 0; i < int(scene.lights.size()); i++) {
      const LightDesc& light = scene.lights[i];
      // Only global lights reach media: POV-Ray keeps a light_group's lights off its scene list.
      // Fill (shadowless) lights light no media either: POV-Ray gives them no lit interval.
      if (!light.media_interaction || light.group != 0 || light.shadowless) continue;
      double t1 = 0.0, t2 = seg.depth;
      bool insert = true;
      if (light.kind == LightKind::spotlight) insert = spot_interval(seg, light, t1, t2);
      else if (light.kind == LightKind::cylinder) insert = cylinder_interval(seg, light, t1, t2);
      if (light.kind != LightKind::point) insert = insert && t1 < seg.depth && t2 > kSmallTolerance;
      if (!insert) continue;
      s.lights.push_back(i);
      s.light_s0.push_back(std::max(t1, 0.0));
      s.light_s1.push_back(std::min(t2, seg.depth));
    }
  }
  if (s.lights.empty()) {
    s.lit.push_back({false, 0.0, seg.depth});
    return;
  }
  // POV-Ray 3.7 sorts the starts and the ends separately and merges overlapping stretches.
  s.sorted_s0 = s.light_s0;
  s.sorted_s1 = s.light_s1;
  std::sort(s.sorted_s0.begin(), s.sorted_s0.end());
  std::sort(s.sorted_s1.begin(), s.sorted_s1.end());
  if (s.sorted_s0[0] > 0.0) s.lit.push_back({false, 0.0, s.sorted_s0[0]});
  s.lit.push_back({true, s.sorted_s0[0], s.sorted_s1[0]});
  for (size_t i = 1; i < s.sorted_s0.size(); i++) {
    if (s.sorted_s0[i] > s.lit.back().s1) {
      const double gap = s.lit.back().s1;
      s.lit.push_back({false, gap, s.sorted_s0[i]});
      s.lit.push_back({true, s.sorted_s0[i], s.sorted_s1[i]});
    } else if (s.sorted_s1[i] > s.lit.back().s1) {
      s.lit.back().s1 = s.sorted_s1[i];
    }
  }
  if (s.lit.back().s1 < seg.depth) s.lit.push_back({false, s.lit.back().s1, seg.depth});
}

// Splits the lit/unlit stretches into sampling intervals (ComputeMediaSampleInterval): one for
// a constant medium nobody lights, uniform pieces for one stretch, otherwise pieces shared out
// by `ratio` between lit and unlit stretches.
void sample_intervals(const MediaDesc& im, MediaScratch& s, double depth) {
  s.intervals.clear();
  const size_t count = std::max(size_t(im.intervals), s.lit.size());
  auto add = [&](const MediaScratch::Lit& l, size_t n) {
    const double delta = (l.s1 - l.s0) / double(n);
    for (size_t j = 0; j < n; j++) {
      MediaInterval iv;
      iv.lit = l.lit;
      iv.s0 = l.s0 + delta * double(j);
      iv.s1 = l.s0 + delta * double(j + 1);
      iv.ds = delta;
      s.intervals.push_back(iv);
    }
  };
  if (s.lit.size() == 1) {
    add(s.lit[0], !s.lit[0].lit && im.density.empty() ? 1 : count);
  } else {
    double sum = 0.0;
    for (const MediaScratch::Lit& l : s.lit) sum += l.lit ? im.ratio : 1.0 - im.ratio;
    long long remaining = (long long)count;
    for (size_t i = 0; i < s.lit.size(); i++) {
      const double weight = s.lit[i].lit ? im.ratio : 1.0 - im.ratio;
      long long n = (long long)(size_t(weight / sum * double(count))) + 1;
      const long long r = remaining - (long long)s.lit.size() + (long long)i + 1;
      if (r >= 0 && n > r) n = r;
      add(s.lit[i], size_t(std::max(n, 0LL)));
      remaining -= n;
    }
  }
  if (s.intervals.empty()) return;
  if (s.intervals.front().s0 > 0.0) {
    MediaInterval iv;
    iv.s1 = iv.ds = s.intervals.front().s0;
    s.intervals.insert(s.intervals.begin(), iv);
  }
  if (s.intervals.back().s1 < depth) {
    MediaInterval iv;
    iv.s0 = s.intervals.back().s1;
    iv.s1 = depth;
    iv.ds = depth - iv.s0;
    s.intervals.push_back(iv);
  }
}

// One evaluation of the media: the sampling state shared by every sample of the segment.
struct Sampler {
  const std::vector<const MediaDesc*>& media;
  const MediaSegment& seg;
  const SceneDesc& scene;
  MediaLights* lights;
  MediaScratch& s;
  bool use_scattering;

  // One sample at fraction d0 of interval iv (ComputeOneMediaSample). Method 3 returns the
  // sample's emission and optical depth over the whole interval; methods 1 and 2 add them to the
  // interval's sums, the emission attenuated over the distance into the interval.
  void sample(MediaInterval& iv, double d0, int method, Vec3& emission_out, Vec3& depth_out) {
    const double into = d0 * iv.ds;
    const double t = iv.s0 + into;
    const Vec3 p = seg.origin + seg.dir * t;
    Vec3 extinction(0.0), emission(0.0), scattering(0.0);
    for (const MediaDesc* m : media) {
      Vec3 density(1.0);
      for (const PigmentDesc& d : m->density)
        density *= d.pattern.kind == PatternKind::solid ? d.color.rgb : evaluate_pigment(d, scene.pigment_pool, p).rgb;
      extinction += density * media_extinction(*m);
      if (!seg.shadow) {
        emission += density * m->emission;
        scattering += density * m->scattering;
      }
    }
    depth_out = extinction * iv.ds;
    if (method != 3) iv.od += depth_out;
    if (!seg.shadow && use_scattering && iv.lit && lights) {
      for (size_t i = 0; i < s.lights.size(); i++) {
        if (t < s.light_s0[i] || t > s.light_s1[i]) continue;
        Vec3 to_light, colour;
        if (!lights->light_at(s.lights[i], p, to_light, colour)) continue;
        const double alpha = glm::dot(to_light, seg.dir);
        double k = 0.0;
        for (const MediaDesc* m : media) k += phase(*m, alpha);
        k /= double(media.size());
        emission += k * scattering * colour;
      }
    }
    if (method == 3) emission *= iv.ds;
    else emission *= iv.ds * glm::exp(-extinction * into);
    emission_out = emission;
    if (method != 3) {
      iv.te += emission;
      iv.te2 += emission * emission;
    }
    iv.samples++;
  }

  // POV's ComputeOneMediaSampleRecursive: the midpoint of [d1, d3] is sampled; each half whose
  // end colours differ by more than the threshold is split again, down to `depth` levels; the
  // points are averaged with POV-Ray's weights (1:1:1 at the bottom, 2:1 and 1:2 for halves).
  void recurse(MediaInterval& iv, double d1, double d3, const Vec3& c1, const Vec3& c3, const Vec3& od1,
               const Vec3& od3, int depth, double jitter, double threshold, Vec3& result, Vec3& od_result) {
    const double d2 = 0.5 * (d1 + d3);
    const double at = d2 + jitter * (d3 - d1) * (next_random(s.random) - 0.5);
    Vec3 c2, od2;
    sample(iv, at, 3, c2, od2);
    if (depth <= 0) {
      result = (c1 + c2 + c3) / 3.0;
      od_result = (od1 + od2 + od3) / 3.0;
      return;
    }
    Vec3 r2, o2;
    if (colour_distance(c1, c2) > threshold) {
      recurse(iv, d1, d2, c1, c2, od1, od2, depth - 1, jitter, threshold, r2, o2);
      result = r2 / 2.0;
      od_result = o2 / 2.0;
    } else {
      result = c1 / 3.0 + c2 / 6.0;
      od_result = od1 / 3.0 + od2 / 6.0;
    }
    if (colour_distance(c2, c3) > threshold) {
      recurse(iv, d2, d3, c2, c3, od2, od3, depth - 1, jitter, threshold, r2, o2);
      result += r2 / 2.0;
      od_result += o2 / 2.0;
    } else {
      result += c2 / 6.0 + c3 / 3.0;
      od_result += od2 / 6.0 + od3 / 3.0;
    }
  }

  // Method 3 (ComputeMediaAdaptiveSampling): samples/2 + 1 (at least 2) sub-intervals spaced
  // 1/(count+1) apart from the interval's start (so the last ends short of its end, as in
  // POV-Ray), each refined recursively and attenuated by the optical depth before it.
  void adaptive(const MediaDesc& im, double threshold) {
    for (MediaInterval& iv : s.intervals) {
      const int count = std::max(2, int(im.min_samples / 2.0) + 1);
      const double dd = 1.0 / double(count + 1);
      double d0 = 0.0;
      Vec3 c0, od0, c1, od1, result, od_result;
      sample(iv, d0 + dd * im.jitter * (next_random(s.random) - 0.5), 3, c0, od0);
      iv.te = iv.od = Vec3(0.0);
      d0 += dd;
      for (int j = 1; j <= count; j++, d0 += dd) {
        sample(iv, d0 + dd * im.jitter * (next_random(s.random) - 0.5), 3, c1, od1);
        recurse(iv, d0 - dd, d0, c0, c1, od0, od1, im.aa_level - 1, im.jitter, threshold, result, od_result);
        iv.te += result * glm::exp(-iv.od * (1.0 / double(count)));
        c0 = c1;
        iv.od += od_result;
        od0 = od1;
      }
      iv.samples = count;
    }
  }

  // Methods 1 and 2 (ComputeMediaRegularSampling): `samples` random (1) or stratified and
  // jittered (2) samples per interval, then more random ones while the variance of the
  // emission is above the confidence test's threshold, up to the maximum.
  void regular(const MediaDesc& im, bool constant_shadow) {
    const int n = im.min_samples;
    for (MediaInterval& iv : s.intervals) {
      for (int j = 0; j < n; j++) {
        Vec3 c, od;
        if (im.method == 2) sample(iv, (j + 0.5) / n + next_random(s.random) * im.jitter / n, 2, c, od);
        else sample(iv, next_random(s.random), 1, c, od);
        if (constant_shadow) break;  // every sample of a constant medium is the same
      }
    }
    if (seg.shadow || im.max_samples <= n) return;
    if (s.threshold_media != &im) {
      s.thresholds = media_sample_thresholds(im);
      s.threshold_media = &im;
    }
    for (MediaInterval& iv : s.intervals) {
      if (iv.samples >= im.max_samples) continue;
      auto over = [&] {
        const double k = 1.0 / double(iv.samples);
        const Vec3 va = (iv.te2 * k - (iv.te * k) * (iv.te * k)) * k;
        const double limit = s.thresholds[size_t(std::min(iv.samples, im.max_samples) - 1)];
        return va.r >= limit || va.g >= limit || va.b >= limit;
      };
      while (over()) {
        Vec3 c, od;
        sample(iv, next_random(s.random), 1, c, od);
        if (iv.samples > im.max_samples) break;
      }
    }
  }
};

// POV-Ray's cubic through four samples (Catmull-Rom), in single precision as POV-Ray has it.
float cubic4(float t, float fa, float fb, float fc, float fd) {
  const float b = (fc - fa) * 0.5f, d = (fd - fb) * 0.5f;
  const float e = 2.0f * (fb - fc) + b + d, f = -3.0f * (fb - fc) - 2.0f * b - d;
  return ((e * t + f) * t + b) * t + fb;
}

// The wrapped grid index POV-Ray uses for tricubic neighbours; its index arithmetic is
// unsigned, so "one before 0" wraps to 2^64 - 1 before the modulo, not to the last cell.
size_t wrap_index(size_t i, size_t n) { return i % n; }

// A shadow ray through media whose densities are all constant, in closed form: what the regular
// sampling computes for it (one sample per interval, each interval's optical depth summed in
// order, no emission), without the interval lists. False (nothing done) where that sampling
// could differ: negative extinction, whose zero emission times an infinite factor is NaN there.
bool constant_shadow_depth(const std::vector<const MediaDesc*>& media, const MediaDesc& im, double depth,
                           Vec3& optical_depth) {
  Vec3 extinction(0.0);
  for (const MediaDesc* m : media) {
    Vec3 density(1.0);
    for (const PigmentDesc& d : m->density) density *= d.color.rgb;
    extinction += density * media_extinction(*m);
  }
  if (extinction.r < 0.0 || extinction.g < 0.0 || extinction.b < 0.0) return false;
  // As sample_intervals splits the one unlit stretch [0, depth], with the remainder that
  // rounding leaves after the last interval as one more.
  const size_t count = im.density.empty() ? 1 : std::max(size_t(std::max(im.intervals, 0)), size_t(1));
  const double delta = depth / double(count);
  optical_depth = Vec3(0.0);
  for (size_t j = 0; j < count; j++) optical_depth += Vec3(0.0) + extinction * delta;
  const double end = 0.0 + delta * double(count);
  if (end < depth) optical_depth += Vec3(0.0) + extinction * (depth - end);
  return true;
}

}  // namespace

double density_file_value(const DensityFile& f, int interpolate, const Vec3& p) {
  if (f.nx == 0 || f.ny == 0 || f.nz == 0) return 0.0;
  if (p.x < 0.0 || p.x >= 1.0 || p.y < 0.0 || p.y >= 1.0 || p.z < 0.0 || p.z >= 1.0) return 0.0;
  auto at = [&](size_t x, size_t y, size_t z) { return f.values[(z * f.ny + y) * f.nx + x]; };
  double xx = p.x * double(f.nx), yy = p.y * double(f.ny), zz = p.z * double(f.nz);
  const size_t x1 = size_t(xx), y1 = size_t(yy), z1 = size_t(zz);
  double density = 0.0;
  switch (interpolate % 10) {
    case 0:
      density = (x1 < f.nx && y1 < f.ny && z1 < f.nz) ? at(x1, y1, z1) : 0.0;
      break;
    case 1: {
      const size_t x2 = (x1 + 1) % f.nx, y2 = (y1 + 1) % f.ny, z2 = (z1 + 1) % f.nz;
      xx -= std::floor(xx), yy -= std::floor(yy), zz -= std::floor(zz);
      const double xi = 1.0 - xx, yi = 1.0 - yy;
      density = ((at(x1, y1, z1) * xi + at(x2, y1, z1) * xx) * yi + (at(x1, y2, z1) * xi + at(x2, y2, z1) * xx) * yy) *
                    (1.0 - zz) +
                ((at(x1, y1, z2) * xi + at(x2, y1, z2) * xx) * yi + (at(x1, y2, z2) * xi + at(x2, y2, z2) * xx) * yy) * zz;
      break;
    }
    default: {
      xx -= std::floor(xx), yy -= std::floor(yy), zz -= std::floor(zz);
      size_t k[4];
      for (size_t i = 0; i < 4; i++) k[i] = wrap_index(z1 + i - 1, f.nz);
      float plane[4][4];
      for (size_t i = 0; i < 4; i++) {
        const size_t ii = wrap_index(i + x1 - 1, f.nx);
        for (size_t j = 0; j < 4; j++) {
          const size_t jj = wrap_index(j + y1 - 1, f.ny);
          plane[i][j] = cubic4(float(zz), float(at(ii, jj, k[0])), float(at(ii, jj, k[1])), float(at(ii, jj, k[2])),
                               float(at(ii, jj, k[3])));
        }
      }
      float row[4];
      for (size_t i = 0; i < 4; i++) row[i] = cubic4(float(yy), plane[i][0], plane[i][1], plane[i][2], plane[i][3]);
      density = cubic4(float(xx), row[0], row[1], row[2], row[3]);
      break;
    }
  }
  return std::max(density, 0.0);
}

std::vector<double> media_sample_thresholds(const MediaDesc& m) {
  std::vector<double> t(size_t(std::max(m.max_samples, 1)), 0.0);
  if (m.max_samples <= 1) return t;
  double scale = inverse_chi_square_complement(double(m.max_samples - 1), m.confidence);
  scale = scale > 0.0 ? m.variance / scale : m.variance * kEpsilon;
  for (int i = 0; i < m.max_samples; i++) t[size_t(i)] = scale * inverse_chi_square_complement(double(i + 1), m.confidence);
  return t;
}

Vec3 apply_media(const std::vector<const MediaDesc*>& media, const MediaSegment& seg, const SceneDesc& scene,
                 MediaLights* lights, MediaScratch& s, const Vec3& colour, double& transmittance) {
  if (media.empty()) return colour;
  // The medium with the most intervals sets the sampling; the smallest aa_threshold counts.
  const MediaDesc* im = media.front();
  double threshold = 1e300;
  bool use_extinction = false, use_scattering = false, constant_shadow = seg.shadow;
  for (const MediaDesc* m : media) {
    if (m->intervals > im->intervals) im = m;
    threshold = std::min(threshold, m->aa_threshold);
    use_extinction = use_extinction || m->absorption != Vec3(0.0) || m->scattering != Vec3(0.0);
    use_scattering = use_scattering || m->scattering != Vec3(0.0);
    for (const PigmentDesc& d : m->density) constant_shadow = constant_shadow && d.pattern.kind == PatternKind::solid;
  }
  if (seg.shadow && !use_extinction) return colour;
  Vec3 optical_depth;
  if (constant_shadow && constant_shadow_depth(media, *im, seg.depth, optical_depth)) {
    const Vec3 attenuation = glm::exp(-optical_depth);
    transmittance *= greyscale(attenuation);
    return colour * attenuation + Vec3(0.0);
  }
  s.random = seed_of(seg);
  light_intervals(seg, scene, s);
  sample_intervals(*im, s, seg.depth);
  Sampler sampler{media, seg, scene, lights, s, use_scattering};
  if (im->method == 3 && !constant_shadow) sampler.adaptive(*im, threshold);
  else sampler.regular(*im, constant_shadow);
  // ComputeMediaColour: each interval's mean emission, dimmed by the depth in front of it.
  Vec3 depth(0.0), added(0.0);
  for (const MediaInterval& iv : s.intervals) {
    const double k = 1.0 / double(std::max(iv.samples, 1));
    added += iv.te * k * glm::exp(-depth);
    depth += iv.od * k;
  }
  const Vec3 attenuation = glm::exp(-depth);
  transmittance *= greyscale(attenuation);
  return colour * attenuation + added;
}

}  // namespace solidray
