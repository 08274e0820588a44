#include "render/merge.h"

#include "lang/diagnostics.h"
#include "render/cli.h"
#include "render/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace solidray {
namespace {

// Reads a whole number at `s`, moving past it; false when there is none.
bool read_int(const char*& s, int& value) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (end == s || errno != 0 || v < -(1L << 30) || v > (1L << 30)) return false;
  value = int(v);
  s = end;
  return true;
}

// Reads `count` whole numbers separated by `sep` and nothing else.
bool read_ints(const std::string& text, char sep, int* values, int count) {
  const char* s = text.c_str();
  for (int i = 0; i < count; i++) {
    if (i > 0 && *s++ != sep) return false;
    if (!read_int(s, values[i])) return false;
  }
  return *s == '\0';
}

// The number of tile rows: close to square tiles, and no row with more tiles than pixels.
int tile_rows(int count, int width, int height) {
  int rows = int(std::lround(std::sqrt(double(count) * height / width)));
  rows = std::clamp(rows, 1, std::min(count, height));
  while (rows < height && (count + rows - 1) / rows > width) rows++;
  return rows;
}

// FNV-1a, 64 bits: fast, and enough to tell renders apart (not a defence against forgery).
struct Fnv64 {
  uint64_t h = 1469598103934665603ULL;
  void add(std::string_view bytes) {
    for (char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  }
  void add_field(std::string_view name, std::string_view value) {
    add(name);
    add("=");
    add(std::to_string(value.size()));  // lengths keep fields from running into each other
    add(":");
    add(value);
    add("\n");
  }
};

std::string number_text(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

// Rows of cells with a count, turned into rectangles: runs along each row band, and runs with the
// same columns in adjacent bands joined.
std::vector<PixelRect> cells_to_rects(const std::vector<int>& xs, const std::vector<int>& ys,
                                      const std::vector<int>& counts, bool (*wanted)(int)) {
  std::vector<PixelRect> done, open;
  const size_t nx = xs.size() - 1;
  for (size_t j = 0; j + 1 < ys.size(); j++) {
    std::vector<PixelRect> next;
    for (size_t i = 0; i < nx;) {
      if (!wanted(counts[j * nx + i])) {
        i++;
        continue;
      }
      size_t k = i;
      while (k < nx && wanted(counts[j * nx + k])) k++;
      PixelRect run{xs[i], ys[j], xs[k], ys[j + 1]};
      auto same = std::find_if(open.begin(), open.end(),
                               [&](const PixelRect& r) { return r.x0 == run.x0 && r.x1 == run.x1; });
      if (same != open.end()) {
        run.y0 = same->y0;
        open.erase(same);
      }
      next.push_back(run);
      i = k;
    }
    done.insert(done.end(), open.begin(), open.end());
    open = std::move(next);
  }
  done.insert(done.end(), open.begin(), open.end());
  std::sort(done.begin(), done.end(), [](const PixelRect& a, const PixelRect& b) {
    return a.y0 != b.y0 ? a.y0 < b.y0 : a.x0 < b.x0;
  });
  return done;
}

// Up to `limit` rectangles as text, with "and N more".
std::string list_rects(const std::vector<PixelRect>& rects, size_t limit = 8) {
  std::string out;
  for (size_t i = 0; i < rects.size() && i < limit; i++) out += (i ? "; " : "") + describe_rect(rects[i]);
  if (rects.size() > limit) out += "; and " + std::to_string(rects.size() - limit) + " more";
  return out;
}

}  // namespace

PixelRect tile_rect(int index, int count, int width, int height) {
  const int rows = tile_rows(count, width, height);
  // Row r holds count / rows tiles, one more for the first count % rows rows.
  int row = 0, first = 0;
  for (;; row++) {
    const int in_row = count / rows + (row < count % rows ? 1 : 0);
    if (index < first + in_row || row == rows - 1) break;
    first += in_row;
  }
  const int in_row = count / rows + (row < count % rows ? 1 : 0);
  const int column = index - first;
  const int64_t w = width, h = height;
  return {int(column * w / in_row), int(row * h / rows), int((column + 1) * w / in_row), int((row + 1) * h / rows)};
}

int max_tiles(int width, int height) { return int(std::min<int64_t>(int64_t(width) * height, 1 << 20)); }

std::optional<PixelRect> parse_region(const std::string& text) {
  int v[4];
  if (!read_ints(text, ',', v, 4)) return std::nullopt;
  return PixelRect{v[0], v[1], v[2], v[3]};
}

std::optional<std::pair<int, int>> parse_tile(const std::string& text) {
  int v[2];
  if (!read_ints(text, '/', v, 2)) return std::nullopt;
  return std::make_pair(v[0], v[1]);
}

std::string describe_rect(const PixelRect& r) {
  return std::to_string(r.x0) + "," + std::to_string(r.y0) + "," + std::to_string(r.x1) + "," + std::to_string(r.y1);
}

std::optional<PixelRect> resolve_pov_region(const PovRegion& pov, int width, int height, std::string& error) {
  // POV-Ray reads the values in single precision; a start in [0, 1) and an end in [0, 1] are
  // fractions of the size, anything else a 1-based pixel number (view.cpp).
  auto start = [](std::optional<double> v, int size) {
    const double f = double(float(v.value_or(1.0)));
    return f >= 0.0 && f < 1.0 ? int(size * f) : int(f) - 1;
  };
  auto end = [](std::optional<double> v, int size) {
    const double f = double(float(v.value_or(size)));
    return f >= 0.0 && f <= 1.0 ? int(size * f) : int(f);  // one past POV-Ray's inclusive last pixel
  };
  const PixelRect r{start(pov.start_column, width), start(pov.start_row, height), end(pov.end_column, width),
                    end(pov.end_row, height)};
  if (r.x0 < 0 || r.y0 < 0 || r.x0 >= width || r.y0 >= height) {
    error = "the start column or row (+SC, +SR) is outside the " + std::to_string(width) + "x" +
            std::to_string(height) + " picture";
    return std::nullopt;
  }
  if (r.x1 > width || r.y1 > height || r.x1 <= r.x0 || r.y1 <= r.y0) {
    error = "the end column or row (+EC, +ER) is outside the " + std::to_string(width) + "x" +
            std::to_string(height) + " picture or before the start";
    return std::nullopt;
  }
  return r;
}

std::string part_text(const PartInfo& p) {
  return "solidray-part 1 full=" + std::to_string(p.full_width) + "," + std::to_string(p.full_height) +
         " region=" + describe_rect(p.region) + " frame=" + std::to_string(p.frame) + " fingerprint=" + p.fingerprint;
}

std::optional<PartInfo> parse_part_text(const std::string& text) {
  std::istringstream in(text);
  std::string magic, version, full, region, frame, fingerprint, extra;
  if (!(in >> magic >> version >> full >> region >> frame >> fingerprint) || (in >> extra)) return std::nullopt;
  if (magic != "solidray-part" || version != "1") return std::nullopt;
  auto field = [](const std::string& word, const char* name) -> std::optional<std::string> {
    const size_t n = std::strlen(name);
    if (word.compare(0, n, name) != 0 || word.size() <= n || word[n] != '=') return std::nullopt;
    return word.substr(n + 1);
  };
  PartInfo p;
  int size[2];
  const auto f = field(full, "full"), r = field(region, "region"), fr = field(frame, "frame"),
             fp = field(fingerprint, "fingerprint");
  if (!f || !r || !fr || !fp || !read_ints(*f, ',', size, 2) || !read_ints(*fr, ',', &p.frame, 1)) return std::nullopt;
  const auto rect = parse_region(*r);
  if (!rect || fp->empty()) return std::nullopt;
  p.full_width = size[0];
  p.full_height = size[1];
  p.region = *rect;
  p.fingerprint = *fp;
  return p;
}

std::string render_fingerprint(const SourceManager& sources, const ParseOptions& parse, const RenderOptions& render) {
  Fnv64 h;
  h.add_field("solidray", SOLIDRAY_VERSION);
  // File contents in the order the parse read them; their names are left out, so that a scene
  // given by another path (a cluster node's absolute one) has the same fingerprint.
  for (int i = 0; i < sources.size(); i++) h.add_field("file", sources.file(i).text);
  for (const auto& [name, value] : parse.defines) h.add_field("define", name + "=" + value);
  h.add_field("image", std::to_string(parse.image_width) + "x" + std::to_string(parse.image_height));
  for (double v : {parse.clock, parse.clock_on ? 1.0 : 0.0, parse.clock_delta, parse.initial_clock, parse.final_clock,
                   parse.frame_number, parse.initial_frame, parse.final_frame})
    h.add_field("animation", number_text(v));
  h.add_field("size", std::to_string(render.width) + "x" + std::to_string(render.height));
  h.add_field("aa", render.antialias ? "on" : "off");
  for (double v : {render.aa_threshold, double(render.aa_method), double(render.aa_depth), render.jitter,
                   double(render.max_trace_level), double(render.spp)})
    h.add_field("option", number_text(v));
  char hex[20];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h.h));
  return hex;
}

Coverage check_coverage(const std::vector<PixelRect>& rects, int width, int height) {
  // The rectangles' edges cut the picture into cells that every rectangle covers whole or not at
  // all; a 2-D difference array over the cells counts the covers in O(cells + rectangles).
  std::vector<int> xs{0, width}, ys{0, height};
  for (const PixelRect& r : rects) {
    xs.insert(xs.end(), {r.x0, r.x1});
    ys.insert(ys.end(), {r.y0, r.y1});
  }
  for (std::vector<int>* v : {&xs, &ys}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  const size_t nx = xs.size() - 1, ny = ys.size() - 1;
  std::vector<int> counts(nx * ny, 0), diff((nx + 1) * (ny + 1), 0);
  auto at = [&](const std::vector<int>& v, int value) { return size_t(std::lower_bound(v.begin(), v.end(), value) - v.begin()); };
  for (const PixelRect& r : rects) {
    if (r.x1 <= r.x0 || r.y1 <= r.y0) continue;
    const size_t i0 = at(xs, r.x0), i1 = at(xs, r.x1), j0 = at(ys, r.y0), j1 = at(ys, r.y1);
    diff[j0 * (nx + 1) + i0]++;
    diff[j0 * (nx + 1) + i1]--;
    diff[j1 * (nx + 1) + i0]--;
    diff[j1 * (nx + 1) + i1]++;
  }
  for (size_t j = 0; j < ny; j++)
    for (size_t i = 0; i < nx; i++) {
      int c = diff[j * (nx + 1) + i];
      if (i > 0) c += diff[j * (nx + 1) + i - 1];
      if (j > 0) c += diff[(j - 1) * (nx + 1) + i];
      if (i > 0 && j > 0) c -= diff[(j - 1) * (nx + 1) + i - 1];
      diff[j * (nx + 1) + i] = c;  // in place: the prefix sum
      counts[j * nx + i] = c;
    }
  Coverage coverage;
  coverage.missing = cells_to_rects(xs, ys, counts, [](int c) { return c == 0; });
  coverage.overlapping = cells_to_rects(xs, ys, counts, [](int c) { return c > 1; });
  return coverage;
}

namespace {

// One part read from its file.
struct LoadedPart {
  std::string path;
  PartInfo info;
  StoredImage image;
};

// Reads a part and checks it against itself (its pixels fill its region inside its picture); an
// error names the file.
std::optional<LoadedPart> load_part(const std::string& path, std::string& error) {
  LoadedPart part;
  part.path = path;
  std::optional<StoredImage> image = read_stored_image(path, error);
  if (!image) return std::nullopt;
  std::optional<PartInfo> info = image->placement ? parse_part_text(image->placement->part) : std::nullopt;
  if (!info) {
    error = "'" + path + "' is not a partial image (it has no solidray part record)";
    return std::nullopt;
  }
  const PixelRect& r = info->region;
  if (r.x0 < 0 || r.y0 < 0 || r.x1 > info->full_width || r.y1 > info->full_height || r.x1 <= r.x0 || r.y1 <= r.y0) {
    error = "'" + path + "': its region " + describe_rect(r) + " is not inside its " + std::to_string(info->full_width) +
            "x" + std::to_string(info->full_height) + " picture";
    return std::nullopt;
  }
  if (image->width != r.x1 - r.x0 || image->height != r.y1 - r.y0) {
    error = "'" + path + "' holds " + std::to_string(image->width) + "x" + std::to_string(image->height) +
            " pixels but says its region is " + describe_rect(r);
    return std::nullopt;
  }
  if (image->is_float && (image->placement->x != r.x0 || image->placement->y != r.y0)) {
    error = "'" + path + "': its data window starts at " + std::to_string(image->placement->x) + "," +
            std::to_string(image->placement->y) + " but its region is " + describe_rect(r);
    return std::nullopt;
  }
  part.info = *info;
  part.image = std::move(*image);
  return part;
}

// Why `b` is not a piece of the same render as `a`; empty when it is.
std::string mismatch(const LoadedPart& a, const LoadedPart& b) {
  const std::string pair = "'" + b.path + "' and '" + a.path + "'";
  if (a.image.is_float != b.image.is_float) return pair + " are not of the same format (PNG and EXR)";
  if (a.info.full_width != b.info.full_width || a.info.full_height != b.info.full_height)
    return pair + " are pieces of pictures of different sizes (" + std::to_string(b.info.full_width) + "x" +
           std::to_string(b.info.full_height) + " and " + std::to_string(a.info.full_width) + "x" +
           std::to_string(a.info.full_height) + ")";
  if (a.info.frame != b.info.frame)
    return pair + " are pieces of different frames (" + std::to_string(b.info.frame) + " and " +
           std::to_string(a.info.frame) + ")";
  if (a.info.fingerprint != b.info.fingerprint)
    return pair + " were rendered from different scenes or settings (fingerprints " + b.info.fingerprint + " and " +
           a.info.fingerprint + ")";
  return "";
}

void paste(StoredImage& full, const LoadedPart& part) {
  const PixelRect& r = part.info.region;
  const size_t row = size_t(r.x1 - r.x0) * 3;
  for (int y = r.y0; y < r.y1; y++) {
    const size_t from = size_t(y - r.y0) * row, to = (size_t(y) * full.width + r.x0) * 3;
    if (full.is_float)
      std::copy_n(part.image.floats.begin() + from, row, full.floats.begin() + to);
    else
      std::copy_n(part.image.bytes.begin() + from, row, full.bytes.begin() + to);
  }
}

}  // namespace

int merge_parts(const MergeRequest& request) {
  std::vector<LoadedPart> parts;
  int problems = 0;
  auto report = [&](const std::string& message) {
    std::fprintf(stderr, "solidray: error: %s\n", message.c_str());
    problems++;
  };
  for (const std::string& path : request.parts) {
    std::string error;
    std::optional<LoadedPart> part = load_part(path, error);
    if (!part) {
      report(error);
      continue;
    }
    if (!parts.empty()) {
      if (const std::string why = mismatch(parts.front(), *part); !why.empty()) {
        report(why);
        continue;
      }
    }
    parts.push_back(std::move(*part));
  }
  if (problems > 0 && parts.empty()) return kExitSceneError;
  if (!parts.empty()) {
    std::vector<PixelRect> rects;
    for (const LoadedPart& p : parts) rects.push_back(p.info.region);
    const PartInfo& info = parts.front().info;
    const Coverage coverage = check_coverage(rects, info.full_width, info.full_height);
    if (!coverage.missing.empty())
      report("the parts leave pixels of the " + std::to_string(info.full_width) + "x" + std::to_string(info.full_height) +
             " picture uncovered (x0,y0,x1,y1): " + list_rects(coverage.missing));
    for (const PixelRect& o : coverage.overlapping) {
      std::string owners;
      for (const LoadedPart& p : parts) {
        const PixelRect& r = p.info.region;
        if (r.x0 < o.x1 && o.x0 < r.x1 && r.y0 < o.y1 && o.y0 < r.y1) owners += (owners.empty() ? "'" : ", '") + p.path + "'";
      }
      report("the parts overlap at " + describe_rect(o) + " (" + owners + ")");
    }
  }
  if (problems > 0) {
    std::fprintf(stderr, "solidray: nothing written: %d problem%s with the parts\n", problems, problems == 1 ? "" : "s");
    return kExitSceneError;
  }
  StoredImage full;
  full.width = parts.front().info.full_width;
  full.height = parts.front().info.full_height;
  full.is_float = parts.front().image.is_float;
  if (full.is_float)
    full.floats.assign(size_t(full.width) * full.height * 3, 0.0f);
  else
    full.bytes.assign(size_t(full.width) * full.height * 3, 0);
  for (const LoadedPart& p : parts) paste(full, p);
  const std::string error = write_stored_image(full, request.output);
  if (!error.empty()) {
    std::fprintf(stderr, "solidray: error: %s\n", error.c_str());
    return kExitIoError;
  }
  if (!request.quiet)
    std::fprintf(stderr, "merged %zu parts into %s (%dx%d)\n", parts.size(), request.output.c_str(), full.width,
                 full.height);
  return kExitOk;
}

}  // namespace solidray
