#!/bin/sh
# Prints POV-Ray 3.7's default colour map of the fractal patterns (mandel, julia, magnet use one
# map), measured from `povray`: `mandel 0` does no iteration, so every point takes the interior
# colouring, and `interior 0, V` makes the pattern value exactly V. A pigment function reads the
# colour at each V while parsing. Output: one line "V R G B" per sample, V = 0, 0.001, ... 1.
# Usage: tools/fractals/probe_default_map.sh > map.txt
set -e
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat > "$dir/probe.pov" <<'POV'
#version 3.7;
global_settings { assumed_gamma 1.0 }
#for (I, 0, 1000)
  #declare V = I / 1000;
  #declare F = function { pigment { mandel 0 interior 0, V } }
  #declare C = F(0, 0, 0);
  #undef F
  #debug concat("MAP ", str(V, 0, 4), " ", str(C.red, 0, 6), " ", str(C.green, 0, 6), " ", str(C.blue, 0, 6), "\n")
#end
camera { location -z look_at 0 }
POV
povray -D +W8 +H8 "+I$dir/probe.pov" "+O$dir/out.png" 2>&1 | sed -n 's/^MAP //p'
