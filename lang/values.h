// Values of the scene language: what identifiers hold and what expressions produce (internal to lang/).
#pragma once

#include "lang/diagnostics.h"
#include "lang/lexer.h"
#include "lang/scene.h"

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace solidray {

// A POV-Ray feature solidray recognises but cannot render yet, and where it was written.
// Held as a value, it is one made with that feature: expressions pass it on, and whatever needs the
// value reports the feature (Parser::unsupported).
struct Unsupported {
  std::string feature;  // the keyword: "isosurface", "checker"
  SourceLoc loc;
  std::string kind;     // what it is when the keyword alone is unclear: "pigment pattern", "fog"
};

// "'isosurface'" or "pigment pattern 'checker'", for messages.
inline std::string describe_unsupported(const Unsupported& u) {
  return (u.kind.empty() ? "" : u.kind + " ") + "'" + u.feature + "'";
}

// A vector of 2 to 5 components, or a colour (always 5: r, g, b, filter, transmit).
struct VecValue {
  std::array<double, 5> c{0, 0, 0, 0, 0};
  int size = 3;
  bool color = false;
};

// pigment { ... }: a solid colour, or a recognised pattern that is not supported yet.
struct PigmentValue {
  Pigment pigment;
  std::optional<Unsupported> unsupported;
};

// The builder's cache on a texture: the Material made from it with the default interior, in the
// build that `build` numbers (other builds, such as the scratch one of min_extent, have their own
// material lists). A copy of a texture is a new texture (it may be changed), so copying gives an
// empty cache.
struct MaterialCache {
  mutable int index = -1;
  mutable uint64_t build = 0;
  MaterialCache() = default;
  MaterialCache(const MaterialCache&) {}
  MaterialCache& operator=(const MaterialCache&) { return *this; }
};

// texture { ... }: one or more layers (first = top), or a patterned texture whose texture_map
// entries index SceneDesc::texture_pool (then `layers` is unused).
struct TextureValue {
  std::vector<Texture> layers{Texture{}};
  PatternDesc pattern;                       // kind != solid for a patterned texture
  std::vector<TextureMapEntry> texture_map;  // non-empty for a patterned texture
  bool patterned() const { return !texture_map.empty(); }
  std::optional<Unsupported> unsupported;
  MaterialCache material;
};

// The Material a texture makes, with the default interior.
Material material_of(const TextureValue& tex);

// normal { ... }: a pattern perturbing the shading normal (has_normal), or nothing.
struct NormalValue {
  NormalDesc normal;
  bool has_normal = false;
  std::optional<Unsupported> unsupported;
};

// material { texture interior }.
struct MaterialValue {
  std::shared_ptr<const TextureValue> texture;
  std::optional<Interior> interior;
};

struct ObjectNode;
using ObjectPtr = std::shared_ptr<const ObjectNode>;

// One parsed object: a primitive, a CSG node (children), a light, or an unsupported shape.
struct ObjectNode {
  SourceLoc loc;
  std::string keyword;  // "sphere", "union", ...
  std::optional<ShapeGeom> geom;  // absent for lights and unsupported shapes
  std::vector<ObjectPtr> children;
  std::shared_ptr<const LightDesc> light;  // set for light_source
  std::optional<Unsupported> unsupported;
  Transform transform;  // this node's own transform (parents compose at build time)
  bool inverse = false;
  uint32_t flags = 0;
  double photon_spacing = 1.0;  // photons { target S }
  std::shared_ptr<const TextureValue> texture;  // null: inherit from the parent or the default
  std::shared_ptr<const TextureValue> interior_texture;  // seen from inside; null: inherit or none
  // The textures of a blob's components or a mesh's texture list (POV-Ray blends them at each
  // hit: geometry/texture_weights.h), in the same space as `texture`; null: the object's texture.
  std::vector<std::shared_ptr<const TextureValue>> part_textures;
  std::optional<Interior> interior;
  std::vector<ObjectPtr> clipped_by;
  std::vector<ObjectPtr> bounded_by;
};

// #macro NAME(params) ... #end: where the body lives in the token cache.
struct MacroDef {
  std::string name;
  std::vector<std::string> params;
  std::vector<bool> optional;  // per parameter: declared 'optional' (may be left out; then undefined)
  int file = kNoFile;
  LexPos body_begin;       // where the body starts
  uint32_t body_end = 0;   // byte offset of the closing #end
  SourceLoc loc;
};

struct CompiledFunction;  // func/function.h
struct Spline;            // func/spline.h

// #declare F = function(a, b) { expr }: compiled when declared (lang/function_compiler.cpp).
struct FunctionDef {
  std::vector<std::string> params;  // x, y, z when the declaration lists none
  SourceLoc loc;
  // Set when the body is one solidray cannot compute ("spline", "transform", an internal function
  // without a formula here); `compiled` is then null.
  std::string not_computed;
  std::shared_ptr<const CompiledFunction> compiled;
};

struct ArrayValue;

// A data file opened by '#fopen NAME "file" read': its buffer (a SourceManager file) and how far
// '#read' has got in it; or opened for 'write' or 'append': `output` indexes the parser's written
// files (ParseResult::written_files).
struct DataFile {
  int file = kNoFile;
  LexPos pos;
  int output = -1;
};

// sky_sphere { ... }, declared or placed; `unsupported` is reported only when it is placed.
struct SkySphereValue {
  SkySphere sky;
  std::optional<Unsupported> unsupported;
};

// color_map { ... } declared on its own.
struct ColorMapValue {
  std::vector<ColorMapEntry> entries;
};

// The large alternatives (finish, normal, transform, camera) are held by pointer, so a Value
// stays about 100 bytes: expressions create and copy Values all the time.
using ValueData = std::variant<std::monostate, double, VecValue, std::string, std::shared_ptr<ArrayValue>,
                               ObjectPtr, std::shared_ptr<const PigmentValue>, std::shared_ptr<const Finish>,
                               std::shared_ptr<const TextureValue>, Interior, std::shared_ptr<const MaterialValue>,
                               std::shared_ptr<const NormalValue>, std::shared_ptr<const Transform>,
                               std::shared_ptr<const CameraDesc>, std::shared_ptr<const MacroDef>, Unsupported,
                               std::shared_ptr<const FunctionDef>, std::shared_ptr<const ColorMapValue>,
                               std::shared_ptr<const SkySphereValue>, std::shared_ptr<DataFile>,
                               std::shared_ptr<const MediaDesc>, std::shared_ptr<const Spline>>;

// A value with the location of the declaration that produced it.
struct Value {
  ValueData data;
  SourceLoc loc;
};

// array[n][m]... with its elements in row-major order; unset elements are empty.
struct ArrayValue {
  std::vector<int> dims;
  std::vector<std::optional<Value>> elems;
};

// A human name for a value's type ("float", "vector", "object", ...) for messages.
const char* type_name(const Value& v);
// The text '#write' writes for a value as POV-Ray 3.7 does: a float as C's "%g", a vector of 2 to 5
// components as "<%g,...,%g> " (a space after it), a string as it is; "" for other values.
std::string write_format(const Value& v);

}  // namespace solidray
