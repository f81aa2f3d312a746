#!/usr/bin/env bash
# Run or resume a campaign from a worktree of runs/campaigns/commit, pinned to a core:
#   runs/campaign.sh CORE NAME [campaign args...]      e.g. runs/campaign.sh 1 additions --workers 1
# Its studio home is $LONG_RUNS/campaigns (default /work/walks/campaigns); on a fresh machine the committed
# ledger (runs/campaigns/campaigns.sqlite) is copied in first, so finished runs stay finished. Save it back
# with runs/save_campaigns.sh before the session ends. Output: $LONG_RUNS/campaigns/NAME.K.log.
set -euo pipefail
core=$1; name=$2; shift 2
repo=$(cd "$(dirname "$0")/.." && pwd)
commit=$(cat "$repo/runs/campaigns/commit")
wt=${WORKTREES:-/work}/wt-$commit
home=${LONG_RUNS:-/work/walks}/campaigns
[ -d "$wt" ] || git -C "$repo" worktree add --detach "$wt" "$commit" >/dev/null
mkdir -p "$home/results"
if [ -f "$repo/runs/campaigns/campaigns.sqlite" ] && [ ! -f "$home/results/campaigns.sqlite" ]; then
  cp "$repo/runs/campaigns/campaigns.sqlite" "$home/results/campaigns.sqlite"
fi
k=$(ls "$home/$name".*.log 2>/dev/null | wc -l || true)
export JUGGLING_STUDIO_HOME=$home PYTHONPATH=$wt/server PYTHONUNBUFFERED=1
cd "$wt"
exec taskset -c "$core" python3 -m juggling_studio campaign "$name" "$@" > "$home/$name.$k.log" 2>&1
