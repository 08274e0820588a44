// TrueType fonts through FreeType, laid out as POV-Ray 3.7's text { } lays them out (its
// truetype.cpp, read for the rules, and min_extent/max_extent measured from povray in
// tests/lang/extents_test.cpp). FreeType supplies the outlines, character maps, advances and
// kerning; the rules POV-Ray adds are here:
// - a character is looked up in the first character map (format 0, 4 or 6) of the platforms in
//   the charset's order; in a format 4 map a character below 0x100 that is missing is looked up
//   again at 0xF000 + code (symbol fonts);
// - the space character ' ' has no outline and a box of zero size at its origin, whatever the font
//   holds; another character whose glyph is empty takes the outline of the next glyph in the file
//   (POV-Ray reads the glyph data where the empty glyph's would start) but keeps its own metrics;
// - glyphs are kept by character and then by glyph index, so the first character to use a glyph
//   decides what it looks like;
// - the first glyph's left edge (the smaller of its left side bearing and its outline's extent) is
//   put at x = 0 and the pen at its advance minus its left side bearing; every later glyph's left
//   edge goes to pen + its left side bearing + the kerning with the glyph before (never below one
//   em to the left), then the pen moves by its advance + that kerning; `offset` is added to the pen
//   after every character, and its z is not used;
// - contours are read point by point, a contour's first point taken as on the curve, two off-curve
//   points implying the on-curve point between them.
#include "geometry/font.h"

#include <ft2build.h>
#include FT_FREETYPE_H
#include FT_TRUETYPE_TABLES_H
#include FT_TRUETYPE_TAGS_H
#include FT_OUTLINE_H

#include <algorithm>

namespace solidray {

namespace {

// The platform search order of POV-Ray's character-map lookup per charset.
constexpr int kAsciiPlatforms[4] = {1, 3, 0, 3};
constexpr int kUtf8Platforms[4] = {0, 3, 1, 3};

// A big-endian 16-bit value of a font table.
int read_u16(const std::vector<unsigned char>& t, size_t at) { return at + 1 < t.size() ? (t[at] << 8) | t[at + 1] : 0; }
int read_s16(const std::vector<unsigned char>& t, size_t at) { return int16_t(read_u16(t, at)); }

// The table of a face, empty when the font has none.
std::vector<unsigned char> sfnt_table(FT_Face face, FT_ULong tag) {
  FT_ULong length = 0;
  if (FT_Load_Sfnt_Table(face, tag, 0, nullptr, &length) != 0) return {};
  std::vector<unsigned char> table(length);
  if (FT_Load_Sfnt_Table(face, tag, 0, table.data(), &length) != 0) return {};
  return table;
}

// A glyph made for a character: its shape and the metrics that place it.
struct CachedGlyph {
  uint32_t character = 0;
  unsigned index = 0;
  std::shared_ptr<const GlyphShape> shape;
  int advance = 0, lsb = 0;  // font units, from the glyph's own horizontal metrics
};

}  // namespace

struct FontFile::Impl {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  FT_CharMap charmap = nullptr;  // the map characters are looked up in (none: every glyph is 0)
  bool symbol_retry = false;     // a format 4 map: look up missing codes < 0x100 at 0xF000 + code
  double em = 1000.0;
  std::vector<unsigned char> hmtx;
  int long_metrics = 0;  // hhea's numberOfHMetrics
  std::vector<CachedGlyph> glyphs;

  ~Impl() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }

  // The advance and left side bearing of a glyph (hmtx: the last advance repeats past the long
  // metrics).
  void metrics(unsigned g, int& advance, int& lsb) const {
    const int n = std::max(long_metrics, 1);
    const unsigned last = unsigned(n - 1);
    advance = read_u16(hmtx, 4 * std::min(g, last));
    lsb = g < unsigned(n) ? read_s16(hmtx, 4 * g + 2) : read_s16(hmtx, 4 * size_t(n) + 2 * (g - n));
  }

  unsigned char_index(uint32_t c) const {
    if (!charmap) return 0;
    unsigned g = FT_Get_Char_Index(face, c);
    if (g == 0 && symbol_retry && c < 0x100) g = FT_Get_Char_Index(face, c + 0xF000);
    return g;
  }

  // Loads a glyph's unhinted outline in font units; false when it has no contours.
  bool load_outline(unsigned g) const {
    if (FT_Load_Glyph(face, g, FT_LOAD_NO_SCALE | FT_LOAD_NO_HINTING | FT_LOAD_NO_BITMAP | FT_LOAD_IGNORE_TRANSFORM))
      return false;
    return face->glyph->format == FT_GLYPH_FORMAT_OUTLINE && face->glyph->outline.n_contours > 0;
  }

  std::shared_ptr<const GlyphShape> make_shape(uint32_t c, unsigned g) const;
  const CachedGlyph& glyph_for(uint32_t c);
};

// The glyph's outline with its left edge at x = 0, in em units, and POV-Ray's box of it.
std::shared_ptr<const GlyphShape> FontFile::Impl::make_shape(uint32_t c, unsigned g) const {
  auto shape = std::make_shared<GlyphShape>();
  if (c == ' ') return shape;
  unsigned data = g;  // an empty glyph takes the next glyph's outline, as POV-Ray reads it
  while (!load_outline(data))
    if (++data >= unsigned(face->num_glyphs)) return shape;
  const FT_Outline& o = face->glyph->outline;
  FT_BBox box;
  FT_Outline_Get_CBox(&o, &box);
  // FreeType moves the outline so that the glyph header's xMin sits at the left side bearing;
  // POV-Ray's left edge is the smaller of the header's xMin and the outline's.
  int advance, lsb;
  metrics(data, advance, lsb);
  const double left = double(std::min<FT_Pos>(box.xMin, lsb));
  auto at = [&](int i) { return Vec2((double(o.points[i].x) - left) / em, double(o.points[i].y) / em); };
  auto on = [&](int i) { return FT_CURVE_TAG(o.tags[i]) == FT_CURVE_TAG_ON; };
  std::vector<OutlinePiece> pieces;
  int first = 0;
  for (int k = 0; k < o.n_contours; k++) {
    const int last = o.contours[k], n = last - first + 1;
    // Point j of the contour, the first again after the last.
    auto point = [&](int j) { return at(first + (j == n ? 0 : j)); };
    auto is_on = [&](int j) { return on(first + (j == n ? 0 : j)); };
    Vec2 from = point(0);
    for (int j = 1; j <= n; j++) {
      if (is_on(j)) {
        if (point(j) != from) pieces.push_back(line_piece(from, point(j)));
        from = point(j);
        continue;
      }
      const Vec2 control = point(j);
      Vec2 to = j == n ? point(0) : point(j + 1);
      if (j < n && !is_on(j + 1)) to = 0.5 * (control + to);
      pieces.push_back(quadratic_bezier_piece(from, control, to));
      from = to;
    }
    first = last + 1;
  }
  shape->outline = make_outline(pieces);
  shape->lo = Vec2(0.0, double(box.yMin) / em);
  shape->hi = Vec2((double(box.xMax) - left) / em, double(box.yMax) / em);
  return shape;
}

// POV-Ray's glyph cache: by character first, then by glyph index.
const CachedGlyph& FontFile::Impl::glyph_for(uint32_t c) {
  for (const CachedGlyph& cg : glyphs)
    if (cg.character == c) return cg;
  const unsigned g = char_index(c);
  for (const CachedGlyph& cg : glyphs)
    if (cg.index == g) return cg;
  CachedGlyph cg;
  cg.character = c;
  cg.index = g;
  cg.shape = make_shape(c, g);
  metrics(g, cg.advance, cg.lsb);
  glyphs.push_back(std::move(cg));
  return glyphs.back();
}

FontFile::FontFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FontFile::~FontFile() = default;

std::unique_ptr<FontFile> FontFile::open(const std::string& path, FontCharset charset, std::string& error) {
  auto impl = std::make_unique<Impl>();
  if (FT_Init_FreeType(&impl->library) != 0) {
    error = "FreeType cannot start";
    return nullptr;
  }
  if (FT_New_Face(impl->library, path.c_str(), 0, &impl->face) != 0) {
    error = "FreeType cannot read it as a font";
    return nullptr;
  }
  FT_Face face = impl->face;
  impl->hmtx = sfnt_table(face, TTAG_hmtx);
  const auto* hhea = static_cast<const TT_HoriHeader*>(FT_Get_Sfnt_Table(face, FT_SFNT_HHEA));
  FT_ULong glyf_length = 0;
  if (!FT_IS_SFNT(face) || FT_Load_Sfnt_Table(face, TTAG_glyf, 0, nullptr, &glyf_length) != 0 || !hhea ||
      impl->hmtx.empty() || face->units_per_EM == 0) {
    error = "it is not a TrueType font with glyph outlines (POV-Ray reads only those)";
    return nullptr;
  }
  impl->long_metrics = hhea->number_Of_HMetrics;
  impl->em = face->units_per_EM;
  const int* order = charset == FontCharset::ascii ? kAsciiPlatforms : kUtf8Platforms;
  for (int j = 0; j < 4 && !impl->charmap; j++)
    for (int m = 0; m < face->num_charmaps && !impl->charmap; m++) {
      FT_CharMap cm = face->charmaps[m];
      const long format = FT_Get_CMap_Format(cm);
      if (cm->platform_id != order[j] || (format != 0 && format != 4 && format != 6)) continue;
      impl->charmap = cm;
      impl->symbol_retry = format == 4;
    }
  if (impl->charmap) FT_Set_Charmap(face, impl->charmap);
  return std::unique_ptr<FontFile>(new FontFile(std::move(impl)));
}

std::vector<PlacedGlyph> FontFile::layout(const std::vector<uint32_t>& chars, const Vec3& offset) {
  std::vector<PlacedGlyph> out;
  const double unit = 1.0 / impl_->em;
  Vec3 pen(0.0);
  unsigned previous = 0;
  for (size_t i = 0; i < chars.size(); i++) {
    const CachedGlyph& g = impl_->glyph_for(chars[i]);
    if (i == 0) {
      out.push_back({g.shape, Vec2(0.0)});
      pen.x = (g.advance - g.lsb) * unit;
    } else {
      FT_Vector kern{0, 0};
      if (FT_HAS_KERNING(impl_->face)) FT_Get_Kerning(impl_->face, previous, g.index, FT_KERNING_UNSCALED, &kern);
      const double k = std::max(double(kern.x), -impl_->em);
      out.push_back({g.shape, Vec2(pen.x + (g.lsb + k) * unit, pen.y)});
      pen.x += (g.advance + k) * unit;
    }
    pen += offset;
    previous = g.index;
  }
  return out;
}

}  // namespace solidray
