// Pieces of a picture: regions and tiles, what a partial image records about itself, and the
// merge that puts the pieces back together bit for bit.
#pragma once

#include "lang/parser.h"
#include "render/renderer.h"

#include <optional>
#include <string>
#include <vector>

namespace solidray {

class SourceManager;

// The tile layout: `count` tiles in near-square rows over a width × height picture; tile `index`
// (0-based, row by row from the top left). The layout depends only on these four numbers.
PixelRect tile_rect(int index, int count, int width, int height);
// The largest tile count the layout can make for a picture of this size.
int max_tiles(int width, int height);
// "X0,Y0,X1,Y1" (pixels, half-open) as a rectangle; nullopt when it does not read as four whole numbers.
std::optional<PixelRect> parse_region(const std::string& text);
// "I/N" as (I, N); nullopt when it does not read as two whole numbers.
std::optional<std::pair<int, int>> parse_tile(const std::string& text);
// "x0,y0,x1,y1" as the message texts print it.
std::string describe_rect(const PixelRect& r);

// POV-Ray's +SC +EC +SR +ER (Start_Column, End_Column, Start_Row, End_Row): 1-based inclusive
// pixel numbers, or fractions of the size (below 1 for a start, up to 1 for an end), each unset
// when not given.
struct PovRegion {
  std::optional<double> start_column, end_column, start_row, end_row;
};
// The half-open pixel rectangle POV-Ray renders for these switches; nullopt and `error` when it is
// empty or leaves the picture.
std::optional<PixelRect> resolve_pov_region(const PovRegion& pov, int width, int height, std::string& error);

// What a partial image says about itself: the picture it belongs to, its place in it, the frame,
// and a fingerprint of everything it was rendered from.
struct PartInfo {
  int full_width = 0;
  int full_height = 0;
  PixelRect region;
  int frame = 0;            // the animation frame (0 for a single picture)
  std::string fingerprint;  // hex; equal for pieces of the same render (see render_fingerprint)
};

// The text stored in the file: "solidray-part 1 full=W,H region=X0,Y0,X1,Y1 frame=F fingerprint=HEX".
std::string part_text(const PartInfo& info);
// The PartInfo in a text written by part_text; nullopt when it is not one.
std::optional<PartInfo> parse_part_text(const std::string& text);

// A hash (64 bits, hex) of every file the parse read (names and contents), the parse values
// (defines, image size, the animation values) and the render options that change pixels (not the
// thread count, the region or the accelerator, which give the same pixels), and solidray's version.
std::string render_fingerprint(const SourceManager& sources, const ParseOptions& parse, const RenderOptions& render);

// What coverage of a picture a set of rectangles leaves wrong: pixels covered by none, and pixels
// covered more than once, each as a few disjoint rectangles (row bands merged).
struct Coverage {
  std::vector<PixelRect> missing;
  std::vector<PixelRect> overlapping;
};
// The coverage of a width × height picture by `rects` (which must lie inside it).
Coverage check_coverage(const std::vector<PixelRect>& rects, int width, int height);

// `solidray merge PART... -o OUT`.
struct MergeRequest {
  std::vector<std::string> parts;
  std::string output;
  bool quiet = false;
};
// Checks that the parts are pieces of one render that cover the picture exactly once, pastes
// them and writes the result atomically (PNG parts to a PNG, EXR parts to an EXR). Returns
// kExitOk, kExitSceneError (the parts do not fit: every problem is named) or kExitIoError.
int merge_parts(const MergeRequest& request);

}  // namespace solidray
