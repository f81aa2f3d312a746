#!/usr/bin/env bash
# Copy the campaign ledger ($LONG_RUNS/campaigns/results/campaigns.sqlite) into runs/campaigns, to be
# committed (a consistent copy through SQLite's backup, even while a campaign writes to it).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
src=${LONG_RUNS:-/work/walks}/campaigns/results/campaigns.sqlite
python3 - "$src" "$repo/runs/campaigns/campaigns.sqlite" <<'PY'
import os, sqlite3, sys
src, dst = sys.argv[1:]
tmp = dst + ".tmp"
a, b = sqlite3.connect(src), sqlite3.connect(tmp)
a.backup(b)
a.close(); b.close()
os.replace(tmp, dst)
PY
ls -la "$repo/runs/campaigns"
