#!/usr/bin/env bash
# Physics cross-check: soildem, LAMMPS, LIGGGHTS and Yade on the very same pack and contact law.
#
#   validation/peers/run.sh [--out DIR] [--steps 5000] [--every 500]
#
# The benchmark's settled 2,000-ball pack (bench/packs/settled2000.csv) at rest in its box of six
# walls when gravity turns by 20 degrees towards -x, a bonded pack and a pack of rigid dumbbells. The scenes:
#   elastic        linear springs kn = 2e4, ks = 1e4 N/m and Coulomb mu = 0.6, no damping:
#                  soildem, LAMMPS, LIGGGHTS and Yade;
#   local_damping  the same with Cundall's local damping 0.7: soildem and Yade;
#   viscous        the benchmark's model, with viscous dashpots for restitution 0.5: soildem,
#                  LAMMPS and LIGGGHTS;
#   bonded_wave    no walls, no gravity: every pair within 0.1 mm carries a parallel bond (no
#                  linear contacts), a shear wave runs through the pack: soildem and Yade
#                  (make_spin.py, yade_spin.py);
#   bonded_spin    the same pack spinning at 20 rad/s about z (the displacement is measured from
#                  the rigid spin): soildem and Yade;
#   hertz          the tilted pack under the Hertz–Mindlin law (G = 50 MPa, nu = 0.3, mu = 0.6, no
#                  damping): soildem and LIGGGHTS (model hertz);
#   hertz_frictionless  the same without friction: soildem and LIGGGHTS;
#   hertz_displacement  hertz with soildem's shear springs keeping their displacement, as
#                  LIGGGHTS's do: against the LIGGGHTS run of hertz.
#   clumps         the tilted pack with its touching balls joined two by two into rigid dumbbells
#                  (make_clumps.py; 961 dumbbells, 78 free balls), elastic: soildem and LAMMPS
#                  (fix rigid/small);
#   clumps_frictionless  the same without friction: soildem and LAMMPS.
#   periodic       the pack settled in a cell periodic on x and y (bench/packs/periodic2000.csv),
#                  on its floor under its lid, tilted, elastic: it flows through the x faces;
#                  soildem and LAMMPS (boundary p p f, lammps-tilt-periodic.in).
#   shear          simple shear at 2 /s of a cell periodic on x, y and z (sheared216.csv, flow x,
#                  gradient z): soildem's Lees-Edwards boundaries against LAMMPS's tilting
#                  triclinic box (fix deform xz erate, remap v; lammps-shear-periodic.in); also
#                  the cell's stresses side by side (shear-stress.csv).
# Needs target/release/soildem (cargo build --release -p soildem), and `lmp`, `liggghts` and `yade`
# (Debian packages lammps, liggghts, yade); a code that is missing is skipped. Writes DIR (default out/validation)
# and the summary DIR/cross-check.csv: for every pair of codes and every EVERY steps, the RMS
# difference of the ball positions, the RMS displacement since the start, their ratio, the
# largest difference, the kinetic energies and the RMS difference of the contact forces.
set -euo pipefail
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
HERE="$REPO/validation/peers"
OUT="$REPO/out/validation"; STEPS=5000; EVERY=500
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT="$2"; shift ;;
    --steps) STEPS="$2"; shift ;;
    --every) EVERY="$2"; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "unknown option: $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done
SOILDEM=${SOILDEM:-$REPO/target/release/soildem}
LMP=${LMP:-lmp}; LIGGGHTS=${LIGGGHTS:-liggghts}; YADE=${YADE:-yade}
PACK="$REPO/bench/packs/settled2000.csv"; L=0.0693; H=0.1134
MASS=0.0002940530723760046                       # 4/3 pi (3 mm)^3 2600 kg/m3
GRAV=-3.3552176060248105,0,-9.218384609909762    # 9.81 m/s2 turned by 20 degrees
[ -x "$SOILDEM" ] || { echo "build soildem first: cargo build --release -p soildem" >&2; exit 1; }
mkdir -p "$OUT"
have() { command -v "$1" >/dev/null 2>&1; }

for m in elastic local_damping viscous hertz hertz_frictionless hertz_displacement; do
  # The scenes run 5,000 steps with output every 500; other lengths go through a copy.
  scene="$HERE/tilt_$m.toml"
  if [ "$STEPS" != 5000 ] || [ "$EVERY" != 500 ]; then
    sed -e "s/^steps = .*/steps = $STEPS/" -e "s/^interval = .*/interval = $EVERY/" \
        -e "s#\.\./\.\./bench#$REPO/bench#" "$scene" > "$OUT/tilt_$m.toml"
    scene="$OUT/tilt_$m.toml"
  fi
  echo "soildem: $m"
  "$SOILDEM" run "$scene" --out "$OUT/soildem-$m" --quiet
done
for m in bonded_wave bonded_spin; do
  om=$([ $m = bonded_wave ] && echo 0 || echo 20)
  python3 "$HERE/make_spin.py" "$PACK" "$OUT/$m.toml" --omega $om --steps "$STEPS" --every "$EVERY"
  echo "soildem: $m"
  "$SOILDEM" run "$OUT/$m.toml" --out "$OUT/soildem-$m" --quiet
done
python3 "$REPO/bench/csv2lammps.py" "$PACK" "$OUT/pack2000.data" --lx $L --h $H >/dev/null
for m in clumps clumps_frictionless; do
  mu=$([ $m = clumps ] && echo 0.6 || echo 0.0)
  python3 "$HERE/make_clumps.py" "$PACK" "$HERE/tilt_elastic.toml" "$OUT/tilt_$m.toml" \
    "$OUT/pack2000.data" "$OUT/pack2000-$m.data" --friction $mu >/dev/null
  sed -i -e "s/^steps = .*/steps = $STEPS/" -e "s/^interval = .*/interval = $EVERY/" "$OUT/tilt_$m.toml"
  echo "soildem: $m"
  "$SOILDEM" run "$OUT/tilt_$m.toml" --out "$OUT/soildem-$m" --quiet
  if have "$LMP"; then
    echo "lammps: $m"
    mkdir -p "$OUT/lammps-$m"
    "$LMP" -in "$HERE/lammps-tilt-clumps.in" -var data "$OUT/pack2000-$m.data" -var L $L -var H $H \
      -var nsteps "$STEPS" -var every "$EVERY" -var dump "$OUT/lammps-$m/lammps" -var friction $mu \
      -log "$OUT/lammps-$m/log.lammps" -screen none
  fi
done
PPACK="$REPO/bench/packs/periodic2000.csv"
python3 "$REPO/bench/csv2lammps.py" "$PPACK" "$OUT/periodic2000.data" --lx $L --h $H --periodic >/dev/null
sed -e "s/^steps = .*/steps = $STEPS/" -e "s/^interval = .*/interval = $EVERY/" \
    -e "s#\.\./\.\./bench#$REPO/bench#" "$HERE/tilt_periodic.toml" > "$OUT/tilt_periodic.toml"
echo "soildem: periodic"
"$SOILDEM" run "$OUT/tilt_periodic.toml" --out "$OUT/soildem-periodic" --quiet
if have "$LMP"; then
  echo "lammps: periodic"
  mkdir -p "$OUT/lammps-periodic"
  "$LMP" -in "$HERE/lammps-tilt-periodic.in" -var data "$OUT/periodic2000.data" -var H $H \
    -var nsteps "$STEPS" -var every "$EVERY" -var dump "$OUT/lammps-periodic/lammps" \
    -log "$OUT/lammps-periodic/log.lammps" -screen none
fi
# The sheared cell (the spans of shear_periodic.toml).
SLX=0.011299119199144805; SLY=0.011627167944465975; SLZ=0.010985786196533155
python3 "$REPO/bench/csv2lammps.py" "$HERE/sheared216.csv" "$OUT/sheared216.data" --lx $SLX --ly $SLY \
  --h $SLZ --periodic --periodic-z 2>/dev/null
sed -e "s/^steps = .*/steps = $STEPS/" -e "s/^interval = .*/interval = $EVERY/" \
    -e "s#^file = \"sheared216.csv\"#file = \"$HERE/sheared216.csv\"#" "$HERE/shear_periodic.toml" > "$OUT/shear_periodic.toml"
echo "soildem: shear"
"$SOILDEM" run "$OUT/shear_periodic.toml" --out "$OUT/soildem-shear" --quiet
if have "$LMP"; then
  echo "lammps: shear"
  mkdir -p "$OUT/lammps-shear"
  "$LMP" -in "$HERE/lammps-shear-periodic.in" -var data "$OUT/sheared216.data" -var LZ $SLZ \
    -var rate 2.0 -var nsteps "$STEPS" -var every "$EVERY" -var dump "$OUT/lammps-shear/lammps" \
    -log "$OUT/lammps-shear/log.lammps" -screen none
  # soildem's cell.csv against LAMMPS's virial pressure (compression positive in both): the
  # offset against the box's tilt, szz and sxz (sum f_x d_z; LAMMPS's pxz is sum d_x f_z).
  python3 - "$OUT" > "$OUT/shear-stress.csv" <<'PY'
import csv, sys
out = sys.argv[1]
cell = {int(r["step"]): r for r in csv.DictReader(open(out + "/soildem-shear/cell.csv"))}
log = open(out + "/lammps-shear/log.lammps").read().split("\n")
start = [k for k, l in enumerate(log) if l.split()[:1] == ["Step"]][-1]
print("step,offset_m,lammps_tilt_m,szz_pa,lammps_pzz_pa,sxz_pa,lammps_pxz_pa")
for l in log[start + 1:]:
    v = l.split()
    if len(v) < 9 or not v[0].isdigit():
        break
    r = cell.get(int(v[0]))
    if r and int(v[0]) > 0:
        print(",".join([v[0], r["shear_offset"], v[4], r["szz"], v[7], r["sxz"], v[8]]))
PY
fi
for code in lammps liggghts; do
  exe=$([ $code = lammps ] && echo "$LMP" || echo "$LIGGGHTS")
  if ! have "$exe"; then echo "no $exe: $code skipped" >&2; continue; fi
  for m in elastic viscous; do
    echo "$code: $m"
    mkdir -p "$OUT/$code-$m"
    d=$([ $m = elastic ] && echo 0 || echo 1)
    "$exe" -in "$HERE/$code-tilt.in" -var data "$OUT/pack2000.data" -var L $L -var H $H \
      -var nsteps "$STEPS" -var every "$EVERY" -var dump "$OUT/$code-$m/$code" -var dashpots $d \
      -log "$OUT/$code-$m/log.$code" -screen none
  done
done
if have "$LIGGGHTS"; then
  for m in hertz hertz_frictionless; do
    echo "liggghts: $m"
    mkdir -p "$OUT/liggghts-$m"
    mu=$([ $m = hertz ] && echo 0.6 || echo 0)
    "$LIGGGHTS" -in "$HERE/liggghts-tilt-hertz.in" -var data "$OUT/pack2000.data" -var L $L -var H $H \
      -var nsteps "$STEPS" -var every "$EVERY" -var dump "$OUT/liggghts-$m/liggghts" -var friction $mu \
      -log "$OUT/liggghts-$m/log.liggghts" -screen none
  done
fi
if have "$YADE"; then
  # case, script, its options
  while read -r m script opts; do
    echo "Yade: $m"
    # shellcheck disable=SC2086  # $opts holds several words
    "$YADE" -n -x "$HERE/$script" "$PACK" "$OUT/yade-$m.csv" $opts --steps "$STEPS" \
      --every "$EVERY" > "$OUT/yade-$m.log" 2>&1 || { cat "$OUT/yade-$m.log" >&2; exit 1; }
  done <<'CASES'
elastic yade_tilt.py --damping 0
local_damping yade_tilt.py --damping 0.7
bonded_wave yade_spin.py --omega 0
bonded_spin yade_spin.py --omega 20
CASES
else
  echo "no $YADE: Yade skipped" >&2
fi

SUM="$OUT/cross-check.csv"
cmp_pair() { # case first second [compare.py options]
  # (a dump pattern stands for its files: step 0 of the first, the first output of the second)
  [ -e "${2/\*/0}" ] && [ -e "${3/\*/$EVERY}" ] || return 0
  local c=$1 a=$2 b=$3; shift 3
  python3 "$HERE/compare.py" "$a" "$b" --case "$c" --mass $MASS --no-header "$@" >> "$SUM"
}
echo "case,step,rms_diff_m,rms_disp_m,ratio,max_diff_m,ke_first_j,ke_second_j,rms_force_diff_n,rms_force_n" > "$SUM"
cmp_pair elastic:soildem-yade "$OUT/soildem-elastic/history.csv" "$OUT/yade-elastic.csv" --gravity=$GRAV
cmp_pair elastic:soildem-lammps "$OUT/soildem-elastic/history.csv" "$OUT/lammps-elastic/lammps.*.dump" --gravity=$GRAV
cmp_pair elastic:soildem-liggghts "$OUT/soildem-elastic/history.csv" "$OUT/liggghts-elastic/liggghts.*.dump" --gravity=$GRAV
cmp_pair elastic:yade-lammps "$OUT/yade-elastic.csv" "$OUT/lammps-elastic/lammps.*.dump" --gravity=$GRAV
cmp_pair elastic:yade-liggghts "$OUT/yade-elastic.csv" "$OUT/liggghts-elastic/liggghts.*.dump" --gravity=$GRAV
cmp_pair elastic:lammps-liggghts "$OUT/lammps-elastic/lammps.*.dump" "$OUT/liggghts-elastic/liggghts.*.dump" --gravity=$GRAV
cmp_pair local_damping:soildem-yade "$OUT/soildem-local_damping/history.csv" "$OUT/yade-local_damping.csv" --gravity=$GRAV
cmp_pair viscous:soildem-lammps "$OUT/soildem-viscous/history.csv" "$OUT/lammps-viscous/lammps.*.dump" --gravity=$GRAV
cmp_pair viscous:soildem-liggghts "$OUT/soildem-viscous/history.csv" "$OUT/liggghts-viscous/liggghts.*.dump" --gravity=$GRAV
cmp_pair viscous:lammps-liggghts "$OUT/lammps-viscous/lammps.*.dump" "$OUT/liggghts-viscous/liggghts.*.dump" --gravity=$GRAV
cmp_pair hertz:soildem-liggghts "$OUT/soildem-hertz/history.csv" "$OUT/liggghts-hertz/liggghts.*.dump" --gravity=$GRAV
cmp_pair hertz_displacement:soildem-liggghts "$OUT/soildem-hertz_displacement/history.csv" "$OUT/liggghts-hertz/liggghts.*.dump" --gravity=$GRAV
cmp_pair hertz_frictionless:soildem-liggghts "$OUT/soildem-hertz_frictionless/history.csv" "$OUT/liggghts-hertz_frictionless/liggghts.*.dump" --gravity=$GRAV
cmp_pair clumps:soildem-lammps "$OUT/soildem-clumps/history.csv" "$OUT/lammps-clumps/lammps.*.dump" --gravity=$GRAV
cmp_pair clumps_frictionless:soildem-lammps "$OUT/soildem-clumps_frictionless/history.csv" "$OUT/lammps-clumps_frictionless/lammps.*.dump" --gravity=$GRAV
cmp_pair periodic:soildem-lammps "$OUT/soildem-periodic/history.csv" "$OUT/lammps-periodic/lammps.*.dump" --gravity=$GRAV --periodic $L,$L
cmp_pair shear:soildem-lammps "$OUT/soildem-shear/history.csv" "$OUT/lammps-shear/lammps.*.dump" --periodic $SLX,$SLY,$SLZ --shear 2.0 --dt 1e-6
# The spin axis passes through the pack's centre of mass (make_spin.py).
AXIS=$(PYTHONDONTWRITEBYTECODE=1 python3 -c "import csv, sys; sys.path.insert(0, '$HERE'); import make_spin; c = make_spin.centre(list(csv.DictReader(open('$PACK')))); print('%r,%r' % c[:2])")
cmp_pair bonded_wave:soildem-yade "$OUT/soildem-bonded_wave/history.csv" "$OUT/yade-bonded_wave.csv"
cmp_pair bonded_spin:soildem-yade "$OUT/soildem-bonded_spin/history.csv" "$OUT/yade-bonded_spin.csv" --spin "20,$AXIS"
echo
echo "ratio = RMS position difference / RMS displacement since the start (summary: $SUM)"
python3 - "$SUM" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
steps = sorted({int(r["step"]) for r in rows})
show = [s for s in steps if s in (steps[0], steps[len(steps) // 5], steps[len(steps) // 2], steps[-1])]
cases = list(dict.fromkeys(r["case"] for r in rows))
print("%-28s" % "case" + "".join("%12s" % ("step %d" % s) for s in show))
for c in cases:
    by = {int(r["step"]): float(r["ratio"]) for r in rows if r["case"] == c}
    print("%-28s" % c + "".join("%12.4f" % by[s] for s in show))
PY
