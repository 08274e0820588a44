// Image files read by scenes (image_map, bump_map, image_pattern, material_map, height_field),
// decoded as POV-Ray 3.7 decodes them: per-format default gammas, PNG's gAMA/sRGB chunks, the
// `gamma` and `premultiplied` keywords, 16-bit samples and palettes with their indices. This
// library sits below lang (which opens files at parse time under its confinement rules) and is
// shared with render (which writes pictures): PNG through libpng, the rest through the
// OpenImageIO module (imagefile/oiio_loader.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace solidray {

// The file types of POV-Ray's image keywords (`png "file"`, ...).
enum class ImageFileType { gif, tga, iff, ppm, pgm, png, jpeg, tiff, bmp, exr, hdr, sys, count };

// The keyword of a file type ("png", "jpeg", ...).
std::string_view image_file_keyword(ImageFileType type);
// The file type a keyword names, or nullopt.
std::optional<ImageFileType> image_file_type_named(std::string_view keyword);
// The file type POV-Ray infers from a file name's extension (case-insensitive), or nullopt.
std::optional<ImageFileType> image_file_type_of_path(const std::string& path);

// A decoding transfer curve: sRGB, or the power law v^power (power 1: neutral).
struct GammaCurve {
  bool srgb = false;
  double power = 1.0;
};

// How to decode, as POV-Ray's Parse_Image fills its ReadOptions from the scene's gamma mode.
struct ImageReadOptions {
  bool gamma_correct = false;                // decode the file's gamma at all
  bool gamma_override = false;               // `gamma` was written: default_gamma wins over the file
  std::optional<GammaCurve> default_gamma;   // the file's gamma when it states none (or the override)
  std::optional<double> working_gamma;       // re-encode into assumed_gamma (none: stay linear)
  std::optional<bool> premultiplied;         // the `premultiplied` keyword
};

// One palette entry: colour in the working space, filter and transmit (1 - alpha).
struct PaletteEntry {
  float r = 0.0f, g = 0.0f, b = 0.0f;
  float filter = 0.0f;
  float transmit = 0.0f;
};

// A decoded image as POV-Ray holds it for lookups: colours already in the working space, alpha
// not premultiplied. Row-major, top row first.
struct DecodedImage {
  int width = 0;
  int height = 0;
  bool grayscale = false;  // one grey channel (POV's IsGrayscale)
  bool has_alpha = false;  // an alpha channel or transparent palette entries
  int max_value = 255;     // POV's GetMaxIntValue: 255 (8-bit and float formats) or 65535
  bool indexed = false;    // a palette image: `indices` and `palette`, no `rgba`
  std::vector<float> rgba;             // 4 floats per pixel (non-indexed)
  std::vector<uint8_t> indices;        // 1 per pixel (indexed)
  std::vector<PaletteEntry> palette;   // indexed
};

// The most pixels a scene image may have: a hostile or damaged header cannot make the reader ask
// for more memory than 2^26 pixels (1 GB of RGBA floats).
constexpr uint64_t kMaxScenePixels = uint64_t(1) << 26;

// Reads and decodes `path` as a file of `type`; nullopt and `error` (naming the file) on failure.
std::optional<DecodedImage> decode_image(const std::string& path, ImageFileType type, const ImageReadOptions& options,
                                         std::string& error);

// The curve's decoding of a value in [0,1], in single precision as POV-Ray computes it.
float decode_gamma(const GammaCurve& curve, float v);

}  // namespace solidray
