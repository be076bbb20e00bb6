#!/bin/bash
# A/B comparison of soildem builds on one bench pack: many short runs, the builds taking turns.
#
#   bench/ab.sh [--threads T] [--bonded] [--bond-gap G] [--rolling-friction MU] [--reps R] N STEPS BIN [BIN ...]
#
# Runs `BIN bench` on bench/packs/settled<N>.csv (N = 2000, 20000 or 200000, with the box of
# bench/README.md) for STEPS timed steps, R times per build (default 16), the builds alternating
# run by run, and prints per build the best, second-best, 90th- and 75th-percentile particle-steps
# per second (millions). On a shared machine whose speed changes from minute to minute the best
# of many short runs is the steadiest figure: a slow spell lowers some runs of every build alike.
# Typical STEPS: 500 at N = 2,000, 60 at 20,000, 40 at 200,000 (the 200,000-ball setup takes
# seconds, so use fewer reps there).
set -euo pipefail
T=1; EXTRA=(); R=16
while [ $# -gt 0 ]; do
  case "$1" in
    --threads) T=$2; shift 2 ;;
    --bonded) EXTRA+=(--bonded); shift ;;
    --bond-gap) EXTRA+=(--bond-gap "$2"); shift 2 ;;
    --rolling-friction) EXTRA+=(--rolling-friction "$2"); shift 2 ;;
    --reps) R=$2; shift 2 ;;
    *) break ;;
  esac
done
if [ $# -lt 3 ]; then
  sed -n 2,12p "$0"; exit 2
fi
N=$1; S=$2; shift 2
case $N in
  2000) G=(--lx 0.0693 --ly 0.0693 --h 0.1134) ;;
  20000) G=(--lx 0.1575 --ly 0.1575 --h 0.2079) ;;
  200000) G=(--lx 0.7875 --ly 0.315 --h 0.2079) ;;
  *) echo "N must be 2000, 20000 or 200000 (got $N)" >&2; exit 2 ;;
esac
here=$(cd "$(dirname "$0")" && pwd)
pack=$here/packs/settled$N.csv
[ -f "$pack" ] || { echo "missing $pack (for 200000: soildem bench --lattice 200000 --lx 0.7875 --ly 0.315 --h 0.2079 --settle 30000 --threads 2 --write-pack $pack)" >&2; exit 2; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for _ in $(seq "$R"); do
  for b in "$@"; do
    p=$("$b" bench --pack "$pack" "${G[@]}" --steps "$S" --threads "$T" "${EXTRA[@]}" 2>&1 \
      | grep -oE "psps=[0-9.e+]+" | cut -d= -f2)
    echo "$b $p" >> "$out"
  done
done
python3 - "$out" <<'EOF'
import collections, sys
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    b, p = line.split()
    runs[b].append(float(p) / 1e6)
for b, v in runs.items():
    v.sort()
    n = len(v)
    q = lambda f: v[int(f * (n - 1))]
    second = v[-2] if n > 1 else v[-1]
    print(f"{b}: best {v[-1]:.2f}  second {second:.2f}  p90 {q(0.9):.2f}  p75 {q(0.75):.2f}  M particle-steps/s ({n} runs)")
EOF
