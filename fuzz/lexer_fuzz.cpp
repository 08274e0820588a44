// libFuzzer target: the lexer over arbitrary bytes never crashes and always ends in end_of_file.
#include "lang/lexer.h"

#include <cstdint>
#include <cstdlib>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::vector<solidray::Token> tokens = solidray::lex(text, 0);
  if (tokens.empty() || tokens.back().kind != solidray::TokenKind::end_of_file) std::abort();
  return 0;
}
