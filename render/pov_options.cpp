#include "render/pov_options.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <strings.h>

namespace solidray {
namespace fs = std::filesystem;

namespace {

// What an option's value must be, checked where it was written (so an INI file's error points at
// its line and column).
enum class ValueKind {
  flag,    // on/off (a switch's sign); a switch may carry a parameter, see the handler
  whole,   // a whole number
  number,  // a number
  text,    // anything
};

// The state of one expansion: solidray's options so far, and what POV-Ray keeps between options
// (the antialias threshold and jitter that +A and +J switch on and off).
struct Expander {
  PovExpansion result;
  std::string origin;   // of the option being translated
  std::string written;  // the option as written
  std::string threshold = "0.3";  // Antialias_Threshold, POV-Ray's default
  std::string jitter_amount = "1";  // Jitter_Amount, POV-Ray's default
  bool jitter_on = true;            // POV-Ray 3.7 jitters antialiasing samples unless -J
  bool jitter_given = false;        // a jitter option was given (--jitter, +J, Jitter=...)
  bool aa_on = false;
  std::string scene_from_ini;  // Input_File_Name read from an INI file, kept for the end
  std::string scene_origin;
  int depth = 0;  // INI files including INI files

  void emit(std::initializer_list<std::string> texts) {
    for (const std::string& t : texts) result.args.push_back({t, origin, written});
  }
  void fail(const std::string& message) {
    if (!result.error.empty()) return;
    result.error = message;
    result.error_origin = origin;
  }
  void warn(const std::string& message) {
    result.warnings.push_back((origin.empty() ? "solidray" : origin) + ": warning: " + message);
  }
  void emit_jitter() { emit({"--jitter", jitter_on ? jitter_amount : "0"}); }
};

using Handler = void (*)(Expander&, bool on, const std::string& value);

// One of POV-Ray's options: its INI key, its switch (letters after + or -, "" for none), what its
// value is and what solidray makes of it.
struct PovOption {
  const char* key;
  const char* letters;
  ValueKind kind;
  Handler apply;
};

// Handlers shared by many rows.
void ignore(Expander&, bool, const std::string&) {}  // no bearing on the picture (display, pause, console)
void ignore_with_warning(Expander& e, bool on, const std::string&) {
  if (on) e.warn("'" + e.written + "' is not supported by solidray and is ignored");
}
void unsupported_when_on(Expander& e, bool on, const std::string&) {
  if (on) e.fail("'" + e.written + "' changes the picture in a way solidray does not support");
}

// The animation and region switches that render/cli.cpp reads itself ("+KFI3").
template <const char* kLetters>
void pass_switch(Expander& e, bool, const std::string& value) {
  e.emit({std::string("+") + kLetters + value});
}
constexpr char kKFI[] = "KFI", kKFF[] = "KFF", kKI[] = "KI", kKF[] = "KF", kK[] = "K", kSF[] = "SF", kEF[] = "EF",
               kSC[] = "SC", kEC[] = "EC", kSR[] = "SR", kER[] = "ER";

void antialias(Expander& e, bool on, const std::string& value) {
  if (!value.empty()) e.threshold = value;
  e.aa_on = on;
  if (!on) {
    e.emit({"--no-aa"});
    return;
  }
  e.emit({"--aa", e.threshold});
  if (!e.jitter_given) e.emit_jitter();
}
void antialias_threshold(Expander& e, bool, const std::string& value) {
  e.threshold = value;
  if (e.aa_on) e.emit({"--aa", value});
}
void jitter(Expander& e, bool on, const std::string& value) {
  if (!value.empty()) e.jitter_amount = value;
  e.jitter_on = on;
  e.jitter_given = true;
  e.emit_jitter();
}
void jitter_amount(Expander& e, bool, const std::string& value) {
  e.jitter_amount = value;
  e.jitter_given = true;
  e.emit_jitter();
}

// +F<type>[bits] and Output_File_Type: POV-Ray's letter for the format, and PNG's bits per colour.
void file_type(Expander& e, bool on, const std::string& value) {
  if (!on && value.empty()) {
    e.fail("'" + e.written + "' (no output file) is not supported: solidray always writes the image");
    return;
  }
  if (value.empty()) return;  // +F: output to a file, as solidray always does
  static const struct {
    char letter;
    const char* ext;
  } kTypes[] = {{'N', "png"}, {'S', "png"}, {'E', "exr"}, {'H', "hdr"}, {'T', "tga"}, {'C', "tga"},
                {'J', "jpg"}, {'P', "ppm"}, {'B', "bmp"}};
  const char letter = char(std::toupper(static_cast<unsigned char>(value[0])));
  const auto* type = std::find_if(std::begin(kTypes), std::end(kTypes), [&](const auto& t) { return t.letter == letter; });
  if (type == std::end(kTypes)) {
    e.fail("unknown output file type '" + value +
           "' (POV-Ray's types: N PNG, E OpenEXR, H Radiance HDR, T and C Targa, J JPEG, P PPM, B BMP, S system)");
    return;
  }
  e.emit({"--format", type->ext});
  const std::string bits = value.substr(1);
  if (bits.empty()) return;
  if (letter != 'N' || (bits != "8" && bits != "16")) {
    e.fail("'" + e.written + "': solidray writes 8 or 16 bits per colour, and 16 only for PNG (+FN16)");
    return;
  }
  e.emit({"--bits", bits});
}
void bits_per_color(Expander& e, bool, const std::string& value) {
  if (value != "8" && value != "16") {
    e.fail("'" + e.written + "': solidray writes 8 or 16 bits per colour");
    return;
  }
  e.emit({"--bits", value});
}
void output_to_file(Expander& e, bool on, const std::string&) {
  if (!on) e.fail("'" + e.written + "' (no output file) is not supported: solidray always writes the image");
}
void output_alpha(Expander& e, bool on, const std::string&) { e.emit({on ? "--alpha" : "--no-alpha"}); }
void input_file(Expander& e, bool, const std::string& value) {
  if (e.depth > 0) {
    e.scene_from_ini = value;
    e.scene_origin = e.origin;
    return;
  }
  e.emit({value});
}
void output_file(Expander& e, bool, const std::string& value) {
  if (value.empty() || value == "-") {
    e.fail("'" + e.written + "' needs a file name (solidray does not write images to standard output)");
    return;
  }
  e.emit({"-o", value});
}
void library_path(Expander& e, bool, const std::string& value) {
  if (value.empty()) return e.fail("'" + e.written + "' needs a folder");
  e.emit({"-L", value});
}
void declare(Expander& e, bool, const std::string& value) { e.emit({"-D", value}); }
void width(Expander& e, bool, const std::string& value) { e.emit({"--width", value}); }
void height(Expander& e, bool, const std::string& value) { e.emit({"--height", value}); }
void threads(Expander& e, bool, const std::string& value) { e.emit({"--threads", value}); }
void aa_depth(Expander& e, bool, const std::string& value) { e.emit({"--aa-depth", value}); }
void aa_method(Expander& e, bool, const std::string& value) { e.emit({"--aa-method", value}); }
void cyclic(Expander& e, bool on, const std::string&) { e.emit({on ? "+KC" : "-KC"}); }
void quality(Expander& e, bool, const std::string& value) {
  if (std::atoi(value.c_str()) < 9)
    e.fail("'" + e.written + "': solidray renders at full quality only (+Q9, the default)");
}
void version(Expander& e, bool, const std::string& value) {
  if (std::strtod(value.c_str(), nullptr) != 3.7)
    e.fail("'" + e.written + "': solidray reads scenes as POV-Ray 3.7 (give #version in the scene instead)");
}
void antialias_gamma(Expander& e, bool, const std::string& value) {
  if (std::strtod(value.c_str(), nullptr) != 2.5)
    e.fail("'" + e.written + "': solidray compares antialiasing samples with POV-Ray's default gamma 2.5 only");
}
void file_gamma(Expander& e, bool, const std::string& value) {
  if (strcasecmp(value.c_str(), "srgb") != 0)
    e.fail("'" + e.written + "': solidray writes PNG files with POV-Ray's default sRGB gamma only");
}
void include_ini(Expander& e, bool, const std::string& value);  // below, it reads files

// POV-Ray 3.7's options (source/frontend/processrenderoptions.cpp lists them); keys match without
// regard to case. Options with no bearing on the picture are accepted and ignored.
constexpr PovOption kPovOptions[] = {
    {"Width", "W", ValueKind::whole, width},
    {"Height", "H", ValueKind::whole, height},
    {"Antialias", "A", ValueKind::flag, antialias},
    {"Antialias_Threshold", "", ValueKind::number, antialias_threshold},
    {"Antialias_Depth", "R", ValueKind::whole, aa_depth},
    {"Sampling_Method", "AM", ValueKind::whole, aa_method},
    {"Jitter", "J", ValueKind::flag, jitter},
    {"Jitter_Amount", "", ValueKind::number, jitter_amount},
    {"Antialias_Gamma", "AG", ValueKind::number, antialias_gamma},
    {"Input_File_Name", "I", ValueKind::text, input_file},
    {"Output_File_Name", "O", ValueKind::text, output_file},
    {"Output_File_Type", "F", ValueKind::flag, file_type},
    {"Output_To_File", "", ValueKind::flag, output_to_file},
    {"Output_Alpha", "UA", ValueKind::flag, output_alpha},
    {"Bits_Per_Color", "", ValueKind::whole, bits_per_color},
    {"Bits_Per_Colour", "", ValueKind::whole, bits_per_color},
    {"Library_Path", "L", ValueKind::text, library_path},
    {"Declare", "", ValueKind::text, declare},
    {"Work_Threads", "WT", ValueKind::whole, threads},
    {"Clock", "K", ValueKind::number, pass_switch<kK>},
    {"Initial_Frame", "KFI", ValueKind::whole, pass_switch<kKFI>},
    {"Final_Frame", "KFF", ValueKind::whole, pass_switch<kKFF>},
    {"Initial_Clock", "KI", ValueKind::number, pass_switch<kKI>},
    {"Final_Clock", "KF", ValueKind::number, pass_switch<kKF>},
    {"Subset_Start_Frame", "SF", ValueKind::number, pass_switch<kSF>},
    {"Subset_End_Frame", "EF", ValueKind::number, pass_switch<kEF>},
    {"Cyclic_Animation", "KC", ValueKind::flag, cyclic},
    {"Start_Column", "SC", ValueKind::number, pass_switch<kSC>},
    {"End_Column", "EC", ValueKind::number, pass_switch<kEC>},
    {"Start_Row", "SR", ValueKind::number, pass_switch<kSR>},
    {"End_Row", "ER", ValueKind::number, pass_switch<kER>},
    {"Quality", "Q", ValueKind::whole, quality},
    {"Version", "MV", ValueKind::number, version},
    {"File_Gamma", "", ValueKind::text, file_gamma},
    {"Include_Ini", "", ValueKind::text, include_ini},
    // Changes the picture in ways solidray does not do.
    {"Frame_Step", "STP", ValueKind::whole, [](Expander& e, bool, const std::string& v) {
       if (std::atoi(v.c_str()) != 1) unsupported_when_on(e, true, v);
     }},
    {"Clockless_Animation", "KLA", ValueKind::flag, unsupported_when_on},
    {"Field_Render", "UF", ValueKind::flag, unsupported_when_on},
    {"Dither", "TH", ValueKind::flag, unsupported_when_on},
    {"Dither_Method", "", ValueKind::text, ignore},
    {"Grayscale_Output", "", ValueKind::flag, unsupported_when_on},
    {"Include_Header", "HI", ValueKind::text, [](Expander& e, bool, const std::string&) { unsupported_when_on(e, true, ""); }},
    // Things solidray does not do that leave the picture as it is: a warning.
    {"Continue_Trace", "C", ValueKind::flag, ignore_with_warning},
    {"Create_Ini", "GI", ValueKind::text, [](Expander& e, bool, const std::string&) { ignore_with_warning(e, true, ""); }},
    {"Compression", "", ValueKind::whole, ignore_with_warning},
    {"Radiosity_File_Name", "RF", ValueKind::text, [](Expander& e, bool, const std::string&) { ignore_with_warning(e, true, ""); }},
    {"Radiosity_From_File", "RFI", ValueKind::flag, ignore_with_warning},
    {"Radiosity_To_File", "RFO", ValueKind::flag, ignore_with_warning},
    {"Radiosity_Vain_Pretrace", "RVP", ValueKind::flag, ignore},
    {"Pre_Scene_Command", "", ValueKind::text, [](Expander& e, bool, const std::string&) { ignore_with_warning(e, true, ""); }},
    {"Pre_Frame_Command", "", ValueKind::text, [](Expander& e, bool, const std::string&) { ignore_with_warning(e, true, ""); }},
    {"Post_Scene_Command", "", ValueKind::text, [](Expander& e, bool, const std::string&) { ignore_with_warning(e, true, ""); }},
    {"Post_Frame_Command", "", ValueKind::text, [](Expander& e, bool, const std::string&) { ignore_with_warning(e, true, ""); }},
    {"User_Abort_Command", "", ValueKind::text, [](Expander& e, bool, const std::string&) { ignore_with_warning(e, true, ""); }},
    {"Fatal_Error_Command", "", ValueKind::text, [](Expander& e, bool, const std::string&) { ignore_with_warning(e, true, ""); }},
    {"Pre_Scene_Return", "", ValueKind::text, ignore},
    {"Pre_Frame_Return", "", ValueKind::text, ignore},
    {"Post_Scene_Return", "", ValueKind::text, ignore},
    {"Post_Frame_Return", "", ValueKind::text, ignore},
    {"User_Abort_Return", "", ValueKind::text, ignore},
    {"Fatal_Error_Return", "", ValueKind::text, ignore},
    // Display, pause, console, statistics and speed: nothing to do with the picture.
    {"Display", "D", ValueKind::flag, ignore},
    {"Display_Gamma", "", ValueKind::text, ignore},
    {"Palette", "", ValueKind::text, ignore},
    {"Video_Mode", "", ValueKind::text, ignore},
    {"Pause_When_Done", "P", ValueKind::flag, ignore},
    {"Verbose", "V", ValueKind::flag, ignore},
    {"Preview_Start_Size", "SP", ValueKind::whole, ignore},
    {"Preview_End_Size", "EP", ValueKind::whole, ignore},
    {"Draw_Vistas", "UD", ValueKind::flag, ignore},
    {"Test_Abort", "X", ValueKind::flag, ignore},
    {"Test_Abort_Count", "", ValueKind::whole, ignore},
    {"Warning_Level", "WL", ValueKind::whole, ignore},
    {"Odd_Field", "UO", ValueKind::flag, ignore},
    {"High_Reproducibility", "HR", ValueKind::flag, ignore},
    {"Real_Time_Raytracing", "RTR", ValueKind::flag, ignore},
    {"Bounding", "B", ValueKind::flag, ignore},
    {"Bounding_Method", "BM", ValueKind::whole, ignore},
    {"Bounding_Threshold", "MB", ValueKind::whole, ignore},
    {"BSP_BaseAccessCost", "", ValueKind::number, ignore},
    {"BSP_ChildAccessCost", "", ValueKind::number, ignore},
    {"BSP_ISectCost", "", ValueKind::number, ignore},
    {"BSP_MaxDepth", "", ValueKind::whole, ignore},
    {"BSP_MissChance", "", ValueKind::number, ignore},
    {"Light_Buffer", "UL", ValueKind::flag, ignore},
    {"Vista_Buffer", "UV", ValueKind::flag, ignore},
    {"Remove_Bounds", "UR", ValueKind::flag, ignore},
    {"Split_Unions", "SU", ValueKind::flag, ignore},
    {"Render_Block_Size", "BS", ValueKind::whole, ignore},
    {"Render_Block_Step", "RS", ValueKind::whole, ignore},
    {"Render_Pattern", "RP", ValueKind::whole, ignore},
    {"Max_Image_Buffer_Memory", "MI", ValueKind::whole, ignore},
    {"Buffer_Output", "", ValueKind::text, ignore},
    {"Buffer_Size", "", ValueKind::text, ignore},
    {"Create_Histogram", "", ValueKind::text, ignore},
    {"Histogram_Name", "", ValueKind::text, ignore},
    {"Histogram_Grid_Size", "", ValueKind::text, ignore},
    {"Histogram_Type", "", ValueKind::text, ignore},
    {"Append_File", "GP", ValueKind::flag, ignore},
    {"All_Console", "", ValueKind::flag, ignore},
    {"All_File", "GA", ValueKind::flag, ignore},
    {"Debug_Console", "", ValueKind::flag, ignore},
    {"Debug_File", "GD", ValueKind::flag, ignore},
    {"Fatal_Console", "", ValueKind::flag, ignore},
    {"Fatal_File", "GF", ValueKind::flag, ignore},
    {"Render_Console", "", ValueKind::flag, ignore},
    {"Render_File", "GR", ValueKind::flag, ignore},
    {"Statistic_Console", "", ValueKind::flag, ignore},
    {"Statistic_File", "GS", ValueKind::flag, ignore},
    {"Warning_Console", "", ValueKind::flag, ignore},
    {"Warning_File", "GW", ValueKind::flag, ignore},
};

bool is_true(const std::string& v) {
  for (const char* word : {"on", "true", "yes", "1"})
    if (strcasecmp(v.c_str(), word) == 0) return true;
  return false;
}
bool is_false(const std::string& v) {
  for (const char* word : {"off", "false", "no", "0"})
    if (strcasecmp(v.c_str(), word) == 0) return true;
  return false;
}

bool is_number(const std::string& v, bool whole) {
  if (v.empty()) return false;
  char* end = nullptr;
  if (whole) std::strtol(v.c_str(), &end, 10);
  else std::strtod(v.c_str(), &end);
  return *end == '\0';
}

const PovOption* find_key(const std::string& key) {
  for (const PovOption& o : kPovOptions)
    if (strcasecmp(o.key, key.c_str()) == 0) return &o;
  return nullptr;
}

std::vector<std::string> all_keys() {
  std::vector<std::string> keys;
  for (const PovOption& o : kPovOptions) keys.push_back(o.key);
  return keys;
}

// An INI key's value (on/off for flags); checked against the option's kind.
void apply_key(Expander& e, const PovOption& option, const std::string& value) {
  switch (option.kind) {
    case ValueKind::flag:
      // Flags that are file names too (All_File=out.txt) are ignored either way.
      if (option.apply != ignore && option.apply != file_type && !is_true(value) && !is_false(value))
        return e.fail("bad value '" + value + "' for " + option.key + " (expected on or off)");
      if (option.apply == file_type) return option.apply(e, true, value);
      return option.apply(e, !is_false(value), "");
    case ValueKind::whole:
    case ValueKind::number:
      if (option.apply != ignore && !is_number(value, option.kind == ValueKind::whole))
        return e.fail("bad value '" + value + "' for " + option.key + " (expected " +
                      (option.kind == ValueKind::whole ? "a whole number" : "a number") + ")");
      return option.apply(e, true, value);
    case ValueKind::text:
      return option.apply(e, true, value);
  }
}

// One switch, "+W320" or "-A": sign, letters, parameter. False when no POV-Ray switch has these
// letters.
bool apply_switch(Expander& e, const std::string& text) {
  const bool on = text[0] == '+';
  const std::string body = text.substr(1);
  // The longest letters that start the body name the switch (KFI before KF before K).
  const PovOption* best = nullptr;
  size_t best_length = 0;
  for (const PovOption& o : kPovOptions) {
    const size_t n = std::char_traits<char>::length(o.letters);
    if (n == 0 || n < best_length || body.size() < n || strncasecmp(body.c_str(), o.letters, n) != 0) continue;
    if (n == best_length && best) continue;
    best = &o;
    best_length = n;
  }
  if (!best) return false;
  std::string param = body.substr(best_length);
  if (param.size() >= 2 && (param[0] == '"' || param[0] == '\'') && param.back() == param[0])
    param = param.substr(1, param.size() - 2);
  e.written = text;
  switch (best->kind) {
    case ValueKind::flag:
      best->apply(e, on, param);
      break;
    case ValueKind::whole:
    case ValueKind::number:
      if (best->apply != ignore && !is_number(param, best->kind == ValueKind::whole)) {
        e.fail("bad value '" + param + "' for " + text.substr(0, best_length + 1) + " (expected " +
               (best->kind == ValueKind::whole ? "a whole number" : "a number") + " right after the letters, as in +" +
               best->letters + (best->kind == ValueKind::whole ? "2" : "0.5") + ")");
        break;
      }
      best->apply(e, on, param);
      break;
    case ValueKind::text:
      best->apply(e, on, param);
      break;
  }
  return true;
}

void read_ini_file(Expander& e, const std::string& spec);

// The largest INI file read.
constexpr uintmax_t kMaxIniBytes = uintmax_t(16) << 20;

// The INI text of `name`: options before any section, and those of `section` when one is given.
// Syntax as POV-Ray reads it: `;` and `#` comments, `[section]` headers, `Key = value[, value...]`
// (quoted values may hold spaces), lines of +/- switches, and bare words naming a scene or another
// INI file.
void read_ini(Expander& e, const std::string& text, const std::string& name, const std::string& section) {
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  bool active = true;
  bool section_found = section.empty();
  auto at = [&](size_t column) { return name + ":" + std::to_string(line_number) + ":" + std::to_string(column + 1); };
  while (std::getline(in, line) && e.result.error.empty()) {
    line_number++;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    size_t i = 0;
    auto skip_space = [&] {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) i++;
    };
    auto at_comment_or_end = [&] { return i >= line.size() || line[i] == ';' || line[i] == '#'; };
    // A word or a quoted string starting at i; a quote that does not close is an error.
    auto read_value = [&](std::string& out) -> bool {
      if (i < line.size() && (line[i] == '"' || line[i] == '\'')) {
        const char quote = line[i];
        const size_t close = line.find(quote, i + 1);
        if (close == std::string::npos) {
          e.origin = at(i);
          e.fail("the quote opened here does not close on this line");
          return false;
        }
        out = line.substr(i + 1, close - i - 1);
        i = close + 1;
        return true;
      }
      const size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != ',') i++;
      out = line.substr(start, i - start);
      return true;
    };
    skip_space();
    if (at_comment_or_end()) continue;
    if (line[i] == '[') {
      const size_t close = line.find(']', i);
      if (close == std::string::npos) {
        e.origin = at(i);
        e.fail("expected ']' to close the section name");
        return;
      }
      const std::string header = line.substr(i + 1, close - i - 1);
      active = !section.empty() && strcasecmp(header.c_str(), section.c_str()) == 0;
      section_found = section_found || active;
      continue;
    }
    if (!active) continue;
    if (line[i] == '+' || line[i] == '-') {
      // One or more switches, each up to the next space (a quoted parameter may hold spaces).
      while (!at_comment_or_end() && e.result.error.empty()) {
        const size_t start = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t') {
          if (line[i] == '"' || line[i] == '\'') {
            const size_t close = line.find(line[i], i + 1);
            i = close == std::string::npos ? line.size() : close;
          }
          i++;
        }
        const std::string sw = line.substr(start, std::min(i, line.size()) - start);
        e.origin = at(start);
        if (sw.size() < 2 || (sw[0] != '+' && sw[0] != '-') || !apply_switch(e, sw))
          e.fail("unknown switch '" + sw + "'");
        skip_space();
      }
      continue;
    }
    // Key = value, or a bare word.
    const size_t key_start = i;
    while (i < line.size() && (std::isalnum(static_cast<unsigned char>(line[i])) || line[i] == '_')) i++;
    const std::string key = line.substr(key_start, i - key_start);
    skip_space();
    if (key.empty() || i >= line.size() || line[i] != '=') {
      // A bare word: another INI file or the scene, as POV-Ray takes it.
      i = key_start;
      std::string word;
      if (!read_value(word)) return;
      e.origin = at(key_start);
      e.written = word;
      skip_space();
      if (!at_comment_or_end()) return e.fail("expected 'Key=value', a switch or a file name, not '" + line.substr(key_start) + "'");
      const std::string lower = [&] {
        std::string s = word;
        for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
        return s;
      }();
      if (lower.size() > 4 && (lower.ends_with(".ini") || lower.find(".ini[") != std::string::npos)) read_ini_file(e, word);
      else input_file(e, true, word);
      continue;
    }
    i++;  // '='
    skip_space();
    const PovOption* option = find_key(key);
    e.origin = at(key_start);
    if (!option) {
      const std::string near = nearest_name(key, all_keys());
      e.warn("unknown INI key '" + key + "' is ignored" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      continue;
    }
    // One value or several separated by commas (Library_Path=a, b).
    while (e.result.error.empty()) {
      const size_t value_start = i;
      std::string value;
      if (!read_value(value)) return;
      e.origin = at(value_start);
      e.written = key + "=" + value;
      if (value.empty()) return e.fail("expected a value for " + std::string(option->key));
      apply_key(e, *option, value);
      skip_space();
      if (i < line.size() && line[i] == ',') {
        i++;
        skip_space();
        continue;
      }
      break;
    }
    if (e.result.error.empty() && !at_comment_or_end()) {
      e.origin = at(i);
      e.fail("unexpected text after the value of " + std::string(option->key) + ": '" + line.substr(i) + "'");
    }
  }
  if (e.result.error.empty() && !section_found) {
    e.origin = name;
    e.fail("no section [" + section + "] in " + name);
  }
}

// Splits "file.ini[section]" and reads the file.
void read_ini_file(Expander& e, const std::string& spec) {
  std::string path = spec, section;
  if (const size_t open = spec.find('['); open != std::string::npos && spec.back() == ']') {
    path = spec.substr(0, open);
    section = spec.substr(open + 1, spec.size() - open - 2);
  }
  if (e.depth >= 16) return e.fail("INI files include each other more than 16 deep ('" + path + "')");
  std::error_code ec;
  if (fs::is_directory(path, ec)) return e.fail("cannot read INI file '" + path + "': it is a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) return e.fail("cannot read INI file '" + path + "': no such file or no permission");
  // Devices and pipes (/dev/zero) never end; an INI file is a small regular file.
  if (!fs::is_regular_file(path, ec)) return e.fail("cannot read INI file '" + path + "': not a regular file");
  if (fs::file_size(path, ec) > kMaxIniBytes)
    return e.fail("cannot read INI file '" + path + "': larger than " + std::to_string(kMaxIniBytes >> 20) + " MB");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string saved_origin = e.origin;
  e.depth++;
  read_ini(e, text.str(), path, section);
  e.depth--;
  e.origin = saved_origin;
}

void include_ini(Expander& e, bool, const std::string& value) { read_ini_file(e, value); }

bool is_ini_name(const std::string& a) {
  std::string s = a;
  if (const size_t open = s.find('['); open != std::string::npos && s.back() == ']') s = s.substr(0, open);
  return s.size() > 4 && strcasecmp(s.c_str() + s.size() - 4, ".ini") == 0;
}

// The end of an expansion: an INI file's scene goes where the command line's would.
PovExpansion finish(Expander& e) {
  if (!e.scene_from_ini.empty()) e.result.args.push_back({e.scene_from_ini, e.scene_origin, "Input_File_Name"});
  return std::move(e.result);
}

}  // namespace

PovExpansion expand_pov_arguments(const std::vector<std::string>& args, const std::vector<std::string>& valued) {
  Expander e;
  for (size_t k = 0; k < args.size() && e.result.error.empty(); k++) {
    const std::string& a = args[k];
    e.origin.clear();
    e.written = a;
    // solidray's own options pass through, with the values they take; the expander watches the
    // ones that POV-Ray's antialias switches interact with.
    if (a.rfind("--", 0) == 0) {
      if (a == "--jitter" || a.rfind("--jitter=", 0) == 0) e.jitter_given = true;
      e.emit({a});
      if (k + 1 < args.size() && std::find(valued.begin(), valued.end(), a) != valued.end()) e.emit({args[++k]});
      continue;
    }
    if (a == "-D") {
      // -D NAME=VALUE is solidray's declare (so -D clock=1 is refused: a reserved word); -D alone,
      // or before another option, an INI file or POV-Ray's Declare=N=V, is POV-Ray's display off.
      const std::string next = k + 1 < args.size() ? args[k + 1] : "";
      const size_t eq = next.find('=');
      if (eq != std::string::npos && eq > 0 && next[0] != '+' && next[0] != '-' && !is_ini_name(next) &&
          strcasecmp(next.substr(0, eq).c_str(), "Declare") != 0) {
        e.emit({a, args[++k]});
      }
      continue;
    }
    if (a == "-o" || a == "-L") {
      e.emit({a});
      if (k + 1 < args.size()) e.emit({args[++k]});
      continue;
    }
    if (a.size() >= 2 && (a[0] == '+' || a[0] == '-')) {
      if (!apply_switch(e, a)) e.emit({a});  // not POV-Ray's: cli.cpp names it
      continue;
    }
    if (is_ini_name(a)) {
      e.depth = 0;
      e.written = a;
      read_ini_file(e, a);
      continue;
    }
    // KEY=VALUE, as POV-Ray takes INI options on its command line (Declare=N=V, Width=320).
    const size_t eq = a.find('=');
    if (eq != std::string::npos && eq > 0 &&
        std::all_of(a.begin(), a.begin() + long(eq), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; })) {
      const PovOption* option = find_key(a.substr(0, eq));
      if (!option) {
        const std::string near = nearest_name(a.substr(0, eq), all_keys());
        e.fail("unknown POV-Ray option '" + a.substr(0, eq) + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
        continue;
      }
      apply_key(e, *option, a.substr(eq + 1));
      continue;
    }
    e.emit({a});
  }
  return finish(e);
}

PovExpansion expand_ini_text(const std::string& text, const std::string& name, const std::string& section) {
  Expander e;
  e.depth = 1;
  read_ini(e, text, name, section);
  return finish(e);
}

std::string nearest_name(const std::string& word, const std::vector<std::string>& names) {
  auto lower = [](std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::string w = lower(word);
  std::string best;
  size_t best_distance = std::max<size_t>(1, w.size() / 3) + 1;
  for (const std::string& name : names) {
    const std::string n = lower(name);
    // Edit distance with swaps of neighbours counted as one edit (optimal string alignment).
    std::vector<std::vector<size_t>> d(w.size() + 1, std::vector<size_t>(n.size() + 1));
    for (size_t i = 0; i <= w.size(); i++) d[i][0] = i;
    for (size_t j = 0; j <= n.size(); j++) d[0][j] = j;
    for (size_t i = 1; i <= w.size(); i++)
      for (size_t j = 1; j <= n.size(); j++) {
        d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (w[i - 1] == n[j - 1] ? 0 : 1)});
        if (i > 1 && j > 1 && w[i - 1] == n[j - 2] && w[i - 2] == n[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    const std::vector<size_t>& row = d[w.size()];
    if (row[n.size()] < best_distance) {
      best_distance = row[n.size()];
      best = name;
    }
  }
  return best;
}

}  // namespace solidray
