#!/usr/bin/env bash
# Start or resume a long walk from a worktree of its fixed commit: runs/long_walk.sh NAME CORE [run args...]
#   NAME       a folder runs/NAME holding `commit` (the commit the walk runs on) and, once it has been saved,
#              its last checkpoint (RUN_ID.ckpt.xz, see runs/save_walk.sh)
#   CORE       the CPU it is pinned to (taskset), so that work beside it keeps the other core
#   run args   `juggling-studio run` arguments for a new walk (ignored when a checkpoint exists: it resumes)
# The worktree goes to $WORKTREES/wt-COMMIT (default /work), the studio home to $LONG_RUNS/NAME (default
# /work/walks). Output: $LONG_RUNS/NAME/out.K.json and log.K.txt, K counting the segments started here.
set -euo pipefail
name=$1; core=$2; shift 2
repo=$(cd "$(dirname "$0")/.." && pwd)
commit=$(cat "$repo/runs/$name/commit")
wt=${WORKTREES:-/work}/wt-$commit
home=${LONG_RUNS:-/work/walks}/$name
[ -d "$wt" ] || git -C "$repo" worktree add --detach "$wt" "$commit" >/dev/null
mkdir -p "$home/checkpoints"
saved=$(ls "$repo/runs/$name"/*.ckpt.xz 2>/dev/null | head -1 || true)
if [ -n "$saved" ] && [ -z "$(ls "$home/checkpoints")" ]; then   # a fresh machine: the committed checkpoint
  xz -dc "$saved" > "$home/checkpoints/$(basename "$saved" .xz).tmp"
  mv "$home/checkpoints/$(basename "$saved" .xz).tmp" "$home/checkpoints/$(basename "$saved" .xz)"
fi
run=$(ls "$home/checkpoints" | grep '\.ckpt$' | head -1 || true); run=${run%.ckpt}
k=$(ls "$home"/log.*.txt 2>/dev/null | wc -l || true)
export JUGGLING_STUDIO_HOME=$home PYTHONPATH=$wt/server PYTHONUNBUFFERED=1
cd "$wt"
if [ -n "$run" ]; then
  exec taskset -c "$core" python3 -m juggling_studio run --resume "$run" --json > "$home/out.$k.json" 2> "$home/log.$k.txt"
else
  exec taskset -c "$core" python3 -m juggling_studio run "$@" --json > "$home/out.$k.json" 2> "$home/log.$k.txt"
fi
