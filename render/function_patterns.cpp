// The renderer's side of functions that call patterns, pigments and noise: each is a small
// FnExternal holding its description and calling render/pattern.cpp or render/noise.cpp.
#include "render/function_patterns.h"

#include <cmath>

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
