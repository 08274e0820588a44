// libFuzzer target: a whole scene through the parser and the geometry build, as `solidray check`
// runs it. Any input must end in a scene or in diagnostics: never a crash, a leak or a hang.
#include "geometry/scene_geometry.h"
#include "lang/parser.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  solidray::ParseOptions options;
  options.image_width = 32;
  options.image_height = 24;
  // A budget that ends every runaway parse well within the fuzzer's 10 s under the sanitizers
  // (the defaults bound a release build's parse to seconds, an instrumented one's to minutes).
  options.limits.max_tokens = 2'000'000;
  options.limits.max_memory = size_t{512} << 20;
  solidray::ParseResult r = solidray::parse_scene_text(text, "fuzz.pov", options);
  if (r.scene) {
    const solidray::SceneGeometry geo = solidray::build_geometry(std::move(r.scene->shapes));
    (void)geo;
  }
  return 0;
}
