// Parsing of media { } and density { } blocks (lang/media.cpp), internal to lang/.
#pragma once

#include "lang/parser_impl.h"

namespace solidray {

// media { ... } after the keyword `keyword` (the '{' follows): POV-Ray's defaults for the
// scene's #version, an optional media identifier to start from, then the items.
MediaDesc parse_media(Parser& p, const PToken& keyword);
// density { ... }: a pigment-like pattern whose colour scales the medium; `density_map` entries
// name other densities.
PigmentDesc parse_density(Parser& p, const PToken& keyword);
// Moves the media's density patterns by a transform written after them (or the object's).
void transform_media(MediaDesc& media, const Transform& t);
void transform_media(std::vector<MediaDesc>& media, const Transform& t);
// The df3 file `name` (found and confined like an include file), or fails at `at` naming it.
std::shared_ptr<const DensityFile> read_density_file(Parser& p, const std::string& name, const Token& at);

}  // namespace solidray
