// The lexer: turns a source buffer into tokens, each with its kind, a view of its text and its location.
#pragma once

#include "lang/diagnostics.h"

#include <string>
#include <string_view>
#include <vector>

namespace solidray {

enum class TokenKind {
  number,      // 1, .5, 1e-3
  string,      // "text" (view includes the quotes)
  identifier,  // a word that is not a reserved keyword
  keyword,     // a reserved POV-Ray word (sphere, rgb, #-less directive names are identifiers)
  symbol,      // punctuation and operators: { } ( ) [ ] < > <= >= = != + - * / ! & | ? : . , ;
  directive,   // '#' followed by a word, e.g. "#declare" (view covers both)
  end_of_file,
  error,       // a lexical error; `error` says what went wrong
};

// One token: kind, the text it covers (a view into a buffer owned by SourceManager) and its location.
struct Token {
  TokenKind kind = TokenKind::end_of_file;
  std::string_view text;
  SourceLoc loc;
  double number = 0.0;          // value of a number token
  const char* error = nullptr;  // message of an error token
};

// Splits a whole buffer into tokens; the last token is end_of_file. Never prints: errors become tokens.
std::vector<Token> lex(std::string_view text, int file_id);
// The location just past the token (for caret/tilde spans).
SourceLoc token_end(const Token& t);
// The word of a directive token without '#' and spaces ("declare").
std::string_view directive_name(const Token& t);
// The value of a string token with escapes decoded; `bad_escape` is set when an escape was unknown.
std::string decode_string(std::string_view quoted, bool* bad_escape = nullptr);
// True when the word is a reserved POV-Ray keyword.
bool is_keyword(std::string_view word);
// Every reserved keyword (for "did you mean").
const std::vector<std::string_view>& all_keywords();
// Every directive name (for "did you mean").
const std::vector<std::string_view>& all_directives();

}  // namespace solidray
