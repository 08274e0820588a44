#!/usr/bin/env bash
# A task killed on purpose: --wait reports the failure, the merge never runs, no partial piece is
# left for merge to accept, and --resume renders only the missing piece and merges.
#   resume.sh SOLIDRAY WORK_DIR
source "$(dirname "$0")/common.sh"
render_reference

# While $work/hold exists a task spins in its parse (the scene's #while loop), so the test can catch
# one running and cancel it. The hold goes up once the jobs are submitted (solidray slurm parses
# the scene itself before it submits); tasks that started before it finish at once, the others spin.
"$bin" slurm "$scene" "${opts[@]}" --tiles 4 --out "$work/out" --submit --wait > "$work/submit.txt" 2> "$work/wait.txt" &
waiter=$!
for _ in $(seq 1 240); do [ -s "$work/out/slurm/jobs" ] && break; sleep 0.25; done
[ -s "$work/out/slurm/jobs" ] || fail "nothing was submitted: $(cat "$work/wait.txt")"
touch "$work/hold"
array=$(cut -d' ' -f1 "$work/out/slurm/jobs")
victim=
for _ in $(seq 1 120); do
  candidate=$(squeue -h -r -t RUNNING -j "$array" -o %i | head -n 1)
  # Still running two seconds later: it is spinning (a piece takes a fraction of a second).
  if [ -n "$candidate" ] && sleep 2 && squeue -h -r -t RUNNING -j "$array" -o %i | grep -qx "$candidate"; then
    victim=$candidate
    break
  fi
  sleep 0.5
done
[ -n "$victim" ] || { rm -f "$work/hold"; fail "no task was caught running"; }
scancel "$victim"
echo "cancelled running task $victim"
sleep 2
rm -f "$work/hold"
code=0
wait "$waiter" || code=$?
[ "$code" -eq 5 ] || fail "slurm --wait exited $code after a cancelled task (expected 5): $(cat "$work/wait.txt")"
grep -q "ended CANCELLED" "$work/wait.txt" || fail "the cancelled task is not named: $(cat "$work/wait.txt")"

# The cancelled task's piece is not there, so the frame cannot be merged by hand either.
task=${victim#*_}
tile=$(( task % 4 )) frame=$(( 1 + task / 4 ))
piece=$work/out/parts/tile-$tile-of-4/moving$frame.png
[ ! -e "$piece" ] || fail "the cancelled task left $piece"
[ ! -e "$work/out/moving$frame.png" ] || fail "frame $frame was merged without its piece"
pieces=()
for t in 0 1 2 3; do [ -f "$work/out/parts/tile-$t-of-4/moving$frame.png" ] && pieces+=("$work/out/parts/tile-$t-of-4/moving$frame.png"); done
code=0
"$bin" merge "${pieces[@]}" -o "$work/by-hand.png" 2> "$work/merge.txt" || code=$?
[ "$code" -eq 1 ] || fail "merge of 3 of 4 pieces exited $code (expected 1)"
grep -q "uncovered" "$work/merge.txt" || fail "merge does not name the missing region: $(cat "$work/merge.txt")"
[ ! -e "$work/by-hand.png" ] || fail "merge wrote an image from 3 of 4 pieces"

# --resume: only the missing piece, then the merge.
"$bin" slurm "$scene" "${opts[@]}" --tiles 4 --out "$work/out" --resume --submit --wait > "$work/resume.txt" 2>&1 ||
  fail "slurm --resume exited $?: $(cat "$work/resume.txt")"
grep -q "^solidray: 1 piece to render" "$work/resume.txt" || fail "--resume did not render exactly one piece: $(cat "$work/resume.txt")"
check_frames "$work/out"
echo "PASS"
