#!/usr/bin/env bash
# Side-by-side speed benchmark: LAMMPS and LIGGGHTS (and soildem, when built) on the
# same settled packs (bench/packs), same physics (bench/peers/*.in), same machine, same session.
#
#   bench/run_peers.sh [--quick] [--sizes 2000,20000,200000] [--ranks 1,2] [--reps 3]
#                      [--ps 5e7] [--no-peers] [--keep] [--max-load 0.2] [--retries 2]
#                      [--hertz G]
#
#   --quick         1 repetition, runs 10x shorter (smoke test; results go to *-quick.csv)
#   --sizes LIST    pack sizes to run (default 2000,20000,200000)
#   --ranks LIST    MPI ranks for the peers and threads for soildem (default 1,2)
#   --reps N        repetitions per configuration (default 3; the median is reported)
#   --ps X          particle-steps per run: steps = X / N (default 5e7, i.e. 25000 steps
#                   for N=2000, 2500 for 20000, 250 for 200000)
#   --no-peers      only run soildem
#   --keep          keep the scratch directory (data files, logs)
#   --max-load X    a run is "disturbed" when other processes kept more than X cores busy
#                   on average during it (measured from /proc/stat minus the run's own CPU
#                   time); before each run the script waits (up to --max-wait s, default
#                   300) for the machine to be that quiet, and reruns a disturbed run up to
#                   --retries times (default 2). The load is reported per run.
#   --hertz G       the Hertz–Mindlin law instead of the linear springs, shear modulus G [Pa],
#                   Poisson's ratio 0.3: LIGGGHTS runs peers/liggghts-bench-hertz.in (model hertz,
#                   restitution 0.5), soildem `bench --hertz-shear-modulus G`; LAMMPS, whose
#                   gran/hertz/history takes other parameters, is skipped. Results go to
#                   *-hertz.csv. G = 5e7 keeps dt = 1e-5 s stable.
#
# Environment: LMP (default lmp), LIGGGHTS (default liggghts), MPIRUN (default mpirun),
#   MPIRUN_FLAGS (extra mpirun flags), SOILDEM (default target/release/soildem),
#   BENCH_SCRATCH (scratch dir, default a fresh mktemp -d, removed at the end).
#
# Particle-steps per second = N * steps / loop time, where the loop time is the one LAMMPS
# and LIGGGHTS print for the timed run ("Loop time of X on P procs for S steps with N atoms");
# setup, read_data and the nwarm warm-up steps are not counted.  soildem prints
# "RESULT ... psps=<particle-steps per second> ..." itself.
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BENCH="$REPO/bench"

QUICK=0; SIZES="2000,20000,200000"; RANKS="1,2"; REPS=""; PS=""; PEERS=1; KEEP=0
MAX_LOAD=0.2; MAX_WAIT=300; RETRIES=2; HERTZ=
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) QUICK=1 ;;
    --sizes) SIZES="$2"; shift ;;
    --sizes=*) SIZES="${1#*=}" ;;
    --ranks) RANKS="$2"; shift ;;
    --ranks=*) RANKS="${1#*=}" ;;
    --reps) REPS="$2"; shift ;;
    --reps=*) REPS="${1#*=}" ;;
    --ps) PS="$2"; shift ;;
    --ps=*) PS="${1#*=}" ;;
    --max-load) MAX_LOAD="$2"; shift ;;
    --max-wait) MAX_WAIT="$2"; shift ;;
    --retries) RETRIES="$2"; shift ;;
    --no-peers) PEERS=0 ;;
    --hertz) HERTZ="$2"; shift ;;
    --keep) KEEP=1 ;;
    -h|--help) sed -n '2,30p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "unknown option: $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done
if [ -z "$REPS" ]; then REPS=$([ $QUICK = 1 ] && echo 1 || echo 3); fi
if [ -z "$PS" ]; then PS=$([ $QUICK = 1 ] && echo 5e6 || echo 5e7); fi

LMP=${LMP:-lmp}
LIGGGHTS=${LIGGGHTS:-liggghts}
MPIRUN=${MPIRUN:-mpirun}
SOILDEM=${SOILDEM:-$REPO/target/release/soildem}
MPIRUN_FLAGS=${MPIRUN_FLAGS:-}
if [ "$(id -u)" = 0 ]; then
  MPIRUN_FLAGS="--allow-run-as-root $MPIRUN_FLAGS"
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi

have() { command -v "$1" >/dev/null 2>&1; }
if ! have "$LMP"; then
  for alt in lmp_serial lmp_mpi lammps; do if have "$alt"; then LMP=$alt; break; fi; done
fi

if [ -n "${BENCH_SCRATCH:-}" ]; then SCRATCH=$BENCH_SCRATCH; mkdir -p "$SCRATCH"
else SCRATCH=$(mktemp -d "${TMPDIR:-/tmp}/soildem-bench.XXXXXX"); fi
mkdir -p "$SCRATCH/logs"
cleanup() { if [ $KEEP = 0 ] && [ -z "${BENCH_SCRATCH:-}" ]; then rm -rf "$SCRATCH"; fi; }
trap cleanup EXIT

RAW="$SCRATCH/raw.csv"
echo "code,version,ranks,n,steps,rep,loop_s,psps,other_load,note" > "$RAW"

calc() { python3 -c "import sys; print(eval(sys.argv[1]))" "$1"; }
gt() { python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) > float(sys.argv[2]) else 1)" "$1" "$2"; }

# CPU accounting from /proc/stat (whole machine, all namespaces): "busy_ticks total_ticks"
HZ=$(getconf CLK_TCK 2>/dev/null || echo 100)
cpu_ticks() {
  if [ -r /proc/stat ]; then
    awk '/^cpu /{b=$2+$3+$4+$7+$8+$9; t=b+$5+$6; print b, t; exit}' /proc/stat
  else echo "0 0"; fi
}
# cores kept busy by anything during a 2-second sample
sample_load() {
  local b0 t0 b1 t1
  read -r b0 t0 < <(cpu_ticks); sleep 2; read -r b1 t1 < <(cpu_ticks)
  calc "round(($b1 - $b0) / $HZ / 2.0, 2)"
}
wait_quiet() {
  local waited=0 load
  while :; do
    load=$(sample_load)
    gt "$load" "$MAX_LOAD" || return 0
    if [ "$waited" -ge "$MAX_WAIT" ]; then
      echo "  (machine still busy: $load cores in use by others after ${waited}s; running anyway)" >&2
      return 0
    fi
    [ "$waited" = 0 ] && echo "  (waiting for the machine to be quiet: $load cores busy)" >&2
    sleep 8; waited=$((waited + 10))
  done
}

# timed LOG cmd...: runs cmd in SCRATCH with output to LOG; sets RUN_RC and RUN_OTHER
# (average number of cores other processes kept busy during the run)
timed() {
  local log=$1; shift
  local b0 t0 b1 t1 s0 s1 own
  wait_quiet
  read -r b0 t0 < <(cpu_ticks); s0=$(date +%s.%N)
  RUN_RC=0
  local TIMEFORMAT='%U %S'
  { time (cd "$SCRATCH" && timeout 1800 "$@" > "$log" 2>&1) ; } 2> "$log.time" || RUN_RC=$?
  s1=$(date +%s.%N); read -r b1 t1 < <(cpu_ticks)
  own=$(awk 'END{print $1 + $2}' "$log.time" 2>/dev/null || echo 0)
  # (tick granularity makes the figure meaningless for runs under a second: reported as 0)
  RUN_OTHER=$(calc "0.0 if $s1 - $s0 < 1.0 else max(0.0, round((($b1 - $b0) / $HZ - $own) / ($s1 - $s0), 2))")
}

# pack geometry: walls at x in [0,LX], y in [0,LY], z in [0,H]
pack_geom() {
  case "$1" in
    2000)   echo "$BENCH/packs/settled2000.csv 0.0693 0.0693 0.1134" ;;
    20000)  echo "$BENCH/packs/settled20000.csv 0.1575 0.1575 0.2079" ;;
    200000)
      # Made once (lattice let fall and settled, minutes; bench/README.md) and kept in
      # bench/packs for the next runs: the same bytes on every machine.
      local p="$BENCH/packs/settled200000.csv"
      if [ ! -f "$p" ]; then
        echo "making $p (soildem bench --lattice 200000 ... --settle 30000)" >&2
        "$SOILDEM" bench --lattice 200000 --lx 0.7875 --ly 0.315 --h 0.2079 --settle 30000 \
          --threads 2 --write-pack "$p" >&2 || return 1
      fi
      echo "$p 0.7875 0.315 0.2079" ;;
    *) echo "no pack for N=$1 (known: 2000, 20000, 200000)" >&2; return 1 ;;
  esac
}

steps_for() { python3 -c "import sys; print(max(10, int(round(float(sys.argv[1]) / int(sys.argv[2])))))" "$PS" "$1"; }

LMP_VER=""; LIG_VER=""
# peer_once CODE EXE INFILE RANKS N STEPS REP DATA LX LY H: one run, sets RES_* globals
peer_once() {
  local code=$1 exe=$2 in=$3 np=$4 n=$5 steps=$6 rep=$7 data=$8 lx=$9 ly=${10} h=${11}
  local log="$SCRATCH/logs/$code-np$np-n$n-rep$rep.log"
  local cmd=("$exe" -in "$in" -log none -var data "$data" -var L "$lx" -var Ly "$ly" -var H "$h"
             -var nsteps "$steps" -var out "$SCRATCH/final-$code-np$np-n$n.data")
  if [ -n "$HERTZ" ]; then cmd+=(-var G "$HERTZ"); fi
  if [ "$np" -gt 1 ]; then
    # shellcheck disable=SC2086
    cmd=("$MPIRUN" $MPIRUN_FLAGS -np "$np" "${cmd[@]}")
  fi
  timed "$log" "${cmd[@]}"
  RES_VER=$(grep -m1 -E '^(LAMMPS|LIGGGHTS) \(' "$log" | sed -e 's/,* *compiled.*//' -e 's/)*$//' -e 's/^[A-Z]* (//' || true)
  local line
  line=$(grep -E "^Loop time of .* for $steps steps with" "$log" | tail -1 || true)
  RES_OK=0; RES_T=""; RES_PSPS=""; RES_NOTE=""; RES_STEPS=$steps
  if [ "$RUN_RC" -ne 0 ] || [ -z "$line" ] || ! grep -q BENCHDONE "$log"; then
    echo "  $code ranks=$np N=$n rep=$rep FAILED (rc=$RUN_RC), log: $log" >&2
    tail -5 "$log" >&2 || true
    RES_NOTE="failed rc=$RUN_RC"; return 0
  fi
  # Loop time of X on P procs for S steps with N atoms
  local p na
  read -r RES_T p RES_STEPS na < <(echo "$line" | awk '{print $4, $6, $9, $12}')
  [ "$na" = "$n" ] || RES_NOTE="atoms=$na"
  [ "$p" = "$np" ] || RES_NOTE="$RES_NOTE procs=$p"
  local cpu
  cpu=$(grep -E '% CPU use' "$log" | tail -1 | awk '{print $1}' || true)
  [ -n "$cpu" ] && RES_NOTE="${RES_NOTE:+$RES_NOTE }cpu=$cpu"
  RES_PSPS=$(calc "'%.6g' % ($na * $RES_STEPS / $RES_T)")
  RES_OK=1
}

# soildem_once THREADS BONDED(0/1) N STEPS REP PACK LX LY H
soildem_once() {
  local th=$1 bonded=$2 n=$3 steps=$4 rep=$5 pack=$6 lx=$7 ly=$8 h=$9
  local code=soildem; local extra=()
  if [ "$bonded" = 1 ]; then code=soildem-bonded; extra=(--bonded); fi
  if [ -n "$HERTZ" ]; then extra+=(--hertz-shear-modulus "$HERTZ"); fi
  local log="$SCRATCH/logs/$code-t$th-n$n-rep$rep.log"
  timed "$log" "$SOILDEM" bench --pack "$pack" --lx "$lx" --ly "$ly" --h "$h" \
      --steps "$steps" --threads "$th" "${extra[@]}"
  local line
  line=$(grep -E '^RESULT ' "$log" | tail -1 || true)
  RES_OK=0; RES_T=""; RES_PSPS=""; RES_NOTE=""; RES_VER=""; RES_STEPS=$steps
  [ -n "$line" ] && RES_PSPS=$(echo "$line" | tr ' ' '\n' | sed -n 's/^psps=//p' | head -1)
  if [ "$RUN_RC" -ne 0 ] || [ -z "$RES_PSPS" ]; then
    echo "  $code threads=$th N=$n rep=$rep FAILED (rc=$RUN_RC), log: $log" >&2
    tail -5 "$log" >&2 || true
    RES_PSPS=""; RES_NOTE="failed rc=$RUN_RC"; return 0
  fi
  # loop time: the RESULT's seconds= if given, else N * steps / psps
  RES_T=$(echo "$line" | tr ' ' '\n' | sed -n 's/^seconds=//p' | head -1)
  [ -n "$RES_T" ] || RES_T=$(calc "'%.6g' % ($n * $steps / float('$RES_PSPS'))")
  RES_NOTE="${line#RESULT }"
  # identify the build: a binary rebuilt in the middle of a session shows up as a second id
  RES_VER="build $( (sha256sum "$SOILDEM" 2>/dev/null || echo unknown) | cut -c1-12)"
  RES_OK=1
}

# measure CODE RANKS N REP once-function args...: runs, reruns disturbed runs, records
measure() {
  local code=$1 np=$2 n=$3 rep=$4; shift 4
  local try=0
  while :; do
    "$@"
    if [ "$RES_OK" = 1 ] && gt "$RUN_OTHER" "$MAX_LOAD" && [ "$try" -lt "$RETRIES" ]; then
      try=$((try + 1))
      echo "  ($code ranks=$np N=$n rep=$rep disturbed: other load $RUN_OTHER cores; rerun $try/$RETRIES)" >&2
      continue
    fi
    break
  done
  case "$code" in lammps) LMP_VER=${LMP_VER:-$RES_VER} ;; liggghts) LIG_VER=${LIG_VER:-$RES_VER} ;; esac
  local note=$RES_NOTE
  gt "$RUN_OTHER" "$MAX_LOAD" && note="${note:+$note }DISTURBED"
  if [ "$RES_OK" = 1 ]; then
    printf '  %-14s ranks=%s N=%-6s steps=%-6s rep=%s loop=%8.3f s  psps=%-12s other_load=%s %s\n' \
      "$code" "$np" "$n" "$RES_STEPS" "$rep" "$RES_T" "$RES_PSPS" "$RUN_OTHER" \
      "$(echo "$note" | grep -oE 'cpu=[0-9.]+%?|DISTURBED|atoms=[0-9]+|procs=[0-9]+' | tr '\n' ' ' || true)"
  fi
  note=${note//\"/\'}
  echo "$code,\"$RES_VER\",$np,$n,$RES_STEPS,$rep,$RES_T,$RES_PSPS,$RUN_OTHER,\"$note\"" >> "$RAW"
}

echo "soildem peer benchmark  $(date -u +%Y-%m-%dT%H:%M:%SZ)"
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //')  cores: $(nproc)"
echo "sizes=$SIZES ranks=$RANKS reps=$REPS particle-steps/run=$PS max-load=$MAX_LOAD scratch=$SCRATCH"

DO_LMP=0; DO_LIG=0; DO_SOIL=0
if [ $PEERS = 1 ]; then
  if [ -n "$HERTZ" ]; then echo "--hertz: LAMMPS skipped (its gran/hertz/history takes other parameters)" >&2
  elif have "$LMP"; then DO_LMP=1; else echo "LAMMPS ($LMP) not found: skipped" >&2; fi
  if have "$LIGGGHTS"; then DO_LIG=1; else echo "LIGGGHTS ($LIGGGHTS) not found: skipped" >&2; fi
  if [ "$RANKS" != 1 ] && ! have "$MPIRUN"; then
    echo "$MPIRUN not found: only 1-rank runs" >&2; RANKS=1
  fi
fi
if [ -x "$SOILDEM" ]; then DO_SOIL=1; else echo "soildem binary (${SOILDEM#$REPO/}) not found: soildem skipped (cargo build --release)" >&2; fi

IFS=, read -r -a SIZE_LIST <<< "$SIZES"
IFS=, read -r -a RANK_LIST <<< "$RANKS"
for n in "${SIZE_LIST[@]}"; do
  read -r pack lx ly h < <(pack_geom "$n")
  [ -n "${pack:-}" ] && [ -f "$pack" ] || { echo "no pack for N=$n" >&2; exit 1; }
  steps=$(steps_for "$n")
  echo "== N=$n  pack=${pack#$REPO/}  walls [0,$lx]x[0,$ly]x[0,$h]  steps=$steps"
  data="$SCRATCH/pack$n.data"
  if [ $DO_LMP = 1 ] || [ $DO_LIG = 1 ]; then
    python3 "$BENCH/csv2lammps.py" "$pack" "$data" --lx "$lx" --ly "$ly" --h "$h" 2>/dev/null
  fi
  for np in "${RANK_LIST[@]}"; do
    for rep in $(seq 1 "$REPS"); do
      if [ $DO_LMP = 1 ]; then
        measure lammps "$np" "$n" "$rep" peer_once lammps "$LMP" "$BENCH/peers/lammps-bench.in" \
          "$np" "$n" "$steps" "$rep" "$data" "$lx" "$ly" "$h"
      fi
      if [ $DO_LIG = 1 ]; then
        measure liggghts "$np" "$n" "$rep" peer_once liggghts "$LIGGGHTS" "$BENCH/peers/liggghts-bench${HERTZ:+-hertz}.in" \
          "$np" "$n" "$steps" "$rep" "$data" "$lx" "$ly" "$h"
      fi
      if [ $DO_SOIL = 1 ]; then
        measure soildem "$np" "$n" "$rep" soildem_once "$np" 0 "$n" "$steps" "$rep" "$pack" "$lx" "$ly" "$h"
        measure soildem-bonded "$np" "$n" "$rep" soildem_once "$np" 1 "$n" "$steps" "$rep" "$pack" "$lx" "$ly" "$h"
      fi
    done
  done
done

mkdir -p "$BENCH/results"
stamp=$(date +%Y-%m-%d)
suffix=$([ -n "$HERTZ" ] && echo "-hertz" || echo "")$([ $QUICK = 1 ] && echo "-quick" || echo "")
OUTCSV="$BENCH/results/peers-$stamp$suffix.csv"
[ -e "$OUTCSV" ] && OUTCSV="$BENCH/results/peers-$stamp-$(date +%H%M%S)$suffix.csv"

python3 - "$RAW" "$OUTCSV" "$REPO" "$LMP_VER" "$LIG_VER" "$MAX_LOAD" <<'PY'
import csv, statistics, sys, os
raw, out, repo, lmp_ver, lig_ver, max_load = sys.argv[1:7]
max_load = float(max_load)
rows = list(csv.DictReader(open(raw)))
groups = {}
for r in rows:
    key = (r["code"], int(r["ranks"]), int(r["n"]))
    groups.setdefault(key, []).append(r)
order = {"lammps": 0, "liggghts": 1, "soildem": 2, "soildem-bonded": 3}
summary = []
for key in sorted(groups, key=lambda k: (k[2], order.get(k[0], 9), k[1])):
    ok = [r for r in groups[key] if r["psps"]]
    loops = [float(r["loop_s"]) for r in ok]
    psps = [float(r["psps"]) for r in ok]
    loads = [float(r["other_load"] or 0) for r in ok]
    vers = sorted(set(r["version"] for r in groups[key] if r["version"]))
    ver = ";".join(vers)
    if len(vers) > 1:
        print("WARNING: %s ranks=%d N=%d ran with %d different binaries (%s): rebuilt during the session?"
              % (key[0], key[1], key[2], len(vers), ver))
    g = lambda f, xs: (f % xs) if ok else ""
    summary.append(dict(code=key[0], version=ver, ranks=key[1], n=key[2],
                        steps=ok[0]["steps"] if ok else groups[key][0]["steps"],
                        runs=len(ok), failed=len(groups[key]) - len(ok),
                        disturbed=sum(1 for x in loads if x > max_load),
                        loop_s_median=g("%.4g", statistics.median(loops)) if ok else "",
                        psps_median=g("%.4g", statistics.median(psps)) if ok else "",
                        psps_min=g("%.4g", min(psps)) if ok else "",
                        psps_max=g("%.4g", max(psps)) if ok else "",
                        other_load_max=g("%.2f", max(loads)) if ok else "",
                        loop_s_all=";".join("%.4g" % x for x in loops),
                        psps_all=";".join("%.4g" % x for x in psps)))
print()
if lmp_ver: print("LAMMPS version:   %s" % lmp_ver)
if lig_ver: print("LIGGGHTS version: %s" % lig_ver)
print("ranks = MPI ranks (LAMMPS, LIGGGHTS) or threads (soildem); median of the runs")
print("%-15s %5s %7s %6s %4s %12s %13s %13s" % ("code", "ranks", "N", "steps", "runs",
      "loop s (med)", "psps (median)", "psps min-max"))
for s in summary:
    extra = ""
    if s["failed"]: extra += "  %d failed" % s["failed"]
    if s["disturbed"]: extra += "  %d disturbed (other load up to %s cores)" % (s["disturbed"], s["other_load_max"])
    print("%-15s %5d %7d %6s %4d %12s %13s %13s%s" % (s["code"], s["ranks"], s["n"], s["steps"], s["runs"],
          s["loop_s_median"] or "-", s["psps_median"] or "-",
          ("%s-%s" % (s["psps_min"], s["psps_max"])) if s["runs"] else "-", extra))
med = {(s["code"], s["ranks"], s["n"]): float(s["psps_median"]) for s in summary if s["psps_median"]}
ratios = []
for (code, r, n), v in sorted(med.items(), key=lambda kv: (kv[0][2], kv[0][1], kv[0][0])):
    if not code.startswith("soildem"):
        continue
    for peer in ("lammps", "liggghts"):
        if (peer, r, n) in med:
            ratios.append("  N=%-7d %-15s %d thread(s) / %-8s %d rank(s): %.3g"
                          % (n, code, r, peer, r, v / med[(peer, r, n)]))
if ratios:
    print("\nratios of particle-steps/s, soildem / peer, same number of cores:")
    print("\n".join(ratios))
fields = ["code", "version", "ranks", "n", "steps", "runs", "failed", "disturbed", "loop_s_median",
          "psps_median", "psps_min", "psps_max", "other_load_max", "loop_s_all", "psps_all"]
with open(out, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=fields)
    w.writeheader()
    w.writerows(summary)
print("\nwrote %s" % os.path.relpath(out, repo))
PY
