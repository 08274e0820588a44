#include "lang/parser.h"
namespace solidray {
ParseResult parse_scene_file(const std::string&, const ParseOptions&) { ParseResult r; r.error_count=1; r.diagnostics="stub\n"; return r; }
ParseResult parse_scene_text(const std::string&, const std::string&, const ParseOptions&) { ParseResult r; r.error_count=1; return r; }
}
