// The syntax of POV-Ray's solids, one row per keyword (lang/primitives.cpp): how each reads its
// parameters, and which keywords name solids solidray recognises but cannot render yet. The
// geometry of each solid lives in geometry/primitives.h; this is only its language.
#pragma once

#include "lang/parser_impl.h"

#include <string_view>
#include <vector>

namespace solidray {

// One solid keyword. `parse` reads what follows '{' up to the object modifiers and returns the
// description, or nothing when it marked the node unsupported (a poly of order 16); a row without
// `parse` is a solid POV-Ray has and solidray does not render yet.
struct SolidSyntax {
  std::string_view keyword;
  std::optional<ShapeGeom> (*parse)(Parser& p, const PToken& keyword, ObjectNode& node);
};

// The row of a solid keyword, or null when the word names no solid.
const SolidSyntax* find_solid_syntax(std::string_view keyword);
// Every solid keyword, rendered or not (for "did you mean").
std::vector<std::string_view> solid_keywords();
// Applies an object item that only some solids take ("open", "sturm") to the solid; false when the
// solid takes no item of that name.
bool take_solid_item(Parser& p, const PToken& item, ShapeGeom& geom);

// The shape tree of one object in a shape set of its own, as the scene would hold it (lang/
// builder.cpp): the set and the object's root shape (kNoShape for a light without looks_like).
// The language asks geometry about objects through it (min_extent, max_extent, inside).
std::pair<ShapeSet, int> shapes_of_object(const ObjectNode& obj);

}  // namespace solidray
