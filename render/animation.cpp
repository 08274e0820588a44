#include "render/animation.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace solidray {
namespace {

// POV-Ray passes the frame values to the parser as declarations written out with C++'s default
// stream format (6 significant digits) from single-precision floats and read back: frame_number
// 1234567 reads 1234570 in the scene, clock_delta 1/9 reads 0.111111.
double declared(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%g", double(float(value)));
  return std::strtod(text, nullptr);
}

// A subset bound as POV-Ray reads it: 0 and values from 1 up are frame numbers (truncated),
// values in (0, 1) a fraction of the frame count.
int subset_frame(double value, int frame_count) {
  const float v = std::max(float(value), 0.0f);
  if (v == 0.0f || v >= 1.0f) return int(v);
  return int(float(frame_count) * v);
}

}  // namespace

std::optional<FramePlan> plan_frames(const AnimationOptions& o, std::string& error) {
  FramePlan plan;
  // POV-Ray animates unless the frame range is absent, 0:0 or 1:1 (vfe.cpp, checked with povray).
  const int given_initial = o.initial_frame.value_or(0), given_final = o.final_frame.value_or(0);
  plan.animated = !((given_initial == 0 && given_final == 0) || (given_initial == 1 && given_final == 1));
  if (!plan.animated) {
    if (o.subset_start || o.subset_end) {
      error = "--subset needs an animation (--frames A:B)";
      return std::nullopt;
    }
    plan.still_clock = o.clock;
    return plan;
  }
  plan.initial_frame = std::max(o.initial_frame.value_or(1), 0);
  plan.final_frame = std::max(o.final_frame.value_or(1), plan.initial_frame);
  if (o.cyclic) plan.final_frame++;
  if (plan.final_frame == plan.initial_frame) {
    error = "--frames " + std::to_string(given_initial) + ":" + std::to_string(given_final) +
            " is a single frame, for which POV-Ray's clock is nan; give a range A:B with A < B "
            "(and --subset F:F to render one frame of it)";
    return std::nullopt;
  }
  plan.initial_clock = float(o.initial_clock.value_or(0.0));
  plan.final_clock = float(o.final_clock.value_or(1.0));
  const int count = plan.final_frame - plan.initial_frame + 1;
  plan.first = o.subset_start ? std::max(subset_frame(*o.subset_start, count), plan.initial_frame) : plan.initial_frame;
  plan.last = o.subset_end ? std::max(subset_frame(*o.subset_end, count), plan.first)
                           : plan.final_frame - (o.cyclic ? 1 : 0);
  const int last_frame = plan.final_frame - (o.cyclic ? 1 : 0);
  if (plan.first > last_frame || plan.last > last_frame) {
    error = "--subset " + std::to_string(plan.first) + ":" + std::to_string(plan.last) +
            " is outside the frames " + std::to_string(plan.initial_frame) + ":" + std::to_string(last_frame);
    return std::nullopt;
  }
  // The difference is taken in single precision and the quotient in double, as POV-Ray does.
  plan.clock_delta = double(float(plan.final_clock - plan.initial_clock)) / double(plan.final_frame - plan.initial_frame);
  plan.digits = 1;
  for (int i = plan.final_frame; i >= 10; i /= 10) plan.digits++;
  return plan;
}

void set_frame_values(const FramePlan& plan, int frame, ParseOptions& parse) {
  if (!plan.animated) {
    parse.clock = plan.still_clock ? double(float(*plan.still_clock)) : 0.0;
    parse.clock_on = plan.still_clock.has_value();
    parse.clock_delta = parse.initial_clock = parse.final_clock = 0.0;
    parse.frame_number = parse.initial_frame = parse.final_frame = 0.0;
    return;
  }
  parse.clock = double(float(plan.clock_delta * double(frame - plan.initial_frame) + double(plan.initial_clock)));
  parse.clock_on = true;
  parse.clock_delta = declared(plan.clock_delta);
  parse.initial_clock = declared(plan.initial_clock);
  parse.final_clock = declared(plan.final_clock);
  parse.frame_number = declared(frame);
  parse.initial_frame = declared(plan.initial_frame);
  parse.final_frame = declared(plan.final_frame);
}

std::string frame_output_path(const std::string& path, int frame, int digits) {
  const std::filesystem::path p(path);
  std::string number = std::to_string(frame);
  if (int(number.size()) < digits) number.insert(0, size_t(digits) - number.size(), '0');
  const std::filesystem::path name = p.stem().string() + number + p.extension().string();
  return (p.parent_path() / name).string();
}

}  // namespace solidray
