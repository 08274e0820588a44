// photons { } blocks, with POV-Ray 3.7's defaults and range checks (its parse.cpp).
#include "lang/photons.h"

#include <vector>

namespace solidray {
namespace {

// Sets `on` and clears `off` when B is true, the other way round when false.
void set_pair(uint32_t& flags, bool value, uint32_t on, uint32_t off) {
  if (value) flags = (flags | on) & ~off;
  else flags = (flags | off) & ~on;
}

// An optional float after a keyword (POV-Ray's Allow_Float): the default when no value follows.
double optional_float(Parser& p, double fallback) {
  if (p.starts_value(p.peek())) return p.parse_float();
  return fallback;
}

[[noreturn]] void fail_item(Parser& p, const PToken& k, std::string_view block,
                            const std::vector<std::string_view>& items) {
  const std::string guess = closest_match(k.tok.text, items);
  p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in '" + std::string(block) + "'" +
                    (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
}

}  // namespace

void parse_global_photons(Parser& p, const PToken& keyword, PhotonSettings& s) {
  p.expect_open(keyword);
  s = PhotonSettings{};  // POV-Ray resets every setting at each photons block
  for (;;) {
    PToken k = p.next();
    const std::string_view w = k.tok.text;
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (w == "spacing") s.spacing = p.parse_float();
    else if (w == "count") s.count = int(p.parse_float());
    else if (w == "gather") {
      s.gather_min = int(p.parse_float());
      p.accept_symbol(",");
      s.gather_max = int(p.parse_float());
    } else if (w == "jitter") s.jitter = p.parse_float();
    else if (w == "autostop") s.autostop = p.parse_float();
    else if (w == "adc_bailout") s.adc_bailout = p.parse_float();
    else if (w == "max_trace_level") s.max_trace_level = int(p.parse_float());
    else if (w == "expand_thresholds") {
      s.expand_tolerance = p.parse_float();
      p.accept_symbol(",");
      s.expand_min = int(p.parse_float());
      if (s.expand_tolerance < 0.0) {
        p.warn(k.tok, "the first value of expand_thresholds must be at least 0; 0 is used");
        s.expand_tolerance = 0.0;
      }
      if (s.expand_min < 0) {
        p.warn(k.tok, "the second value of expand_thresholds must be at least 0; 0 is used");
        s.expand_min = 0;
      }
    } else if (w == "radius") {
      // radius [surface [, multiplier [, media [, media multiplier]]]]; media values unused.
      s.radius = optional_float(p, -1.0);
      if (p.accept_symbol(",")) s.radius_multiplier = optional_float(p, 1.0);
      if (p.accept_symbol(",")) optional_float(p, -1.0);
      if (p.accept_symbol(",")) optional_float(p, 1.0);
    } else if (w == "media") {
      s.media_steps = int(p.parse_float());
      if (s.media_steps < 0) p.fail(k.tok, "photons media steps must not be negative");
      if (p.accept_symbol(",") || p.starts_value(p.peek()))
        if (p.parse_float() <= 0.0) p.fail(k.tok, "photons media spacing factor must be greater than 0");
      if (s.media_steps > 0) p.warn(k.tok, "media photons are not stored by solidray; the media steps are ignored");
    } else if (w == "save_file" || w == "load_file") {
      // The later of the two wins, as in POV-Ray. solidray shoots the photons anew every time.
      (w == "save_file" ? s.save_file : s.load_file) = p.parse_string();
      (w == "save_file" ? s.load_file : s.save_file).clear();
      p.warn(k.tok, "'" + std::string(w) + "' in 'photons' is ignored by solidray: the photons are shot anew");
    } else {
      fail_item(p, k, "photons",
                {"spacing", "count", "gather", "jitter", "autostop", "adc_bailout", "max_trace_level",
                 "expand_thresholds", "radius", "media", "save_file", "load_file"});
    }
  }
  // POV-Ray: a gather maximum of 0 means no photon maps.
  s.enabled = s.gather_max > 0;
  if (s.enabled) {
    if (s.gather_min < 0) p.fail(keyword.tok, "photons gather minimum cannot be negative");
    if (s.gather_min > s.gather_max) p.fail(keyword.tok, "photons gather minimum must be less than its maximum");
    if (s.count <= 0 && s.spacing <= 0.0) p.fail(keyword.tok, "photons spacing must be greater than 0");
  }
}

void parse_object_photons(Parser& p, const PToken& keyword, uint32_t& flags, double& spacing) {
  p.expect_open(keyword);
  for (;;) {
    PToken k = p.next();
    const std::string_view w = k.tok.text;
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (w == "target") {
      spacing = optional_float(p, 1.0);
      if (spacing > 0.0) flags |= kPhotonTarget;
      else flags &= ~kPhotonTarget;
    } else if (w == "refraction") set_pair(flags, int(p.parse_float()) != 0, kPhotonRefractOn, kPhotonRefractOff);
    else if (w == "reflection") set_pair(flags, int(p.parse_float()) != 0, kPhotonReflectOn, kPhotonReflectOff);
    else if (w == "pass_through") {
      if (int(optional_float(p, 1.0)) != 0) flags |= kPhotonPassThrough;
      else flags &= ~kPhotonPassThrough;
    } else if (w == "collect") {
      if (optional_float(p, 1.0) > 0.0) flags &= ~kPhotonIgnore;
      else flags |= kPhotonIgnore;
    } else {
      fail_item(p, k, "photons", {"target", "refraction", "reflection", "pass_through", "collect"});
    }
  }
}

void parse_light_photons(Parser& p, const PToken& keyword, uint32_t& flags) {
  p.expect_open(keyword);
  for (;;) {
    PToken k = p.next();
    const std::string_view w = k.tok.text;
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (w == "refraction")
      set_pair(flags, int(p.parse_float()) != 0, kLightPhotonRefractOn, kLightPhotonRefractOff);
    else if (w == "reflection")
      set_pair(flags, int(p.parse_float()) != 0, kLightPhotonReflectOn, kLightPhotonReflectOff);
    else if (w == "area_light") flags |= kLightPhotonAreaLight;
    else fail_item(p, k, "photons", {"refraction", "reflection", "area_light"});
  }
}

}  // namespace solidray
