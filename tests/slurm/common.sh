# Shared by the Slurm tests: the binary, a work folder, the scene, and helpers.
#   source common.sh SOLIDRAY WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
export SLURM_CONF=${SLURM_CONF:-/tmp/solidray-slurm/slurm.conf}
# What the tests render: a moving sphere with a jittered area light, anti-aliased, 160x120, so that
# the clock, AA method 1 across tile edges and the hashed jitter are all exercised.
scene=$work/moving.pov
cat > "$scene" <<POV
#version 3.7;
global_settings { assumed_gamma 1.0 }
#while (file_exists("$work/hold")) #end
camera { location <0, 1, -4> look_at <0, 0.5, 0> right x*image_width/image_height }
light_source { <3, 5, -4>, 1 area_light <1, 0, 0>, <0, 0, 1>, 3, 3 jitter }
plane { y, 0 pigment { checker rgb 1 rgb 0.2 } }
sphere { <-1 + 2*clock, 0.6, 0>, 0.6 pigment { rgb <1, 0.4, 0.2> } finish { phong 0.6 } }
box { <-0.3, 0, 0.8>, <0.3, 0.9 + clock, 1.4> pigment { rgb <0.2, 0.5, 1> } }
POV
opts=(--width 160 --height 120 --aa 0.3 --jitter 1 --frames 1:3)

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# The one-machine render of the three frames, in $work/ref.
render_reference() {
  mkdir -p "$work/ref"
  "$bin" render "$scene" "${opts[@]}" --quiet -o "$work/ref/moving.png" || fail "the one-machine render failed"
}

# Every merged frame is byte for byte the one-machine frame.
check_frames() {  # check_frames OUT_DIR
  for f in 1 2 3; do
    [ -f "$1/moving$f.png" ] || fail "frame $f was not merged ($1/moving$f.png)"
    cmp "$1/moving$f.png" "$work/ref/moving$f.png" || fail "frame $f differs from the one-machine render"
  done
  echo "frames 1..3 are byte-identical to the one-machine render"
}
