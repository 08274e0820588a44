// The syntax of POV-Ray's photons { } blocks: in global_settings, in objects and in lights.
#pragma once

#include "lang/parser_impl.h"

namespace solidray {

// global_settings { photons { spacing | count, gather, media, jitter, max_trace_level,
// adc_bailout, autostop, expand_thresholds, radius, save_file | load_file } }; `keyword` is the
// 'photons' token, the '{' not read yet.
void parse_global_photons(Parser& p, const PToken& keyword, PhotonSettings& settings);
// An object's photons { target [spacing], refraction B, reflection B, collect B, pass_through B }:
// sets and clears ShapeFlags' kPhoton* bits and the target spacing.
void parse_object_photons(Parser& p, const PToken& keyword, uint32_t& flags, double& spacing);
// A light's photons { refraction B, reflection B, area_light }: LightPhotonFlags bits.
void parse_light_photons(Parser& p, const PToken& keyword, uint32_t& flags);

}  // namespace solidray
