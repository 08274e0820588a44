// The lexer: turns a source buffer into tokens, each with its kind, a view of its text and its location.
#pragma once

#include "lang/diagnostics.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace solidray {

enum class TokenKind : uint8_t {
  number,      // 1, .5, 1e-3
  string,      // "text" (view includes the quotes)
  identifier,  // a word that is not a reserved keyword
  keyword,     // a reserved POV-Ray word (sphere, rgb, #-less directive names are identifiers)
  symbol,      // punctuation and operators: { } ( ) [ ] < > <= >= = != + - * / ! & | ? : . , ;
  directive,   // '#' followed by a word, e.g. "#declare" (view covers both)
  end_of_file,
  error,       // a lexical error; `error` says what went wrong
};

// What a keyword does in an expression, found once by the lexer so evaluation does not compare strings.
enum class KeywordRole : uint8_t { other, constant, function, color };

// One token: kind, the text it covers (a view into a buffer owned by SourceManager) and its location.
// Kept small (48 bytes): the interpreter copies tokens all the time.
// The kind comes first and the size has no tail padding, so copies are three aligned moves.
struct Token {
  TokenKind kind = TokenKind::end_of_file;
  KeywordRole role = KeywordRole::other;  // for keywords
  // identifier: name_hash(text), so symbol lookups do not hash again; keyword: its index in
  // all_keywords(), so rules can look keywords up in tables; directive: its index in
  // kDirectiveNames + 1 (0 for an unknown name)
  uint32_t id = 0;
  std::string_view text;
  SourceLoc loc;
  union {
    double number = 0.0;  // value of a number token
    const char* error;    // message of an error token
  };
};

// The hash of an identifier's name (FNV-1a), the one symbol tables use.
inline uint32_t name_hash(std::string_view s) {
  uint32_t h = 2166136261u;
  for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 16777619u;
  return h;
}

// Where the lexer is in a buffer: byte offset and the 1-based line/column there.
struct LexPos {
  uint32_t offset = 0;
  int line = 1;
  int col = 1;
};

// Scans the next token at or after `pos` (skipping whitespace and comments) and moves `pos` past it.
// At the end of the buffer it returns end_of_file and leaves `pos` there. Never prints.
Token lex_next(std::string_view text, int file_id, LexPos& pos);
// The position a token starts at, to read again from it (loops, macro bodies, give-back).
inline LexPos lex_pos_of(const Token& t) { return {t.loc.offset, t.loc.line, t.loc.col}; }
// Splits a whole buffer into tokens; the last token is end_of_file. Never prints: errors become tokens.
std::vector<Token> lex(std::string_view text, int file_id);
// The location just past the token (for caret/tilde spans).
SourceLoc token_end(const Token& t);
// The word of a directive token without '#' and spaces ("declare").
std::string_view directive_name(const Token& t);
// Appends a character code as UTF-8 (string escapes, chr()); three bytes at most, so codes past
// 0xFFFF do not come out right.
void append_utf8(std::string& out, unsigned code);
// The value of a string token with escapes decoded; `bad_escape` is set when an escape was unknown.
std::string decode_string(std::string_view quoted, bool* bad_escape = nullptr);
// True when the word is a reserved POV-Ray keyword.
bool is_keyword(std::string_view word);
// Every reserved keyword (for "did you mean").
const std::vector<std::string_view>& all_keywords();
// Every directive name, in the order of the directive table in lang/directives.cpp (which checks it).
inline constexpr std::string_view kDirectiveNames[] = {
    "break", "case", "debug", "declare", "default", "else", "elseif", "end", "error", "fclose", "fopen",
    "for", "if", "ifdef", "ifndef", "include", "local", "macro", "range", "read", "render", "statistics",
    "switch", "undef", "version", "warning", "while", "write",
};
// Every directive name (for "did you mean").
const std::vector<std::string_view>& all_directives();

}  // namespace solidray
