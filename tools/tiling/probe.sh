#!/usr/bin/env bash
# Prints tiling N's value at a seeded grid of x-z points as povray evaluates it (a pigment function
# over a grey color_map), one "x z value" line per point, for checking render/tiling.cpp:
#   tools/tiling/probe.sh N [povray|solidray-binary]
set -euo pipefail
n=$1 renderer=${2:-povray}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat > "$dir/probe.pov" <<POV
#version 3.7;
#declare F = function { pigment { tiling $n color_map { [0 rgb 0] [1 rgb 1] } } }
#declare R = seed(7);
#for (I, 0, 399)
  #declare X = (rand(R) - 0.5) * 12;
  #declare Z = (rand(R) - 0.5) * 12;
  #debug concat(str(X, 0, 9), " ", str(Z, 0, 9), " ", str(F(X, 0, Z).red, 0, 9), "\n")
#end
camera { location -3 look_at 0 }
POV
if [ "$renderer" = povray ]; then
  (cd "$dir" && povray +Iprobe.pov +W1 +H1 -D +O/dev/null 2>&1) | grep -E '^-?[0-9.]+ -?[0-9.]+ -?[0-9.]+$'
else
  "$renderer" check "$dir/probe.pov" 2>&1 | grep -E '^-?[0-9.]+ -?[0-9.]+ -?[0-9.]+$'
fi
