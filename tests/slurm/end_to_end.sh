#!/usr/bin/env bash
# 4 tiles x 3 frames through a real (one-node) Slurm: the batch script, the job array, the merge
# job that waits for it (afterok), and frames byte-identical to the one-machine render.
#   end_to_end.sh SOLIDRAY WORK_DIR
source "$(dirname "$0")/common.sh"
render_reference

# Without --submit: the scripts and the sbatch commands, nothing submitted.
"$bin" slurm "$scene" "${opts[@]}" --tiles 4 --out "$work/dry" > "$work/dry.txt"
grep -q "sbatch --parsable --array=0-11" "$work/dry.txt" || fail "no sbatch command printed: $(cat "$work/dry.txt")"
grep -q -- "--dependency=afterok" "$work/dry.txt" || fail "the merge does not depend on the array"
[ -x "$work/dry/slurm/render.sbatch" ] && [ -x "$work/dry/slurm/merge.sbatch" ] || fail "scripts not written"

# Submitted and followed to the end.
start=$(date +%s)
"$bin" slurm "$scene" "${opts[@]}" --tiles 4 --out "$work/out" --submit --wait > "$work/submit.txt" 2> "$work/wait.txt" ||
  fail "slurm --submit --wait exited $?: $(cat "$work/wait.txt")"
echo "4 tiles x 3 frames on the one-node Slurm: $(( $(date +%s) - start )) s"
tail -n 3 "$work/wait.txt"
check_frames "$work/out"
# Every piece is a partial image of its tile.
[ "$(ls "$work"/out/parts/tile-*-of-4/moving*.png | wc -l)" -eq 12 ] || fail "not 12 pieces"
echo "PASS"
