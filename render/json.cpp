#include "render/json.h"

#include <cstdio>
#include <cstdlib>

namespace solidray {
namespace {

// Length of the valid UTF-8 sequence starting at text[i], or 0 when the bytes there are not one
// (overlong forms, surrogates and code points past U+10FFFF included).
size_t utf8_length(std::string_view text, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b = byte(i);
  size_t n = 0;
  unsigned cp = 0;
  if (b < 0x80) return 1;
  if (b >= 0xc2 && b <= 0xdf)
    n = 2, cp = b & 0x1f;
  else if (b >= 0xe0 && b <= 0xef)
    n = 3, cp = b & 0x0f;
  else if (b >= 0xf0 && b <= 0xf4)
    n = 4, cp = b & 0x07;
  else
    return 0;
  if (i + n > text.size()) return 0;
  for (size_t k = 1; k < n; k++) {
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
    cp = cp << 6 | (byte(i + k) & 0x3f);
  }
  const bool overlong = (n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000);
  if (overlong || (cp >= 0xd800 && cp <= 0xdfff) || cp > 0x10ffff) return 0;
  return n;
}

void append_utf8(std::string& out, unsigned cp) {
  if (cp < 0x80) {
    out += char(cp);
  } else if (cp < 0x800) {
    out += char(0xc0 | cp >> 6), out += char(0x80 | (cp & 0x3f));
  } else if (cp < 0x10000) {
    out += char(0xe0 | cp >> 12), out += char(0x80 | (cp >> 6 & 0x3f)), out += char(0x80 | (cp & 0x3f));
  } else {
    out += char(0xf0 | cp >> 18), out += char(0x80 | (cp >> 12 & 0x3f)), out += char(0x80 | (cp >> 6 & 0x3f));
    out += char(0x80 | (cp & 0x3f));
  }
}

// `"file": ..., "line": L, "col": C` of a location; a location in no file has file null, line 0.
std::string location_fields(const SourceLoc& loc, const SourceManager& sources, const char* prefix = "") {
  const bool known = is_valid(loc) && loc.file < sources.size();
  std::string out;
  if (*prefix == '\0')
    out += "\"file\": " + (known ? json_string(sources.file(loc.file).name) : "null") + ", ";
  out += "\"" + std::string(prefix) + "line\": " + std::to_string(known ? loc.line : 0) + ", ";
  out += "\"" + std::string(prefix) + "col\": " + std::to_string(known ? loc.col : 0);
  return out;
}

// One diagnostic as a JSON object on one line.
std::string diagnostic_object(const Diagnostic& d, const SourceManager& sources) {
  // A diagnostic with no end of its own ends where it begins.
  const SourceLoc& end = is_valid(d.end) ? d.end : d.begin;
  std::string out = "{\"severity\": \"" + std::string(severity_name(d.severity)) + "\", " +
                    location_fields(d.begin, sources) + ", " + location_fields(end, sources, "end_") +
                    ", \"message\": " + json_string(d.message);
  if (!d.feature.empty()) out += ", \"feature\": " + json_string(d.feature);
  // Where the file holding the diagnostic was included from, innermost first.
  out += ", \"included_from\": [";
  SourceLoc from = is_valid(d.begin) && d.begin.file < sources.size()
                       ? sources.file(d.begin.file).included_from
                       : SourceLoc{};
  for (int guard = 0; is_valid(from) && guard < 256; guard++) {
    out += std::string(guard ? ", " : "") + "{" + location_fields(from, sources) + "}";
    from = sources.file(from.file).included_from;
  }
  out += "], \"notes\": [";
  for (size_t i = 0; i < d.notes.size(); i++)
    out += std::string(i ? ", " : "") + "{" + location_fields(d.notes[i].loc, sources) +
           ", \"message\": " + json_string(d.notes[i].message) + "}";
  return out + "]}";
}

// A recursive-descent reader over the text; `fail` marks the first error and stops everything.
class JsonReader {
 public:
  explicit JsonReader(std::string_view text) : text_(text) {}

  std::optional<JsonValue> document() {
    JsonValue v = value(0);
    skip_space();
    if (failed_ || at_ != text_.size()) return std::nullopt;
    return v;
  }

 private:
  static constexpr int kMaxDepth = 256;  // deeper nesting is refused rather than overflowing the stack

  void skip_space() {
    while (at_ < text_.size() &&
           (text_[at_] == ' ' || text_[at_] == '\t' || text_[at_] == '\n' || text_[at_] == '\r'))
      at_++;
  }
  bool take(char c) {
    skip_space();
    if (at_ < text_.size() && text_[at_] == c) return at_++, true;
    return false;
  }
  bool take_word(std::string_view word) {
    if (text_.substr(at_, word.size()) != word) return false;
    at_ += word.size();
    return true;
  }

  JsonValue value(int depth) {
    JsonValue v;
    skip_space();
    if (failed_ || at_ >= text_.size() || depth > kMaxDepth) return failed_ = true, v;
    const char c = text_[at_];
    if (c == '{') return object(depth);
    if (c == '[') return array(depth);
    if (c == '"') {
      v.kind = JsonValue::Kind::string;
      v.string = string();
    } else if (take_word("true") || take_word("false")) {
      v.kind = JsonValue::Kind::boolean;
      v.boolean = c == 't';
    } else if (take_word("null")) {
      v.kind = JsonValue::Kind::null;
    } else {
      v.kind = JsonValue::Kind::number;
      v.number = number();
    }
    return v;
  }

  // The comma-separated items up to `close`, the opener taken already.
  template <class Item>
  void items(char close, Item&& item) {
    if (take(close)) return;
    do item();
    while (!failed_ && take(','));
    if (!take(close)) failed_ = true;
  }

  JsonValue object(int depth) {
    JsonValue v;
    v.kind = JsonValue::Kind::object;
    take('{');
    items('}', [&] {
      skip_space();
      if (at_ >= text_.size() || text_[at_] != '"') return void(failed_ = true);
      std::string key = string();
      if (!take(':')) return void(failed_ = true);
      v.object.push_back({std::move(key), value(depth + 1)});
    });
    return v;
  }

  JsonValue array(int depth) {
    JsonValue v;
    v.kind = JsonValue::Kind::array;
    take('[');
    items(']', [&] { v.array.push_back(value(depth + 1)); });
    return v;
  }

  // The JSON number grammar, checked by hand (strtod alone would take "0x1p3", "inf" or "+1").
  double number() {
    const size_t start = at_;
    auto digits = [&] {
      const size_t from = at_;
      while (at_ < text_.size() && text_[at_] >= '0' && text_[at_] <= '9') at_++;
      return at_ > from;
    };
    if (at_ < text_.size() && text_[at_] == '-') at_++;
    if (at_ < text_.size() && text_[at_] == '0')
      at_++;
    else if (!digits())
      return failed_ = true, 0.0;
    if (at_ < text_.size() && text_[at_] == '.' && (at_++, !digits())) return failed_ = true, 0.0;
    if (at_ < text_.size() && (text_[at_] == 'e' || text_[at_] == 'E')) {
      at_++;
      if (at_ < text_.size() && (text_[at_] == '+' || text_[at_] == '-')) at_++;
      if (!digits()) return failed_ = true, 0.0;
    }
    return std::strtod(std::string(text_.substr(start, at_ - start)).c_str(), nullptr);
  }

  unsigned hex4() {
    if (at_ + 4 > text_.size()) return failed_ = true, 0;
    unsigned v = 0;
    for (int k = 0; k < 4; k++) {
      const char h = text_[at_++];
      const int d = h >= '0' && h <= '9'   ? h - '0'
                    : h >= 'a' && h <= 'f' ? h - 'a' + 10
                    : h >= 'A' && h <= 'F' ? h - 'A' + 10
                                           : -1;
      if (d < 0) return failed_ = true, 0;
      v = v << 4 | unsigned(d);
    }
    return v;
  }

  // A string literal, escapes decoded to UTF-8 (surrogate pairs joined).
  std::string string() {
    std::string out;
    at_++;  // the opening quote
    while (!failed_) {
      if (at_ >= text_.size()) return failed_ = true, out;
      const char c = text_[at_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) return failed_ = true, out;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (at_ >= text_.size()) return failed_ = true, out;
      const char e = text_[at_++];
      switch (e) {
        case '"':
        case '\\':
        case '/':
          out += e;
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          unsigned cp = hex4();
          if (cp >= 0xd800 && cp <= 0xdbff && take_word("\\u")) {
            const unsigned low = hex4();
            if (low < 0xdc00 || low > 0xdfff) return failed_ = true, out;
            cp = 0x10000 + ((cp - 0xd800) << 10) + (low - 0xdc00);
          } else if (cp >= 0xd800 && cp <= 0xdfff) {
            return failed_ = true, out;  // a lone surrogate encodes no character
          }
          append_utf8(out, cp);
          break;
        }
        default:
          return failed_ = true, out;
      }
    }
    return out;
  }

  std::string_view text_;
  size_t at_ = 0;
  bool failed_ = false;
};

}  // namespace

std::string json_string(std::string_view text) {
  std::string out = "\"";
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const size_t n = utf8_length(text, i);
    if (n == 0) {
      out += "\\ufffd";  // not UTF-8 (a Latin-1 scene file, say): one replacement character per byte
      i++;
      continue;
    }
    if (c == '"' || c == '\\')
      out += '\\', out += char(c);
    else if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else if (c == '\t')
      out += "\\t";
    else if (c < 0x20 || c == 0x7f) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out += buffer;
    } else {
      out.append(text.substr(i, n));
    }
    i += n;
  }
  return out + "\"";
}

std::string diagnostics_json(const std::string& scene, const std::vector<Diagnostic>& diagnostics,
                             const SourceManager& sources) {
  int errors = 0, warnings = 0;
  for (const Diagnostic& d : diagnostics) {
    errors += d.severity == Severity::error;
    warnings += d.severity == Severity::warning;
  }
  std::string out =
      "{\"format\": \"solidray-diagnostics\", \"version\": 1, \"scene\": " + json_string(scene) +
      ", \"errors\": " + std::to_string(errors) + ", \"warnings\": " + std::to_string(warnings) +
      ",\n \"diagnostics\": [";
  for (size_t i = 0; i < diagnostics.size(); i++)
    out += std::string(i ? ",\n  " : "\n  ") + diagnostic_object(diagnostics[i], sources);
  return out + (diagnostics.empty() ? "]}\n" : "\n]}\n");
}

const JsonValue* json_member(const JsonValue& value, std::string_view key) {
  if (value.kind != JsonValue::Kind::object) return nullptr;
  for (const JsonMember& m : value.object)
    if (m.key == key) return &m.value;
  return nullptr;
}

std::string json_string_member(const JsonValue& value, std::string_view key) {
  const JsonValue* v = json_member(value, key);
  return v && v->kind == JsonValue::Kind::string ? v->string : "";
}

std::optional<JsonValue> parse_json(std::string_view text) { return JsonReader(text).document(); }

}  // namespace solidray
