// TrueType fonts for text { }, read with FreeType (only geometry/font.cpp sees it), and POV-Ray
// 3.7's layout of a string in one: glyphs 1 unit per em, the first glyph's left edge at x = 0, the
// pen moved by each glyph's advance and the font's kerning, plus the text's offset per character.
#pragma once

#include "geometry/primitives.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace solidray {

// The scene's character set, which decides the order POV-Ray searches a font's character maps in
// (ascii: Macintosh first, then Microsoft, then Unicode; utf8: Unicode, Microsoft, Macintosh).
enum class FontCharset : uint8_t { ascii, utf8 };

// One glyph of a laid-out string and where its origin goes (in the plane z = 0).
struct PlacedGlyph {
  std::shared_ptr<const GlyphShape> shape;
  Vec2 origin{0.0};
};

// An open font file and the glyphs made of it so far (shared by every text that uses them). One
// parse owns it; it is not for concurrent use.
class FontFile {
 public:
  // Opens a font for a charset (the charset of its first use stays, as in POV-Ray); nothing, with
  // `error` saying why, when FreeType cannot read it or it holds no TrueType outlines.
  static std::unique_ptr<FontFile> open(const std::string& path, FontCharset charset, std::string& error);
  ~FontFile();
  // POV-Ray's layout of the characters (code points), `offset` added to the pen after each.
  std::vector<PlacedGlyph> layout(const std::vector<uint32_t>& chars, const Vec3& offset);

 private:
  struct Impl;
  explicit FontFile(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace solidray
