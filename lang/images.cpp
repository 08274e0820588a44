// Image files in scenes: the file spec with POV-Ray 3.7's gamma rules, and the image_map,
// bump_map and image_pattern blocks (POV-Ray's Parse_Image, Parse_Image_Map, Parse_Bump_Map and
// Parse_Image_Pattern).
#include "lang/images.h"

#include <cmath>
#include <filesystem>

namespace solidray {

namespace {

// The scene's gamma mode when the image is read, as POV-Ray keeps it while parsing: with
// assumed_gamma, its value (3.6 rules before #version 3.7); without, 1.0 implied in a 3.7 scene
// and no gamma handling in an older one.
ImageReadOptions scene_gamma_options(const Parser& p, bool gamma_correct) {
  ImageReadOptions o;
  const GlobalSettings& g = p.global_settings();
  if (!gamma_correct) return o;
  if (g.has_assumed_gamma) {
    o.gamma_correct = true;
    o.working_gamma = g.assumed_gamma;
    // POV-Ray 3.6 assumed image files to be encoded in the working gamma.
    if (p.version() < 3.7) o.default_gamma = GammaCurve{false, g.assumed_gamma};
  } else if (p.version() >= 3.7 && p.has_version()) {
    o.gamma_correct = true;
    o.working_gamma = 1.0;
  }
  return o;
}

// gamma = "gamma" ( "srgb" | float ) ;  a decoding gamma, positive.
GammaCurve parse_gamma(Parser& p) {
  if (p.accept_keyword("srgb")) return GammaCurve{true, 1.0};
  const PToken at = p.peek();
  const double v = p.parse_float();
  if (!(v > 0.0)) p.fail(at.tok, "gamma value must be positive");
  return GammaCurve{false, v};
}

// A file type keyword (exr, hdr and bmp are plain words to solidray's lexer).
std::optional<ImageFileType> file_type_word(const PToken& t) {
  if (t.sym || (t.tok.kind != TokenKind::keyword && t.tok.kind != TokenKind::identifier)) return std::nullopt;
  return image_file_type_named(t.tok.text);
}

// uv = vector ;  the first two components of a vector (POV's Parse_UV_Vect).
void parse_uv(Parser& p, double& u, double& v) {
  const Vec3 w = p.parse_vector();
  u = w.x;
  v = w.y;
}

// image_item = "once" | "map_type" float | "interpolate" float | "use_color" | "use_colour"
//            | "use_index" | "repeat" uv | "offset" uv ;  shared by the three blocks.
bool common_image_item(Parser& p, const PToken& k, ImageMapDesc& m, bool strict) {
  const std::string_view w = k.tok.text;
  if (w == "once") { m.once = true; return true; }
  if (w == "map_type") {
    const int t = int(p.parse_float());
    if (t == 0 || t == 1 || t == 2 || t == 5) m.map_type = ImageMapType(t);
    else if (strict) p.fail(k.tok, "Invalid map_type value " + std::to_string(t) + " (0, 1, 2 or 5)");
    else m.map_type = ImageMapType::planar;  // POV-Ray's mapper falls back to planar
    return true;
  }
  if (w == "interpolate") {
    const int t = int(p.parse_float());
    if (t == 2 || t == 3 || t == 4 || (!strict && t == 0)) m.interpolate = ImageInterpolation(t);
    else p.fail(k.tok, "Invalid interpolate value " + std::to_string(t) + (strict ? " (2, 3 or 4)" : " (0, 2, 3 or 4)"));
    return true;
  }
  if (w == "use_color" || w == "use_colour") { m.use = ImageUse::colour; return true; }
  if (w == "use_index") { m.use = ImageUse::index; return true; }
  if (w == "repeat") {
    double u = 0, v = 0;
    parse_uv(p, u, v);
    if (u <= 0.0 || v <= 0.0) p.fail(k.tok, "Zero or Negative Image Repeat Vector.");
    m.width = m.image->width * u;
    m.height = m.image->height * v;
    return true;
  }
  if (w == "offset") {
    parse_uv(p, m.offset_u, m.offset_v);
    m.offset_u *= -double(m.image->width);
    m.offset_v *= -double(m.image->height);
    return true;
  }
  return false;
}

// filter_item = ( "filter" | "transmit" ) ( "all" float | float "," float ) ;  per palette index
// on palette images; `all` on any image.
void filter_item(Parser& p, const PToken& k, ImageMapDesc& m) {
  const bool filter = k.tok.text == "filter";
  if (p.accept_keyword("all")) {
    const double v = p.parse_float();
    (filter ? m.all_filter : m.all_transmit) = v;
    for (PaletteEntry& e : m.palette) (filter ? e.filter : e.transmit) = float(v);
    return;
  }
  const PToken at = p.peek();
  const int reg = int(p.parse_float() + 0.01);
  if (!m.image->indexed) {
    // POV-Ray keeps GIF (and colour-mapped TGA) files as palettes; solidray reads them through
    // OpenImageIO, which expands the palette.
    if (m.image_type == ImageFileType::gif || m.image_type == ImageFileType::tga)
      p.fail_unsupported(k.tok, Unsupported{std::string(k.tok.text), k.tok.loc, "per-palette-index (gif, tga)"});
    p.fail(k.tok, std::string(k.tok.text) + " N, V cannot be used with a non color-mapped image");
  }
  if (reg < 0 || reg >= int(m.palette.size()))
    p.fail(at.tok, std::string(filter ? "FILTER" : "TRANSMIT") + " color register value out of range.");
  p.accept_symbol(",");
  const double v = p.parse_float();
  (filter ? m.palette[reg].filter : m.palette[reg].transmit) = float(v);
}

// Opens the block and reads the file spec into a fresh description with POV-Ray's defaults.
std::shared_ptr<ImageMapDesc> start_block(Parser& p, const PToken& keyword, bool gamma_correct) {
  p.expect_open(keyword);
  auto m = std::make_shared<ImageMapDesc>();
  m->image_type = ImageFileType::png;
  const PToken first = p.peek();
  if (const auto t = file_type_word(first)) m->image_type = *t;
  m->image = parse_image_spec(p, keyword, gamma_correct);
  m->width = m->image->width;
  m->height = m->image->height;
  m->palette = m->image->palette;
  return m;
}

// The rest of a block: its items until '}'; `item` reads the block's own items.
template <class Item>
void read_block(Parser& p, const PToken& keyword, ImageMapDesc& m, bool strict, Item item) {
  for (;;) {
    const PToken k = p.next();
    if (is_text(k, "}")) return;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (k.tok.kind == TokenKind::keyword && (common_image_item(p, k, m, strict) || item(k))) continue;
    p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in '" + std::string(keyword.tok.text) + "'");
  }
}

// The keyword token just read by parse_pattern_start (the blocks are read right after it).
PToken block_keyword(Parser& p, std::string_view name) {
  PToken k;
  k.tok = p.peek().tok;
  k.tok.text = name;
  return k;
}

}  // namespace

std::shared_ptr<const DecodedImage> parse_image_spec(Parser& p, const PToken& keyword, bool gamma_correct) {
  const PToken first = p.next();
  if (is_text(first, "function")) {
    p.fail_unsupported(first.tok, Unsupported{"function", first.tok.loc, std::string(keyword.tok.text)});
  }
  if (is_text(first, "pot") && !first.sym) {
    // Fractint's potential files (a GIF twice as wide holding 16-bit values): no reader here.
    p.fail_unsupported(first.tok, Unsupported{"pot", first.tok.loc, "image file type"});
  }
  std::optional<ImageFileType> type = file_type_word(first);
  std::string name;
  PToken name_at = first;
  if (type) {
    name_at = p.peek();
    name = p.parse_string();
  } else {
    p.unget(first);
    name = p.parse_string();
    // Without an extension POV-Ray reads the default output type, PNG.
    type = std::filesystem::path(name).has_extension() ? image_file_type_of_path(name) : ImageFileType::png;
    if (!type) p.fail(first.tok, "Could not determine valid image file type from extension of '" + name + "'");
  }
  ImageReadOptions options = scene_gamma_options(p, gamma_correct);
  for (;;) {
    if (p.accept_keyword("gamma")) {
      options.gamma_correct = true;
      options.gamma_override = true;
      options.default_gamma = parse_gamma(p);
      const GlobalSettings& g = p.global_settings();
      options.working_gamma.reset();
      if (gamma_correct && (g.has_assumed_gamma || p.version() >= 3.7))
        options.working_gamma = g.has_assumed_gamma ? g.assumed_gamma : 1.0;
      continue;
    }
    if (p.accept_keyword("premultiplied")) {
      options.premultiplied = p.parse_float() != 0.0;
      continue;
    }
    break;
  }
  return p.read_scene_image(name, *type, options, name_at.tok);
}

void parse_image_map_block(Parser& p, PatternDesc& pattern) {
  const PToken keyword = block_keyword(p, "image_map");
  auto m = start_block(p, keyword, true);
  read_block(p, keyword, *m, true, [&](const PToken& k) {
    if (k.tok.text == "filter" || k.tok.text == "transmit") {
      filter_item(p, k, *m);
      return true;
    }
    if (k.tok.text == "alpha") {
      p.warn(k.tok, "Keyword ALPHA discontinued. Use FILTER instead.");
      PToken f = k;
      f.tok.text = "filter";
      filter_item(p, f, *m);
      return true;
    }
    return false;
  });
  pattern.image = m;
}

void parse_bump_map_block(Parser& p, PatternDesc& pattern) {
  const PToken keyword = block_keyword(p, "bump_map");
  auto m = start_block(p, keyword, false);
  read_block(p, keyword, *m, false, [&](const PToken& k) {
    if (k.tok.text != "bump_size") return false;
    m->bump_size = p.parse_float();
    return true;
  });
  pattern.image = m;
}

void parse_image_pattern_block(Parser& p, PatternDesc& pattern) {
  const PToken keyword = block_keyword(p, "image_pattern");
  auto m = start_block(p, keyword, false);
  read_block(p, keyword, *m, false, [&](const PToken& k) {
    if (k.tok.text != "use_alpha") return false;
    m->use = ImageUse::alpha;
    return true;
  });
  pattern.image = m;
}

std::shared_ptr<ImageMapDesc> parse_material_map_image(Parser& p, const PToken& keyword) {
  auto m = start_block(p, keyword, true);
  m->use = ImageUse::material;
  for (;;) {
    const PToken k = p.peek();
    if (is_text(k, "texture") || is_text(k, "}")) return m;
    p.next();
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    const bool item = k.tok.kind == TokenKind::keyword && k.tok.text != "use_color" && k.tok.text != "use_colour" &&
                      k.tok.text != "use_index" && common_image_item(p, k, *m, true);
    if (!item) p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in 'material_map'; expected 'texture'");
  }
}

std::shared_ptr<const DecodedImage> Parser::read_scene_image(const std::string& name, ImageFileType type,
                                                             const ImageReadOptions& options, const Token& at) {
  // POV-Ray tries the name as written, then with the type's extension appended.
  std::string found = name;
  if (!std::filesystem::path(name).has_extension()) {
    const std::string with_ext = name + "." + std::string(type == ImageFileType::jpeg ? "jpg" : image_file_keyword(type));
    std::vector<std::string> dirs = {main_dir_.empty() ? "." : main_dir_};
    dirs.insert(dirs.end(), options_.library_paths.begin(), options_.library_paths.end());
    std::error_code ec;
    bool plain = false;
    for (const std::string& d : dirs) plain = plain || std::filesystem::is_regular_file(std::filesystem::path(d) / name, ec);
    if (!plain) found = with_ext;
  }
  const std::string path = resolve_include(found, at, "image file");
  std::string error;
  std::optional<DecodedImage> image = decode_image(path, type, options, error);
  if (!image) fail(at, error);
  return std::make_shared<const DecodedImage>(std::move(*image));
}

}  // namespace solidray
