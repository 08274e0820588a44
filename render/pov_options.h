// POV-Ray 3.7's command line and INI files, turned into solidray's own options: `+W320` becomes
// `--width 320`, `Antialias=on` in an INI file becomes `--aa 0.3`, and so on. The option parser
// (render/cli.cpp) then sees only solidray's options, wherever they came from.
#pragma once

#include <string>
#include <vector>

namespace solidray {

// One command-line argument and where it came from: the command line (origin empty) or a line of
// an INI file ("quality.ini:3:7", with what was written there in `written`).
struct SourcedArg {
  std::string text;
  std::string origin;   // "file:line:col" for arguments read from an INI file
  std::string written;  // the INI line's option as written ("Width=abc"), for messages
};

// What expanding POV-Ray's forms gave: solidray's options in order, warnings to print (each a
// whole line, "file:line:col: warning: ..."), or an error that stops the run, and where it was
// written ("file:line:col", empty for the command line).
struct PovExpansion {
  std::vector<SourcedArg> args;
  std::vector<std::string> warnings;
  std::string error;
  std::string error_origin;
};

// Expands the arguments after the command: POV-Ray switches (`+W320`, `-A`, `+FN16`, display and
// pause switches dropped), `KEY=VALUE` options (`Declare=N=V`, `Width=320`), INI files (`x.ini`,
// `x.ini[section]`, read with their comments, sections and switches); solidray's own options and
// the scene pass through unchanged. `-D` alone is POV-Ray's display off; `-D NAME=VALUE` stays
// solidray's declare.
// `valued` lists solidray's long options that take a value: their values pass through untouched.
PovExpansion expand_pov_arguments(const std::vector<std::string>& args, const std::vector<std::string>& valued);
// Reads INI text as if it were the file `name`, applying the options before the first section and,
// when `section` is not empty, those of that section. Relative INI includes are read from the
// current folder.
PovExpansion expand_ini_text(const std::string& text, const std::string& name, const std::string& section);

// The known name nearest to `word` (edit distance at most a third of its length, at least 1), or
// "" when none is near.
std::string nearest_name(const std::string& word, const std::vector<std::string>& names);

}  // namespace solidray
