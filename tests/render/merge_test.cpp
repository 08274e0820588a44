// Regions, the tile layout, part records, coverage: the pieces merge puts together.
#include "render/merge.h"

#include <catch2/catch.hpp>

#include <vector>

using namespace solidray;

TEST_CASE("merge: every tile layout covers the picture exactly once", "[render][merge]") {
  const std::vector<std::pair<int, int>> sizes = {{160, 120}, {1280, 960}, {7, 3}, {1, 1}, {3, 200}, {8000, 6000}};
  for (const auto& [w, h] : sizes)
    for (int n : {1, 2, 3, 4, 5, 7, 12, 16, 17, 64, 100}) {
      if (n > max_tiles(w, h)) continue;
      std::vector<PixelRect> tiles;
      for (int i = 0; i < n; i++) {
        const PixelRect t = tile_rect(i, n, w, h);
        CHECK(rect_area(t) > 0);
        tiles.push_back(t);
      }
      const Coverage c = check_coverage(tiles, w, h);
      INFO(w << "x" << h << " in " << n << " tiles");
      CHECK(c.missing.empty());
      CHECK(c.overlapping.empty());
    }
}

TEST_CASE("merge: tiles are near square, row by row from the top left", "[render][merge]") {
  CHECK(tile_rect(0, 4, 160, 120) == PixelRect{0, 0, 80, 60});
  CHECK(tile_rect(1, 4, 160, 120) == PixelRect{80, 0, 160, 60});
  CHECK(tile_rect(3, 4, 160, 120) == PixelRect{80, 60, 160, 120});
  CHECK(tile_rect(0, 1, 160, 120) == PixelRect{0, 0, 160, 120});
  // 3 tiles of a 4:3 picture: two rows, the first with two tiles.
  CHECK(tile_rect(0, 3, 160, 120) == PixelRect{0, 0, 80, 60});
  CHECK(tile_rect(2, 3, 160, 120) == PixelRect{0, 60, 160, 120});
}

TEST_CASE("merge: coverage names missing and overlapping rectangles", "[render][merge]") {
  const Coverage gap = check_coverage({{0, 0, 80, 60}, {80, 0, 160, 60}, {0, 60, 80, 120}}, 160, 120);
  REQUIRE(gap.missing.size() == 1);
  CHECK(gap.missing[0] == PixelRect{80, 60, 160, 120});
  CHECK(gap.overlapping.empty());
  const Coverage twice = check_coverage({{0, 0, 100, 120}, {60, 0, 160, 120}}, 160, 120);
  CHECK(twice.missing.empty());
  REQUIRE(twice.overlapping.size() == 1);
  CHECK(twice.overlapping[0] == PixelRect{60, 0, 100, 120});
  const Coverage none = check_coverage({}, 16, 8);
  REQUIRE(none.missing.size() == 1);
  CHECK(none.missing[0] == PixelRect{0, 0, 16, 8});
}

TEST_CASE("merge: regions and tiles read as written, and nothing else", "[render][merge]") {
  CHECK(parse_region("0,10,20,30") == PixelRect{0, 10, 20, 30});
  CHECK_FALSE(parse_region("0,10,20"));
  CHECK_FALSE(parse_region("0,10,20,30,"));
  CHECK_FALSE(parse_region("a,b,c,d"));
  CHECK(parse_tile("3/16") == std::make_pair(3, 16));
  CHECK_FALSE(parse_tile("3/"));
  CHECK_FALSE(parse_tile("3of16"));
}

TEST_CASE("merge: POV-Ray's +SC +EC +SR +ER, as pixels and as fractions", "[render][merge]") {
  std::string error;
  // 1-based inclusive pixel numbers (view.cpp): +SC11 +EC20 is columns 10..19.
  PovRegion pixels;
  pixels.start_column = 11;
  pixels.end_column = 20;
  pixels.start_row = 1;
  pixels.end_row = 60;
  CHECK(resolve_pov_region(pixels, 160, 120, error) == PixelRect{10, 0, 20, 60});
  // Fractions: a start below 1 and an end up to 1 are shares of the size; +EC1.0 is the last column.
  PovRegion shares;
  shares.start_column = 0.25;
  shares.end_column = 1.0;
  shares.start_row = 0.5;
  CHECK(resolve_pov_region(shares, 160, 120, error) == PixelRect{40, 60, 160, 120});
  PovRegion outside;
  outside.start_row = 200;
  CHECK_FALSE(resolve_pov_region(outside, 160, 120, error));
  CHECK(error.find("start column or row") != std::string::npos);
}

TEST_CASE("merge: a part record reads back as written, and a damaged one does not", "[render][merge]") {
  PartInfo p;
  p.full_width = 160;
  p.full_height = 120;
  p.region = {80, 0, 160, 60};
  p.frame = 7;
  p.fingerprint = "0123456789abcdef";
  const std::string text = part_text(p);
  const std::optional<PartInfo> back = parse_part_text(text);
  REQUIRE(back);
  CHECK(back->full_width == 160);
  CHECK(back->full_height == 120);
  CHECK(back->region == p.region);
  CHECK(back->frame == 7);
  CHECK(back->fingerprint == p.fingerprint);
  CHECK_FALSE(parse_part_text(text + " extra"));
  CHECK_FALSE(parse_part_text("solidray-part 2" + text.substr(15)));
  CHECK_FALSE(parse_part_text("Software solidray"));
}
