// The renderer's side of functions that call patterns, pigments and noise: each is a small
// FnExternal holding its description and calling render/pattern.cpp or render/noise.cpp.
#include "render/function_patterns.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <vector>

#include "func/function.h"
#include "render/noise.h"
#include "render/pattern.h"

namespace solidray {

namespace {

// POV-Ray's function of a pattern: the pattern's value (with its wave and frequency), wrapped to
// [0, 1) above 1 as its function pattern does.
struct PatternExternal : FnExternal {
  PatternDesc pattern;
  explicit PatternExternal(PatternDesc p) : pattern(std::move(p)) {}
  void evaluate(double x, double y, double z, double out[5]) const override {
    const double v = pattern_value(pattern, Vec3(x, y, z));
    out[0] = out[1] = out[2] = v;
    out[3] = out[4] = 0.0;
  }
};

struct PigmentExternal : FnExternal {
  PigmentDesc pigment;
  std::vector<PigmentDesc> pool;
  PigmentExternal(PigmentDesc p, std::vector<PigmentDesc> q) : pigment(std::move(p)), pool(std::move(q)) {}
  void evaluate(double x, double y, double z, double out[5]) const override {
    const Color c = evaluate_pigment(pigment, pool, Vec3(x, y, z));
    out[0] = c.rgb.x;
    out[1] = c.rgb.y;
    out[2] = c.rgb.z;
    out[3] = c.filter;
    out[4] = c.transmit;
  }
};

struct NoiseExternal : FnExternal {
  int generator = 2;
  explicit NoiseExternal(int g) : generator(g) {}
  void evaluate(double x, double y, double z, double out[5]) const override {
    out[0] = out[1] = out[2] = noise(Vec3(x, y, z), generator);
    out[3] = out[4] = 0.0;
  }
};

// The noise generator an argument names, as POV-Ray takes it: the whole part's two low bits
// (0 acts as 1, the original generator).
int generator_of(double g) {
  const double whole = std::trunc(std::clamp(g, -1e9, 1e9));
  return static_cast<int>(whole) & 3;
}

// At most this many octaves in the noise sums, so that a huge count cannot hang the render
// (POV-Ray loops as many times as it is told).
constexpr double kMaxOctaves = 1000;

// POV-Ray's f_hetero_mf: args H, lacunarity, octaves, offset, T, generator after x, y, z. Each
// octave adds noise scaled by lacunarity^(-H i), times the signal so far to the power T.
double hetero_mf(const double* a) {
  const double h = a[3], lacunarity = a[4], octaves = std::min(a[5], kMaxOctaves), offset = a[6];
  const int power = static_cast<int>(std::clamp(a[7], -1.0, kMaxOctaves));
  const int gen = generator_of(a[8]);
  Vec3 p(a[0], a[1], a[2]);
  double signal = (noise(p, gen) * 2.0 - 1.0) + offset;
  p *= lacunarity;
  const double step = std::pow(lacunarity, -h);
  double weight = step;
  for (int i = 1; i < octaves; i++) {
    double inc = ((noise(p, gen) * 2.0 - 1.0) + offset) * weight;
    for (int k = power; k > 0; k--) inc *= signal;
    signal += inc;
    p *= lacunarity;
    weight *= step;
  }
  const double rest = octaves - std::trunc(octaves);
  if (rest != 0.0) signal += rest * ((noise(p, gen) * 2.0 - 1.0) + offset) * weight * signal;
  return signal;
}

// POV-Ray's f_ridge: args lambda, octaves, omega, offset, ridge, generator. Octave i samples at
// p * lambda^(i-1) and weighs omega^(i-1); a fractional octave count weighs the last one by the
// fraction; the sum is normalised by the weights.
double ridge(const double* a) {
  const double lambda = a[3], octaves_f = std::min(a[4], kMaxOctaves), omega = a[5], offset = a[6], crest = a[7];
  const int gen = generator_of(a[8]);
  const Vec3 p(a[0], a[1], a[2]);
  const int octaves = static_cast<int>(std::max(octaves_f, -1.0));
  const double rscale = 1.0 / std::max(crest, 1.0 - crest), scale = 1.0 / std::max(offset, 1.0 - offset);
  auto fold = [&](const Vec3& q) { return std::fabs(noise(q, gen) - crest) * rscale; };
  double value = fold(p) - offset, total = 1.0, l = lambda, o = omega;
  for (int i = 2; i <= octaves; i++) {
    value += o * (fold(p * l) - offset);
    total += o;
    l *= lambda;
    o *= omega;
  }
  const double rest = octaves_f - octaves;
  if (rest != 0.0) {
    value += o * (fold(p * l) - offset) * rest;
    total += o * rest;
  }
  return value * scale / total;
}

// POV-Ray's f_ridged_mf (Musgrave's ridged multifractal): args H, lacunarity, octaves, offset,
// gain, generator. Each octave's ridge (offset - |2 noise - 1|)^2 is weighted by the previous
// one times gain (clipped to [0, 1]) and by the octave's weight frequency^(-H). POV-Ray works the
// weights out at the first call of a declared function and keeps them for every later call of it,
// whatever H and lacunarity those pass (measured: tools/probes/ridged_mf.pov).
struct RidgedMf : FnExternal {
  mutable std::once_flag once;
  mutable std::vector<double> weights;  // frequency^(-H) of octave i, from the first call
  void evaluate(double x, double y, double z, double out[5]) const override {
    double args[9] = {x, y, z, 0, 0, 0, 0, 0, 0};
    out[0] = out[1] = out[2] = call(args);
    out[3] = out[4] = 0.0;
  }
  double call(const double* a) const override {
    std::call_once(once, [&] {
      // POV-Ray sizes them by the first call's octaves; later calls asking for more octaves get
      // the weights continued (POV-Ray reads past its array).
      const double h = a[3], lacunarity = a[4];
      const int count = static_cast<int>(std::clamp(a[5], 0.0, kMaxOctaves)) + 1;
      double frequency = 1.0;
      for (int i = 0; i < count || i < 2; i++) {
        weights.push_back(std::pow(frequency, -h));
        frequency *= lacunarity;
      }
    });
    const double lacunarity = a[4], octaves = std::min(a[5], kMaxOctaves), offset = a[6], gain = a[7];
    const int gen = generator_of(a[8]);
    Vec3 p(a[0], a[1], a[2]);
    auto crest = [&](const Vec3& q) {
      const double s = offset - std::fabs(noise(q, gen) * 2.0 - 1.0);
      return s * s;
    };
    double signal = crest(p), result = signal;
    for (int i = 1; i < octaves; i++) {
      p *= lacunarity;
      const double weight = std::clamp(signal * gain, 0.0, 1.0);
      signal = crest(p) * weight;
      result += signal * (static_cast<size_t>(i) < weights.size() ? weights[i] : std::pow(weights[1], i));
    }
    return result;
  }
};

// POV-Ray's internal functions that call noise, with all their arguments.
struct NoiseInternal : FnExternal {
  double (*formula)(const double*) = nullptr;
  explicit NoiseInternal(double (*f)(const double*)) : formula(f) {}
  void evaluate(double x, double y, double z, double out[5]) const override {
    // Only reached through call(); the other arguments are then 0.
    double args[9] = {x, y, z, 0, 0, 0, 0, 0, 0};
    out[0] = out[1] = out[2] = formula(args);
    out[3] = out[4] = 0.0;
  }
  double call(const double* args) const override { return formula(args); }
};

// f_noise_generator: args generator after x, y, z.
double noise_with_generator(const double* a) { return noise(Vec3(a[0], a[1], a[2]), generator_of(a[3])); }

struct RenderPatternFunctions : PatternFunctions {
  std::shared_ptr<const FnExternal> pattern(const PatternDesc& p) const override {
    return std::make_shared<PatternExternal>(p);
  }
  std::shared_ptr<const FnExternal> pigment(const PigmentDesc& p, const std::vector<PigmentDesc>& pool) const override {
    return std::make_shared<PigmentExternal>(p, pool);
  }
  std::shared_ptr<const FnExternal> noise(int generator) const override {
    return std::make_shared<NoiseExternal>(generator);
  }
  std::shared_ptr<const FnExternal> noise_internal(int id) const override {
    switch (id) {
      case 29: return std::make_shared<NoiseInternal>(hetero_mf);
      case 58: return std::make_shared<NoiseInternal>(ridge);
      case 59: return std::make_shared<RidgedMf>();
      default: return std::make_shared<NoiseInternal>(noise_with_generator);  // 78, the last one
    }
  }
  Vec3 vturbulence(double lambda, double omega, int octaves, const Vec3& p) const override {
    Turbulence t;
    t.lambda = lambda;
    t.omega = omega;
    t.octaves = octaves;
    return dturbulence(p, t);
  }
};

}  // namespace

std::shared_ptr<const PatternFunctions> render_pattern_functions() {
  static const auto kFunctions = std::make_shared<const RenderPatternFunctions>();  // stateless
  return kFunctions;
}

ParseOptions with_pattern_functions(ParseOptions options) {
  if (!options.pattern_functions) options.pattern_functions = render_pattern_functions();
  return options;
}

}  // namespace solidray
