#!/usr/bin/env bash
# The 100,000-catch walks of issue 16 (seed = 200 + balls), one after another on one core:
# runs/queue_100k.sh CORE BALLS...   A walk whose runs/100k-Bballs/done exists is skipped; one that stops
# (SIGTERM) ends the queue, and the next call resumes it from its checkpoint.
set -uo pipefail
core=$1; shift
repo=$(cd "$(dirname "$0")/.." && pwd)
for b in "$@"; do
  name=100k-${b}balls
  [ -e "$repo/runs/$name/done" ] && continue
  "$repo/runs/long_walk.sh" "$name" "$core" --walk --balls "$b" --max-height 9 --catches 100000 \
    --seed $((200 + b)) --checkpoint-every 1000
  out=$(ls -t "${LONG_RUNS:-/work/walks}/$name"/out.*.json 2>/dev/null | head -1)
  [ -n "$out" ] || exit 1
  python3 -c "import json,sys; sys.exit(0 if json.load(open('$out')).get('completed') else 1)" || exit 1
  date -u +%FT%TZ > "$repo/runs/$name/done"
done
