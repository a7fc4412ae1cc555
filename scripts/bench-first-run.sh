#!/usr/bin/env bash
# Measures `make run` the way a new user meets it: a fresh clone of this checkout's HEAD in a temp
# folder, `make run` on a free port, the time until the first page answers; then the demo seed's
# own time (it prints it) and a second `make run` (everything stamped). Writes bench/first-run.md.
#   bash scripts/bench-first-run.sh        (pip's and npm's download caches are whatever this machine has)
set -euo pipefail
cd "$(dirname "$0")/.."
REPO="$PWD"
WORK="$(mktemp -d /tmp/moladis-first-run-XXXXXX)"
PORT="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')"
git clone -q "$REPO" "$WORK/moladis"
cd "$WORK/moladis"
git checkout -q "$(git -C "$REPO" rev-parse HEAD)"

# One `make run`: seconds until GET / answers 200, its log in $WORK/run-$1.log.
time_to_first_page() {
  local log="$WORK/run-$1.log" start end pid
  start=$(date +%s.%N)
  setsid make run PORT="$PORT" >"$log" 2>&1 &
  pid=$!
  until curl -fs -o /dev/null "http://127.0.0.1:$PORT/"; do
    kill -0 "$pid" 2>/dev/null || { echo "make run exited early:" >&2; tail -20 "$log" >&2; exit 1; }
    sleep 0.2
  done
  end=$(date +%s.%N)
  kill -TERM -- "-$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  python3 -c "print(f'{$end - $start:.1f}')"
}

load_before=$(cut -d' ' -f1 /proc/loadavg)
first=$(time_to_first_page 1)
second=$(time_to_first_page 2)
load_after=$(cut -d' ' -f1 /proc/loadavg)
seed1=$(grep -oP ' in \K[0-9.]+(?= s \(CPU)' "$WORK/run-1.log" | head -1)
seed2=$(grep -oP ' in \K[0-9.]+(?= s \(CPU)' "$WORK/run-2.log" | head -1)
# The seed alone, as a whole process (interpreter start and imports included), into a new data dir.
TIMEFORMAT='%R %U %S'
seed_times=$( { time MOLADIS_DATA_DIR="$WORK/seed-data" .venv/bin/moladis demo seed >/dev/null; } 2>&1 )
read -r seed_wall seed_user seed_sys <<<"$seed_times"
seed_cpu=$(python3 -c "print(f'{$seed_user + $seed_sys:.1f}')")
pip_cache=$(python3 -m pip cache dir 2>/dev/null || echo "?")
commit=$(git rev-parse --short HEAD)

cat >"$REPO/bench/first-run.md" <<MD
# First run: \`make run\` from a fresh clone

Written by \`bash scripts/bench-first-run.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC'), commit $commit. Machine: $(nproc) shared
cores, load average $load_before before and $load_after after. A fresh clone in a temp folder; pip's and npm's
download caches as this machine had them (warm: pip $pip_cache, npm ~/.npm), so downloads are not timed.
Time to first page: from \`make run\` until \`GET /\` answers 200 (set-up, demo seed, server start).

| run | make run to first page (s) | of which demo seed (s, its own timer) | target |
|---|---:|---:|---|
| first (nothing built) | $first | $seed1 | - |
| second (all stamped, demo already seeded) | $second | $seed2 | - |

The demo seed alone (\`moladis demo seed\` into an empty data folder, the whole process timed):
wall $seed_wall s, CPU $seed_cpu s (user + system, its pool workers included; other load on the
shared cores inflates the wall time, not the CPU time). Target (issue 11): <= 5 s.
MD
cat "$REPO/bench/first-run.md"
cd /; rm -rf "$WORK"
