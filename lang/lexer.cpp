// The lexer: scans tokens on demand from a byte position, with exact locations; errors are tokens.
#include "lang/lexer.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <unordered_map>
#include <unordered_set>

namespace solidray {

namespace {

// POV-Ray 3.7's reserved words (the ones scenes and the standard includes use). A word on this
// list can never be declared as an identifier, which is how POV-Ray behaves too: each entry was
// checked with `#declare WORD = 1;` against povray 3.7 (the built-in constants such as image_width
// are the only ones it lets a scene redeclare; solidray keeps them reserved).
const std::vector<std::string_view> kKeywords = {
    "aa_level", "aa_threshold", "abs", "absorption", "accuracy", "acos", "acosh", "adaptive",
    "adc_bailout", "agate", "agate_turb", "all", "all_intersections", "alpha", "altitude",
    "always_sample", "ambient", "ambient_light", "angle", "aperture", "append", "arc_angle", "area_light",
    "area_illumination", "array", "asc", "ascii", "asin", "asinh", "assumed_gamma", "atan", "atan2",
    "atanh", "autostop", "average", "b_spline", "background", "bezier_spline", "bicubic_patch",
    "black_hole", "blob", "blue", "blur_samples", "bounded_by", "box", "boxed", "bozo", "break",
    "brick", "brick_size", "brightness", "brilliance", "bump_map", "bump_size", "bumps", "camera",
    "case", "caustics", "ceil", "cells", "charset", "checker", "chr", "circular", "clipped_by", "clock",
    "clock_delta", "clock_on", "collect", "color", "color_map", "colour", "colour_map", "component",
    "composite", "concat", "cone", "confidence", "conic_sweep", "conserve_energy", "contained_by",
    "control0", "control1", "coords", "cos", "cosh", "count", "crackle", "crand", "cube",
    "cubic", "cubic_spline", "cubic_wave", "cutaway_textures", "cylinder", "cylindrical", "datetime",
    "debug", "declare", "default", "defined", "degrees", "density", "density_file", "density_map",
    "dents", "df3", "difference", "diffuse", "dimension_size", "dimensions", "direction", "disc",
    "dispersion", "dispersion_samples", "dist_exp", "distance", "div", "double_illuminate", "eccentricity",
    "else", "elseif", "emission", "end", "error", "error_bound", "evaluate", "exp", "expand_thresholds",
    "exponent", "exterior", "extinction", "face_indices", "facets", "fade_color", "fade_colour",
    "fade_distance", "fade_power", "falloff", "falloff_angle", "false", "fclose", "file_exists",
    "filter", "final_clock", "final_frame", "finish", "fisheye", "flatness", "flip", "floor",
    "focal_point", "fog", "fog_alt", "fog_offset", "fog_type", "fopen", "for", "form", "frame_number",
    "frequency", "fresnel", "function", "gather", "gif", "global_lights", "global_settings", "gradient",
    "granite", "gray", "gray_threshold", "green", "height_field", "hexagon", "hf_gray_16",
    "hierarchy", "hollow", "hypercomplex", "if", "ifdef", "iff", "ifndef", "image_height",
    "image_map", "image_pattern", "image_width", "include", "initial_clock", "initial_frame", "inside",
    "inside_vector", "int", "interior", "interior_texture", "internal", "interpolate", "intersection",
    "intervals", "inverse", "ior", "irid", "irid_wavelength", "isosurface", "jitter", "jpeg", "julia",
    "julia_fractal", "lambda", "lathe", "leopard", "light_group", "light_source", "linear_spline",
    "linear_sweep", "ln", "load_file", "local", "location", "log", "look_at", "looks_like",
    "low_error_factor", "macro", "magnet", "major_radius", "mandel", "map_type", "marble", "material",
    "material_map", "matrix", "max", "max_extent", "max_gradient", "max_intersections", "max_iteration",
    "max_sample", "max_trace", "max_trace_level", "media", "media_attenuation", "media_interaction",
    "merge", "mesh", "mesh2", "metallic", "method", "metric", "min", "min_extent", "minimum_reuse",
    "mod", "mortar", "natural_spline", "nearest_count", "no", "no_bump_scale", "no_image",
    "no_radiosity", "no_reflection", "no_shadow", "noise_generator", "normal", "normal_indices",
    "normal_map", "normal_vectors", "number_of_waves", "object", "octaves", "off", "offset", "omega",
    "omnimax", "on", "once", "onion", "open", "orient", "orientation", "orthographic", "panoramic",
    "parallel", "parametric", "pass_through", "pattern", "perspective", "pgm", "phase", "phong",
    "phong_size", "photons", "pi", "pigment", "pigment_map", "pigment_pattern", "planar", "plane",
    "png", "point_at", "poly", "poly_wave", "polygon", "polynomial", "pot", "pow", "ppm", "precision", "precompute",
    "pretrace_end", "pretrace_start", "prism", "prod", "projected_through", "pwr", "quadratic_spline",
    "quadric", "quartic", "quaternion", "quick_color", "quick_colour", "quilted", "radial", "radians",
    "radiosity", "radius", "rainbow", "ramp_wave", "rand", "range", "ratio", "read", "reciprocal",
    "recursion_limit", "red", "reflection", "reflection_exponent", "refraction", "render", "repeat",
    "rgb", "rgbf", "rgbft", "rgbt", "right", "ripples", "rotate", "roughness", "samples", "save_file",
    "scale", "scallop_wave", "scattering", "seed", "select", "shadowless", "sin", "sine_wave", "sinh",
    "size", "sky", "sky_sphere", "slice", "slope", "slope_map", "smooth", "smooth_triangle", "solid",
    "sor", "spacing", "specular", "sphere", "sphere_sweep", "spherical", "spiral1", "spiral2", "spline",
    "split_union", "spotlight", "spotted", "sqr", "sqrt", "srgb", "srgbf", "srgbft", "srgbt",
    "statistics", "str", "strcmp", "strength", "strlen", "strlwr", "strupr", "sturm", "substr", "sum",
    "superellipsoid", "switch", "sys", "tan", "tanh", "target", "text", "texture", "texture_list",
    "texture_map", "tga", "thickness", "threshold", "tiff", "tightness", "tile2", "tiles", "tolerance",
    "toroidal", "torus", "trace", "transform", "translate", "transmit", "triangle", "triangle_wave", "triangular",
    "true", "ttf", "turb_depth", "turbulence", "type", "u", "u_steps", "ultra_wide_angle", "undef",
    "union", "up", "use_alpha", "use_color", "use_colour", "use_index", "utf8", "uv_indices",
    "uv_mapping", "uv_vectors", "v", "v_steps", "val", "variance", "vaxis_rotate", "vcross", "vdot",
    "version", "vertex_vectors", "vlength", "vnormalize", "vrotate", "vstr", "vturbulence", "warning",
    "warp", "water_level", "waves", "while", "width", "wood", "wrinkles", "write", "x", "y", "yes", "z",
    "t", "bitwise_and", "bitwise_or", "bitwise_xor", "cutaway_textures", "map_type", "subsurface",
    "translucency", "mm_per_unit", "albedo", "brick", "noise_generator", 
    "pavement", "tiling", "form", "premultiplied", "gamma", 
    "interior_texture", "ovus", "blur_samples", "hf_gray_16", "max_intersections", "mesh_camera",
};


// Keywords that are constants, built-in functions and colour terms in expressions.
KeywordRole keyword_role(std::string_view w) {
  static const std::unordered_set<std::string_view> kConstants = {
      "pi", "true", "yes", "on", "false", "no", "off", "x", "y", "z", "t", "u", "v", "clock", "clock_delta",
      "clock_on", "initial_clock", "final_clock", "frame_number", "initial_frame", "final_frame", "image_width",
      "image_height", "version"};
  static const std::unordered_set<std::string_view> kFunctions = {
      "abs", "acos", "acosh", "asin", "asinh", "atan", "atanh", "atan2", "ceil", "cos", "cosh", "degrees", "radians",
      "exp", "floor", "int", "ln", "log", "max", "min", "mod", "div", "pow", "sin", "sinh", "sqrt", "tan", "tanh",
      "select", "vdot", "vcross", "vlength", "vnormalize", "vrotate", "vaxis_rotate", "seed", "rand", "str",
      "concat", "chr", "strlen", "substr", "strupr", "strlwr", "val", "asc", "defined", "dimensions",
      "dimension_size", "file_exists", "strcmp", "vstr", "bitwise_and", "bitwise_or", "bitwise_xor", "sqr",
      "inside", "trace", "min_extent", "max_extent", "vturbulence", "datetime", "prod", "sum", "eval_pigment"};
  static const std::unordered_set<std::string_view> kColors = {"rgb", "rgbf", "rgbt", "rgbft", "srgb", "srgbf",
                                                               "srgbt", "srgbft", "color", "colour"};
  if (kConstants.count(w)) return KeywordRole::constant;
  if (kFunctions.count(w)) return KeywordRole::function;
  if (kColors.count(w)) return KeywordRole::color;
  return KeywordRole::other;
}

// A directive's index in kDirectiveNames + 1, 0 for an unknown name: running it then needs no
// string compares. Out of line, to keep the scanner's hot loop small.
[[gnu::noinline]] uint32_t directive_id(std::string_view name) {
  const auto* found = std::find(std::begin(kDirectiveNames), std::end(kDirectiveNames), name);
  return found == std::end(kDirectiveNames) ? 0 : static_cast<uint32_t>(found - std::begin(kDirectiveNames)) + 1;
}

bool is_ident_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_ident_char(char c) { return is_ident_start(c) || (c >= '0' && c <= '9'); }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Scans tokens from a position; tracks line and column as it goes so every token gets an exact location.
class Scanner {
 public:
  Scanner(std::string_view text, int file, LexPos at)
      : text_(text), file_(file), pos_(at.offset), line_(at.line), col_(at.col) {}

  LexPos position() const { return {static_cast<uint32_t>(pos_), line_, col_}; }

  Token next() {
    Token err;
    if (!skip_trivia(&err)) {
      pos_ = text_.size();
      return err;
    }
    SourceLoc start = here();
    if (pos_ >= text_.size()) return make(TokenKind::end_of_file, start);
    char c = peek();
    if (is_digit(c) || (c == '.' && is_digit(peek(1)))) return number(start);
    if (is_ident_start(c)) {
      while (is_ident_char(peek())) advance();
      Token t = make(TokenKind::identifier, start);
      // One table lookup decides keyword-ness and the expression role (hot in loops, which re-lex).
      struct Entry {
        KeywordRole role;
        uint32_t index;
      };
      static const std::unordered_map<std::string_view, Entry> kTable = [] {
        std::unordered_map<std::string_view, Entry> m;
        for (size_t i = 0; i < kKeywords.size(); i++)
          m.emplace(kKeywords[i], Entry{keyword_role(kKeywords[i]), static_cast<uint32_t>(i)});
        return m;
      }();
      auto it = kTable.find(t.text);
      if (it != kTable.end()) {
        t.kind = TokenKind::keyword;
        t.role = it->second.role;
        t.id = it->second.index;
      } else {
        t.id = name_hash(t.text);
      }
      return t;
    }
    if (c == '"') return string(start);
    if (c == '#') {
      advance();
      while (peek() == ' ' || peek() == '\t') advance();
      // A '#' with no name is a directive token with an empty name; POV-Ray ignores it (the
      // parser warns).
      if (!is_ident_start(peek())) return make(TokenKind::directive, start);
      const size_t name_start = pos_;
      while (is_ident_char(peek())) advance();
      Token t = make(TokenKind::directive, start);
      t.id = directive_id(text_.substr(name_start, pos_ - name_start));
      return t;
    }
    advance();
    // Two-character operators first.
    if ((c == '<' || c == '>' || c == '!') && peek() == '=') advance();
    switch (c) {
      case '{': case '}': case '(': case ')': case '[': case ']': case '<': case '>': case ',':
      case ';': case '=': case '+': case '-': case '*': case '/': case '!': case '&': case '|':
      case '?': case ':': case '.':
        return make(TokenKind::symbol, start);
      default:
        break;
    }
    // Multi-byte UTF-8 characters become one error token.
    while (pos_ < text_.size() && (static_cast<unsigned char>(peek()) & 0xC0) == 0x80) advance();
    return error(start, "unexpected character");
  }

 private:
  std::string_view text_;
  int file_;
  size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;

  char peek(size_t ahead = 0) const { return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0'; }
  void advance() {
    if (text_[pos_] == '\n') {
      line_++;
      col_ = 1;
    } else {
      col_++;
    }
    pos_++;
  }
  SourceLoc here() const { return {file_, line_, col_, static_cast<uint32_t>(pos_)}; }

  Token make(TokenKind kind, SourceLoc start) const {
    Token t;
    t.kind = kind;
    t.loc = start;
    t.text = text_.substr(start.offset, pos_ - start.offset);
    return t;
  }
  Token error(SourceLoc start, const char* message) const {
    Token t = make(TokenKind::error, start);
    t.error = message;
    return t;
  }

  // Skips whitespace and comments; returns an error token for an unterminated block comment.
  bool skip_trivia(Token* err) {
    for (;;) {
      char c = peek();
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
        advance();
      } else if (c == '/' && peek(1) == '/') {
        while (pos_ < text_.size() && peek() != '\n') advance();
      } else if (c == '/' && peek(1) == '*') {
        // POV-Ray block comments nest.
        SourceLoc start = here();
        int depth = 0;
        do {
          if (peek() == '/' && peek(1) == '*') {
            depth++;
            advance();
            advance();
          } else if (peek() == '*' && peek(1) == '/') {
            depth--;
            advance();
            advance();
          } else {
            advance();
          }
        } while (depth > 0 && pos_ < text_.size());
        if (depth > 0) {
          Token t;
          t.kind = TokenKind::error;
          t.loc = start;
          t.text = text_.substr(start.offset, 2);
          t.error = "unterminated '/*' comment";
          *err = t;
          return false;
        }
      } else {
        return true;
      }
    }
  }

  Token number(SourceLoc start) {
    while (is_digit(peek())) advance();
    if (peek() == '.' && !(peek(1) == '.')) {
      advance();
      while (is_digit(peek())) advance();
    }
    if ((peek() == 'e' || peek() == 'E') &&
        (is_digit(peek(1)) || ((peek(1) == '+' || peek(1) == '-') && is_digit(peek(2))))) {
      advance();
      if (peek() == '+' || peek() == '-') advance();
      while (is_digit(peek())) advance();
    }
    Token t = make(TokenKind::number, start);
    std::string buf(t.text);
    t.number = std::strtod(buf.c_str(), nullptr);
    return t;
  }

  Token string(SourceLoc start) {
    advance();  // opening quote
    while (pos_ < text_.size() && peek() != '"') {
      if (peek() == '\n') return error(start, "missing closing '\"' at the end of the line");
      if (peek() == '\\' && pos_ + 1 < text_.size()) advance();
      advance();
    }
    if (pos_ >= text_.size()) return error(start, "missing closing '\"'");
    advance();
    return make(TokenKind::string, start);
  }

};

}  // namespace

Token lex_next(std::string_view text, int file_id, LexPos& pos) {
  Scanner sc(text, file_id, pos);
  Token t = sc.next();
  pos = sc.position();
  return t;
}

std::vector<Token> lex(std::string_view text, int file_id) {
  std::vector<Token> out;
  LexPos pos;
  for (;;) {
    out.push_back(lex_next(text, file_id, pos));
    if (out.back().kind == TokenKind::end_of_file) return out;
  }
}

SourceLoc token_end(const Token& t) {
  SourceLoc end = t.loc;
  end.offset += static_cast<uint32_t>(t.text.size());
  end.col += static_cast<int>(t.text.size());
  return end;
}

std::string_view directive_name(const Token& t) {
  std::string_view s = t.text;
  size_t i = 1;
  while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) i++;
  return s.substr(i);
}

void append_utf8(std::string& out, unsigned code) {
  if (code < 0x80) {
    out += static_cast<char>(code);
  } else if (code < 0x800) {
    out += static_cast<char>(0xC0 | (code >> 6));
    out += static_cast<char>(0x80 | (code & 0x3F));
  } else {
    out += static_cast<char>(0xE0 | (code >> 12));
    out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (code & 0x3F));
  }
}

std::string decode_string(std::string_view quoted, bool* bad_escape) {
  std::string out;
  std::string_view s = quoted.substr(1, quoted.size() >= 2 ? quoted.size() - 2 : 0);
  for (size_t i = 0; i < s.size(); i++) {
    if (s[i] != '\\' || i + 1 >= s.size()) {
      out += s[i];
      continue;
    }
    char e = s[++i];
    switch (e) {
      case 'n': out += '\n'; break;
      case 't': out += '\t'; break;
      case 'r': out += '\r'; break;
      case 'a': out += '\a'; break;
      case 'b': out += '\b'; break;
      case 'f': out += '\f'; break;
      case 'v': out += '\v'; break;
      case '\\': out += '\\'; break;
      case '"': out += '"'; break;
      case '\'': out += '\''; break;
      case 'u': {
        // \uXXXX: four hex digits, encoded as UTF-8.
        unsigned code = 0;
        if (i + 4 < s.size() + 0 && std::from_chars(s.data() + i + 1, s.data() + i + 5, code, 16).ec == std::errc()) {
          i += 4;
          append_utf8(out, code);
        } else if (bad_escape) {
          *bad_escape = true;
        }
        break;
      }
      default:
        // POV-Ray keeps the backslash and the character for an unknown escape (Windows paths).
        out += '\\';
        out += e;
        if (bad_escape) *bad_escape = true;
        break;
    }
  }
  return out;
}

bool is_keyword(std::string_view word) {
  static const std::unordered_set<std::string_view> set(kKeywords.begin(), kKeywords.end());
  return set.count(word) != 0;
}

const std::vector<std::string_view>& all_keywords() { return kKeywords; }
const std::vector<std::string_view>& all_directives() {
  static const std::vector<std::string_view> names(std::begin(kDirectiveNames), std::end(kDirectiveNames));
  return names;
}

}  // namespace solidray
