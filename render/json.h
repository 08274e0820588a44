// JSON for the command line: diagnostics as JSON (`--json`), string quoting for the report files,
// and a small reader for the files solidray writes itself (the corpus reads its children's output).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lang/diagnostics.h"

namespace solidray {

// The JSON string literal of `text`, quotes included: control characters escaped, bytes that are
// not UTF-8 replaced by U+FFFD, so that the output is always valid JSON.
std::string json_string(std::string_view text);

// The diagnostics of one parse as the JSON document `--json` prints (format in README.md, "Using it").
std::string diagnostics_json(const std::string& scene, const std::vector<Diagnostic>& diagnostics,
                             const SourceManager& sources);

struct JsonMember;

// One parsed JSON value. Objects keep their members in order; numbers are doubles.
struct JsonValue {
  enum class Kind { null, boolean, number, string, array, object };
  Kind kind = Kind::null;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<JsonValue> array;
  std::vector<JsonMember> object;
};

// A member of a JSON object.
struct JsonMember {
  std::string key;
  JsonValue value;
};

// The member `key` of an object, or nullptr when the value is no object or has no such member.
const JsonValue* json_member(const JsonValue& value, std::string_view key);
// The string member `key`, or "" when it is missing or not a string.
std::string json_string_member(const JsonValue& value, std::string_view key);
// Parses a whole JSON text (RFC 8259); nullopt when it is not valid JSON.
std::optional<JsonValue> parse_json(std::string_view text);

}  // namespace solidray
