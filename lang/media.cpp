// media { } and density { } blocks (POV-Ray 3.7's Parse_Media and Parse_Media_Density_Pattern):
// read into MediaDesc (lang/media.h) with POV-Ray's defaults, checks and error messages.
#include "lang/media_parser.h"

#include "lang/patterns.h"

#include <fstream>
#include <iterator>

namespace solidray {

namespace {

Vec3 rgb_of(const VecValue& v) { return Vec3(v.c[0], v.c[1], v.c[2]); }

// scattering { type, colour [eccentricity F] [extinction F] }
void parse_scattering(Parser& p, const PToken& keyword, MediaDesc& m) {
  p.expect_open(keyword);
  const PToken at = p.peek();
  const double type = p.parse_float();
  const int t = int(type);
  if (t < 1 || t > 5) p.warn(at.tok, "unknown atmospheric scattering type");
  // POV-Ray treats every unknown type as isotropic.
  m.type = (t < 1 || t > 5) ? ScatteringType::isotropic : ScatteringType(t);
  p.accept_symbol(",");
  m.scattering = rgb_of(p.parse_color());
  for (;;) {
    PToken k = p.next();
    if (is_text(k, "}")) return;
    if (is_text(k, "eccentricity")) {
      if (m.type != ScatteringType::henyey_greenstein)
        p.fail(k.tok, "eccentricity cannot be used with this scattering type (only with type 5)");
      m.eccentricity = p.parse_float();
      continue;
    }
    if (is_text(k, "extinction")) {
      m.extinction = p.parse_float();
      continue;
    }
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in 'scattering'; expected eccentricity, extinction or '}'");
  }
}

// Reads `samples min [, max]` with POV-Ray's checks.
void parse_samples(Parser& p, const PToken& k, MediaDesc& m) {
  m.min_samples = int(p.parse_float());
  m.max_samples = m.min_samples;
  if (p.accept_symbol(",")) m.max_samples = int(p.parse_float());
  if (m.min_samples < 1) p.fail(k.tok, "at least one sample per interval is needed in media");
  if (m.max_samples < m.min_samples)
    p.fail(k.tok, "maximum number of samples per interval smaller than minimum number in media");
}

// The media items that take a number: true when `k` was one of them.
bool parse_number_item(Parser& p, const PToken& k, MediaDesc& m) {
  if (is_text(k, "intervals")) {
    m.intervals = int(p.parse_float());
    if (m.intervals < 1) p.fail(k.tok, "at least one interval is needed in media");
  } else if (is_text(k, "samples")) {
    parse_samples(p, k, m);
  } else if (is_text(k, "method")) {
    m.method = int(p.parse_float());
    if (m.method < 1 || m.method > 3) p.fail(k.tok, "media sample method choices are 1, 2, or 3");
  } else if (is_text(k, "jitter")) {
    m.jitter = p.parse_float();
  } else if (is_text(k, "aa_threshold")) {
    m.aa_threshold = p.parse_float();
    if (m.aa_threshold <= 0.0) p.fail(k.tok, "aa_threshold in media must be greater than zero");
  } else if (is_text(k, "aa_level")) {
    m.aa_level = int(p.parse_float());
    if (m.aa_level < 1) p.fail(k.tok, "aa_level in media must be at least one");
  } else if (is_text(k, "confidence")) {
    m.confidence = p.parse_float();
    if (m.confidence < 0.0 || m.confidence >= 1.0) p.fail(k.tok, "illegal confidence value in media (0 <= c < 1)");
  } else if (is_text(k, "variance")) {
    m.variance = p.parse_float();
  } else if (is_text(k, "ratio")) {
    m.ratio = p.parse_float();
  } else if (is_text(k, "collect")) {
    p.parse_bool_optional();  // photons only; solidray has none
  } else {
    return false;
  }
  return true;
}

}  // namespace

// density = "density" "{" [ IDENT ] [ colour | pattern { pattern_mod } ] [ density_map ] "}" ;
PigmentDesc parse_density(Parser& p, const PToken& keyword) {
  std::shared_ptr<const PigmentValue> pg = p.parse_pigment(keyword);
  if (pg->unsupported) p.unsupported(keyword.tok, *pg->unsupported);
  return pg->pigment;
}

// media = "media" "{" [ IDENT ] { media_item } "}" ;
MediaDesc parse_media(Parser& p, const PToken& keyword) {
  p.expect_open(keyword);
  MediaDesc m;
  if (p.version() < 3.5) {
    // POV-Ray's defaults before 3.5: ten intervals of one random sample each.
    m.method = 1;
    m.intervals = 10;
    m.min_samples = m.max_samples = 1;
  }
  if (auto base = p.block_base()) {
    auto* b = std::get_if<std::shared_ptr<const MediaDesc>>(&base->data);
    if (!b) p.fail(keyword.tok, std::string("expected a media identifier in 'media', found a ") + type_name(*base));
    m = **b;
  }
  for (;;) {
    PToken k = p.next();
    if (is_text(k, "}")) return m;
    if (parse_number_item(p, k, m)) continue;
    if (is_text(k, "absorption")) {
      m.absorption = rgb_of(p.parse_color());
      continue;
    }
    if (is_text(k, "emission")) {
      m.emission = rgb_of(p.parse_color());
      continue;
    }
    if (is_text(k, "scattering")) {
      parse_scattering(p, k, m);
      continue;
    }
    if (is_text(k, "density")) {
      m.density.push_back(parse_density(p, k));
      continue;
    }
    p.unget(k);
    Transform t;
    if (p.parse_transform_item(&t)) {
      transform_media(m, t);
      continue;
    }
    p.next();
    if (k.tok.kind == TokenKind::end_of_file || (k.tok.kind == TokenKind::keyword && p.is_object_keyword(k.tok.text)))
      p.fail_unclosed(keyword, k);
    static const std::vector<std::string_view> kItems = {
        "absorption", "emission", "scattering", "density", "intervals", "samples", "method",  "jitter",
        "aa_threshold", "aa_level", "confidence", "variance", "ratio", "translate", "rotate", "scale"};
    const std::string guess = closest_match(k.tok.text, kItems);
    p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in 'media'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
}

std::shared_ptr<const DensityFile> read_density_file(Parser& p, const std::string& name, const Token& at) {
  const std::string path = p.resolve_include(name, at, "density file");
  std::ifstream in(path, std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) p.fail(at, "cannot read density file '" + name + "'");
  if (bytes.size() < 6) p.fail(at, "density file '" + name + "' is too short for a df3 header");
  auto df = std::make_shared<DensityFile>();
  df->nx = size_t(bytes[0]) << 8 | bytes[1];
  df->ny = size_t(bytes[2]) << 8 | bytes[3];
  df->nz = size_t(bytes[4]) << 8 | bytes[5];
  const size_t count = df->nx * df->ny * df->nz, data = bytes.size() - 6;
  // POV-Ray tells 8, 16 and 32-bit voxels apart by the file's size.
  size_t width = 0;
  for (size_t w : {4, 2, 1})
    if (count * w == data) width = w;
  if (width == 0 || count == 0)
    p.fail(at, "invalid density file size: '" + name + "' holds " + std::to_string(data) + " bytes for " +
                   std::to_string(df->nx) + "x" + std::to_string(df->ny) + "x" + std::to_string(df->nz) + " voxels");
  p.check_memory(at, count * sizeof(double), "density file");
  const double max = width == 4 ? 4294967295.0 : width == 2 ? 65535.0 : 255.0;
  df->values.resize(count);
  for (size_t i = 0; i < count; i++) {
    uint64_t v = 0;
    for (size_t b = 0; b < width; b++) v = v << 8 | bytes[6 + i * width + b];
    df->values[i] = double(v) / max;
  }
  return df;
}

void transform_media(MediaDesc& m, const Transform& t) {
  // Every density moves, plain ones too (they have no pattern to move, so nothing changes).
  for (PigmentDesc& d : m.density)
    if (d.pattern.kind != PatternKind::solid) add_transform(d.pattern, t);
}

void transform_media(std::vector<MediaDesc>& media, const Transform& t) {
  if (is_identity(t)) return;
  for (MediaDesc& m : media) transform_media(m, t);
}

}  // namespace solidray
