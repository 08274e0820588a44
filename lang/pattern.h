// Descriptions of POV-Ray 3.7 patterns, pigments with colour/pigment maps, and normal perturbations.
// Plain value types only: the parser fills them in, render/pattern.h evaluates them.
//
// How SDL maps onto these types (POV-Ray 3.7 semantics):
//   pattern keyword         pattern = make_pattern(kind); then its own parameters (gradient <v>
//                           normalised, spiral arms, brick_size/mortar, agate_turb, crackle
//                           form/metric/offset/solid, quilted control0/control1, facets
//                           size/coords/metric)
//   checker c1, c2 / hexagon c1, c2, c3 / brick c1, c2
//                           color_map = color_list_map(kind, colours); a list of pigment{} /
//                           normal{} instead fills pigment_map / normal_map with values 0, 1, 2
//   color_map / pigment_map / normal_map / slope_map
//                           entries in written order; maps index pools of PigmentDesc/NormalDesc
//   turbulence <v> | octaves | omega | lambda
//                           has_turbulence = true and the Turbulence fields (any of the four)
//   warp { turbulence | repeat | black_hole | cylindrical | spherical | toroidal | planar | cubic }
//                           add_warp(pattern, WarpDesc)
//   translate/rotate/scale/matrix/transform, and the object's transforms after the texture
//                           add_transform(pattern, t)
//   frequency, phase, *_wave, poly_wave F   the fields of the same name
//   noise_generator N       per pattern, else global_settings' value (default 2)
//   number_of_waves N       copied from global_settings (default 10)
//   bump_size F, the float after a normal's pattern keyword, accuracy F
//                           NormalDesc::amount, NormalDesc::delta
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "geometry/math.h"
#include "imagefile/decode.h"

namespace solidray {

struct CompiledFunction;  // func/function.h
struct CompiledObject;    // lang/compiled_object.h: an object compiled on its own for queries

// A POV-Ray colour: rgb plus filter (coloured transparency) and transmit (plain transparency).
struct Color {
  Vec3 rgb{0.0};
  double filter = 0.0;
  double transmit = 0.0;
};

// The pattern keyword. `solid` means no pattern (a plain colour pigment).
enum class PatternKind {
  solid,
  agate,
  bozo,
  brick,
  bumps,
  cells,
  checker,
  crackle,
  dents,
  gradient,
  granite,
  hexagon,
  leopard,
  marble,
  onion,
  radial,
  ripples,
  spiral1,
  spiral2,
  spotted,
  waves,
  wood,
  wrinkles,
  planar,       // 1 - |y|, 0 outside
  spherical,    // 1 - |p|, 0 outside
  cylindrical,  // 1 - |(x, z)|, 0 outside
  boxed,        // 1 - max(|x|, |y|, |z|), 0 outside
  quilted,      // rounded unit cells shaped by control0/control1
  average,      // weighted mean of the pigment_map / normal_map entries (value = weight)
  facets,       // normal only: flat facets from random cell points
  square,       // four-colour squares in the xz plane (values 0..3)
  triangular,   // six-colour triangles in the xz plane (values 0..5)
  cubic,        // six pyramids around the axes (values 0..5)
  function,     // a user function of the point (PatternDesc::function)
  image_map,    // pigment only: the colour of an image (PatternDesc::image)
  bump_map,     // normal only: bumps from an image's brightness (PatternDesc::image)
  image_pattern,  // the brightness (or alpha, or index) of an image as the pattern value
  density_file,   // a voxel grid read from a df3 file over the unit cube (PatternDesc::density_file)
  pigment_pattern,  // the greyscale of a pigment (PatternDesc::pigment) as the pattern value
  mandel,       // the Mandelbrot set in the x-y plane (PatternDesc::fractal)
  julia,        // a Julia set in the x-y plane (PatternDesc::fractal)
  magnet,       // the magnet fractals, types 1 and 2, Mandelbrot or Julia form (PatternDesc::fractal)
  slope,        // the surface normal's slope against a direction, mixed with an altitude (PatternDesc::slope)
  object,       // 1 inside an object, 0 outside (PatternDesc::object)
  tiling,       // tilings of the xz plane, 0 at tile centres (PatternDesc::tiling, render/tiling.h)
  count,        // not a pattern: the number of kinds, for tables indexed by kind
};

// Number of PatternKind values (for tables indexed by kind).
constexpr int kPatternKindCount = static_cast<int>(PatternKind::count);

// How the raw pattern value is reshaped after frequency/phase (POV's `*_wave` keywords).
enum class WaveType { ramp, triangle, sine, scallop, cubic, poly };

// Classic turbulence: `turbulence <v>` with `octaves`, `omega`, `lambda` (POV defaults 6, 0.5, 2).
struct Turbulence {
  Vec3 amount{0.0};  // `turbulence 0.5` means <0.5,0.5,0.5>
  int octaves = 6;   // POV clamps to 1..10
  double omega = 0.5;
  double lambda = 2.0;
};

// What a `warp { ... }` block does (plus the transform stages kept between warps).
enum class WarpKind {
  transform,
  turbulence,
  repeat,
  black_hole,
  cylindrical,
  spherical,
  toroidal,
  planar,
  cubic
};

// One `warp { ... }` block, or the transforms written between two warp blocks.
struct WarpDesc {
  WarpKind kind = WarpKind::turbulence;
  Transform transform;        // WarpKind::transform: world_from_pattern of this stage
  Turbulence turbulence;      // warp { turbulence <v> octaves omega lambda }
  int repeat_axis = 0;        // warp { repeat <v> }: the one non-zero axis of v (0, 1, 2) ...
  double repeat_width = 1.0;  // ... and its value
  Vec3 repeat_offset{0.0};    // offset <v>
  Vec3 repeat_flip{1.0};      // flip <v>: -1 on each axis where v is non-zero, else 1
  // warp { black_hole <center>, radius [strength F] [falloff F] [inverse] [repeat <v>]
  //        [turbulence <v>] }; call fix_black_hole after parsing repeat and turbulence.
  Vec3 hole_center{0.0};
  double hole_radius = 1.0;
  double hole_strength = 1.0;
  double hole_falloff = 2.0;
  bool hole_inverse = false;
  Vec3 hole_repeat{0.0};       // 0 on an axis: no repetition along it
  Vec3 hole_uncertainty{0.0};  // `turbulence <v>`: random jitter of each repeated centre
  // Mapping warps: warp { cylindrical | spherical | toroidal [orientation <v>] [dist_exp F]
  // [major_radius F] }, warp { planar [<v>, F] }, warp { cubic }.
  Vec3 map_orientation{0.0, 0.0, 1.0};  // normalised by the parser, as POV does
  double map_dist_exp = 0.0;
  double map_major_radius = 1.0;  // toroidal
  double map_offset = 0.0;        // planar
};

// POV's parse-time fix-up of a repeated black hole (Check_BH_Parameters), run after `repeat` and
// after `turbulence`: per axis with repeat > 0 the centre is at least the radius and the repeat at
// least centre + radius + uncertainty (POV warns "Black Hole repeat vector X too small;
// increased to N"). Returns a bit per axis (1 = x) whose repeat vector was increased.
inline int fix_black_hole(WarpDesc& w) {
  int increased = 0;
  if (w.hole_repeat == Vec3(0.0)) return 0;
  for (int a = 0; a < 3; a++) {
    if (w.hole_repeat[a] <= 0.0) continue;
    if (w.hole_center[a] < w.hole_radius) w.hole_center[a] = w.hole_radius;
    const double need = w.hole_center[a] + w.hole_radius + w.hole_uncertainty[a];
    if (w.hole_repeat[a] < need) {
      w.hole_repeat[a] = need;
      increased |= 1 << a;
    }
    if (w.hole_repeat[a] < 1e-10) w.hole_repeat[a] = 0.0;
  }
  return increased;
}

// POV-Ray's image projections (`map_type`), interpolations and what image_pattern reads.
enum class ImageMapType { planar = 0, spherical = 1, cylindrical = 2, torus = 5 };
enum class ImageInterpolation { none = 0, bilinear = 2, bicubic = 3, normalized = 4 };
// `material`: material_map's texture number (the palette index, else red × 255, wrapped by
// ImageMapDesc::material_count as POV-Ray wraps it).
enum class ImageUse { colour, index, alpha, material };

// image_map { }, bump_map { } and image_pattern { }: the decoded image and how it is laid on space
// (POV-Ray's ImageData). The image covers the unit square <0,0>-<1,1> of the x-y plane by default.
struct ImageMapDesc {
  std::shared_ptr<const DecodedImage> image;
  ImageFileType image_type = ImageFileType::png;
  std::vector<PaletteEntry> palette;  // the image's palette with `filter N`/`transmit N` applied
  ImageMapType map_type = ImageMapType::planar;
  ImageInterpolation interpolate = ImageInterpolation::none;
  bool once = false;
  ImageUse use = ImageUse::colour;  // image_map/bump_map: colour unless use_index (palettes)
  double width = 0.0;               // image width × repeat (`repeat <u, v>`)
  double height = 0.0;
  double offset_u = 0.0;            // `offset <u, v>` in pixels (already scaled by -width/-height)
  double offset_v = 0.0;
  double all_filter = 0.0;          // `filter all F` (added to every non-palette pixel)
  double all_transmit = 0.0;        // `transmit all F`
  std::optional<double> bump_size;  // bump_map's `bump_size` (the normal's amount)
  int material_count = 0;           // material_map: how many textures it lists
};

// A df3 voxel grid (POV-Ray's density file): nx·ny·nz values in 0..1 (the file's 8, 16 or 32-bit
// big-endian integers over their maximum), x fastest.
struct DensityFile {
  size_t nx = 0, ny = 0, nz = 0;
  std::vector<double> values;
};
struct PigmentPatternDesc;  // below: a pigment whose greyscale is a pattern's value
// mandel / julia / magnet: the iteration and POV-Ray's colouring of the points that escape
// (exterior) and of those that do not (interior) within `iterations` steps.
struct FractalDesc {
  int iterations = 0;          // the number after the keyword (max iterations)
  int exponent = 2;            // mandel/julia `exponent` (2 to 33); magnet: 0
  bool julia_form = false;     // julia, and magnet N julia: iterate from the point with a fixed c
  double c_re = 0.0;           // julia's complex constant <re, im>
  double c_im = 0.0;
  int magnet_type = 0;         // magnet 1 or 2; 0 for mandel and julia
  int exterior_type = 1;       // `exterior T, F`: 0 to 8 (POV-Ray's default 1: iterations / max)
  double exterior_factor = 1.0;
  int interior_type = 0;       // `interior T, F`: 0 to 6 (default 0: the factor)
  double interior_factor = 1.0;
};

// slope { [point_at] <dir> [, low [, high]] [altitude <dir2> [, low2 [, high2]]] } or slope <dir>:
// POV-Ray's slope pattern, with the parse-time values it derives (its Vals.Slope).
struct SlopeDesc {
  Vec3 direction{0.0, 1.0, 0.0};  // normalised (with point_at: the point, as written)
  bool point_at = false;          // the slope towards a point instead of along a direction
  double low = 0.0;               // (value - low) / range when range != 0
  double range = 0.0;
  Vec3 altitude{0.0};             // normalised altitude direction; zero: none
  double altitude_low = 0.0;
  double altitude_range = 0.0;
  double slope_weight = 1.0;      // the two directions' lengths as fractions of their sum
  double altitude_weight = 0.0;
};

// One pattern with all its modifiers, as written in pigment{}, normal{} or pattern{}.
struct PatternDesc {
  PatternKind kind = PatternKind::solid;
  // uv_mapping (in the pigment, normal or texture, or on the object): evaluated at the surface's
  // <u, v, 0> (geometry/uv.h) through the transforms written inside it only; the object's
  // transforms do not move it (transform_texture leaves it alone), as in POV-Ray.
  bool uv_mapping = false;
  WaveType wave = WaveType::ramp;  // marble, wood, spiral1/2 default to triangle (see default_wave)
  double exponent = 1.0;           // poly_wave exponent
  double frequency = 1.0;          // checker, hexagon and brick: 0 (no frequency/phase step)
  double phase = 0.0;
  bool has_turbulence = false;  // true once turbulence/octaves/omega/lambda was written
  Turbulence turbulence;
  // Pattern transforms composed in the order written: `m` = world_from_pattern, `inv` the point map
  // pattern_from_world. The builder appends the object's transforms that follow the texture.
  // With warp{} blocks this holds only the transforms written after the last one (add_transform
  // and add_warp keep that straight).
  Transform transform;
  std::vector<WarpDesc> warps;   // warp{} blocks and earlier transform stages, in written order
  Vec3 gradient{1.0, 0.0, 0.0};  // gradient direction, normalised by the parser (as POV does)
  int arms = 0;                  // spiral1/spiral2 arm count (truncated to an integer, like POV)
  double agate_turb = 1.0;       // agate_turb
  Vec3 brick_size{8.0, 3.0, 4.5};
  double mortar = 0.5;                // brick mortar width
  Vec3 crackle_form{-1.0, 1.0, 0.0};  // crackle `form`
  double crackle_metric = 2.0;        // crackle `metric`
  double crackle_offset = 0.0;        // crackle `offset`
  bool crackle_solid = false;         // crackle `solid`
  double quilt_control0 = 1.0;        // quilted `control0`
  double quilt_control1 = 1.0;        // quilted `control1`
  double facets_size = 0.1;           // facets `size`
  double facets_coords = 0.0;         // facets `coords` (0: facets follow the normal)
  double facets_metric = 2.0;         // facets `metric`
  int noise_generator = 2;            // 1, 2 or 3; the builder copies global_settings' value
  bool noise_generator_set = false;   // written in the pattern itself (then the global one is not used)
  int number_of_waves = 10;           // global_settings number_of_waves (waves, ripples)
  std::shared_ptr<const CompiledFunction> function;  // PatternKind::function: f(x, y, z)
  std::shared_ptr<const ImageMapDesc> image;  // image_map, bump_map, image_pattern
  std::shared_ptr<const DensityFile> density_file;  // density_file df3 "name"
  int density_interpolate = 0;  // its `interpolate`: 0 none, 1 trilinear, 2 tricubic (mod 10)
  std::shared_ptr<const PigmentPatternDesc> pigment;  // pigment_pattern
  FractalDesc fractal;                        // mandel, julia, magnet
  SlopeDesc slope;                            // slope
  int tiling = 1;                             // tiling N: which tiling (1 to 27)
  std::shared_ptr<const CompiledObject> object;  // object: the object whose inside is 1
};

// One `color_map` entry: at pattern value `value`, colour `color`.
struct ColorMapEntry {
  double value = 0.0;
  Color color;
};

// Index value meaning "no pigment".
constexpr int kNoPigment = -1;

// One `pigment_map` entry: at pattern value `value`, the pigment `pool[pigment]`.
struct PigmentMapEntry {
  double value = 0.0;
  int pigment = kNoPigment;
};

// pigment { ... }: a solid colour, or a pattern mapped through a colour map or a pigment map.
struct PigmentDesc {
  Color color;                               // used when pattern.kind == solid
  PatternDesc pattern;                       // pattern.kind == solid: plain colour
  std::vector<ColorMapEntry> color_map;      // sorted by value; empty: default_color_map(kind)
  std::vector<PigmentMapEntry> pigment_map;  // non-empty: used instead of color_map
};

// pigment_pattern { PIGMENT }: the pigment with a copy of the pigment pool as it was when it was
// read (its pigment_map entries index only earlier pool entries).
struct PigmentPatternDesc {
  PigmentDesc pigment;
  std::vector<PigmentDesc> pool;
};

// Index value meaning "no normal".
constexpr int kNoNormalDesc = -1;

// One `slope_map` entry: at pattern value `value`, bump height `height` with slope `slope`.
struct SlopeMapEntry {
  double value = 0.0;
  double height = 0.0;
  double slope = 0.0;
};

// One `normal_map` entry: at pattern value `value`, the normal `pool[normal]`.
struct NormalMapEntry {
  double value = 0.0;
  int normal = kNoNormalDesc;
};

// normal { ... }: a normal perturbation by a pattern with a bump size.
struct NormalDesc {
  PatternDesc pattern;  // bumps, dents, ripples, waves, wrinkles have their own normal forms;
                        // every other kind is differentiated numerically, as POV-Ray does
  double amount = 0.5;  // `bump_size` or the float after the pattern keyword; POV default 0.5
  double delta = 0.02;  // `accuracy`: sampling distance for the numeric forms
  std::vector<SlopeMapEntry> slope_map;    // numeric forms: pattern value -> height (Hermite)
  std::vector<NormalMapEntry> normal_map;  // non-empty: blend the pool's normals by the pattern
};

// Appends a transform written in the pattern (or an object transform applied after it).
inline void add_transform(PatternDesc& p, const Transform& t) { p.transform = then(p.transform, t); }

// Appends a `warp { ... }` block: the transforms written so far become a stage before it.
inline void add_warp(PatternDesc& p, const WarpDesc& w) {
  if (!is_identity(p.transform)) {
    WarpDesc stage;
    stage.kind = WarpKind::transform;
    stage.transform = p.transform;
    p.warps.push_back(stage);
    p.transform = Transform{};
  }
  p.warps.push_back(w);
}

// POV-Ray's per-pattern defaults live in one table, one row per kind (lang/patterns.cpp), with
// each pattern's keyword and its parameters' syntax.

// POV-Ray's built-in colour map for a pattern used without `color_map` (bozo, wood, marble, agate,
// radial, checker, hexagon, brick have their own; everything else black to white).
std::vector<ColorMapEntry> default_color_map(PatternKind kind);
// Colour map for a colour list (`checker c1, c2`, `hexagon c1, c2, c3`, `brick mortar, brick`,
// square/triangular/cubic with 4/6 colours): entry i at value i, missing colours taken from the
// default map.
std::vector<ColorMapEntry> color_list_map(PatternKind kind, const std::vector<Color>& colors);
// Wave type POV-Ray gives a pattern when none is written (triangle for marble, wood, spiral1/2).
WaveType default_wave(PatternKind kind);
// Frequency POV-Ray gives a pattern when none is written (0 for checker, hexagon and brick, whose
// values 0/1/2 index a colour list and must not be wrapped, and for quilted).
double default_frequency(PatternKind kind);
// A PatternDesc for `kind` with all of POV-Ray's per-pattern defaults filled in.
PatternDesc make_pattern(PatternKind kind);

}  // namespace solidray
