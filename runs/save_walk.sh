#!/usr/bin/env bash
# Copy a long walk's last checkpoint (xz) and its outputs into runs/NAME, to be committed: this machine
# keeps nothing outside the repository from one session to the next. Stop the walk first (SIGTERM: it
# writes a checkpoint at the next beat), then: runs/save_walk.sh NAME
set -euo pipefail
name=$1
repo=$(cd "$(dirname "$0")/.." && pwd)
home=${LONG_RUNS:-/work/walks}/$name
ckpt=$(ls "$home/checkpoints"/*.ckpt | head -1)
rm -f "$repo/runs/$name"/*.ckpt.xz
xz -T1 -6 -c "$ckpt" > "$repo/runs/$name/$(basename "$ckpt").xz.tmp"
mv "$repo/runs/$name/$(basename "$ckpt").xz.tmp" "$repo/runs/$name/$(basename "$ckpt").xz"
for f in "$home"/out.*.json "$home"/log.*.txt; do
  [ -s "$f" ] && cp "$f" "$repo/runs/$name/$(date -u +%Y%m%d)-$(basename "$f")"
done
ls -la "$repo/runs/$name"
