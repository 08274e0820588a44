// POV-Ray 3.7's animation: which frames a render makes, the clock and the other values each
// frame's scene sees, and the frames' file names.
#pragma once

#include "lang/parser.h"

#include <optional>
#include <string>

namespace solidray {

// The animation options as given (each unset when not given).
struct AnimationOptions {
  std::optional<int> initial_frame;     // --frames A:B  (+KFI)
  std::optional<int> final_frame;       //               (+KFF)
  std::optional<double> initial_clock;  // --clock X:Y   (+KI)
  std::optional<double> final_clock;    //               (+KF)
  std::optional<double> clock;          // --clock X     (+K): the clock of a single picture
  std::optional<double> subset_start;   // --subset S:E  (+SF): a frame, or a fraction in (0, 1)
  std::optional<double> subset_end;     //               (+EF)
  bool cyclic = false;                  // --cyclic      (+KC)
};

// What POV-Ray makes of the options: the frame range after its clamps (a cyclic animation's
// final frame is one past the last one rendered, as POV-Ray has it), the frames to render
// (the subset) and the width of the frame number in file names.
struct FramePlan {
  bool animated = false;  // false: one picture, no frame number in its name
  int initial_frame = 0;
  int final_frame = 0;
  float initial_clock = 0.0f;  // POV-Ray keeps these in single precision
  float final_clock = 0.0f;
  double clock_delta = 0.0;
  int first = 0;  // first and last frame rendered (the subset), inclusive
  int last = 0;
  int digits = 0;  // the frame number is zero-padded to the width of final_frame
  std::optional<double> still_clock;  // --clock X without frames
};

// POV-Ray's frame plan for the options; nullopt and `error` when they make no animation POV-Ray
// could render (one frame with no cyclic clock gives it a clock of nan; a subset outside the range).
std::optional<FramePlan> plan_frames(const AnimationOptions& options, std::string& error);
// Sets clock, clock_on, clock_delta, frame_number, initial/final frame and clock in `parse` for
// `frame` of the plan (the single picture's values when it is not animated), as POV-Ray 3.7 does.
void set_frame_values(const FramePlan& plan, int frame, ParseOptions& parse);
// POV-Ray's name for a frame's file: the extension comes off, the frame number padded with zeros
// to `digits` goes on, then the extension again ("out/scene.png", 7, 2 -> "out/scene07.png").
std::string frame_output_path(const std::string& path, int frame, int digits);

}  // namespace solidray
