#!/usr/bin/env bash
# dem-run beside LIGGGHTS (3.8.0) and LAMMPS (GRANULAR) on the same films, cores and minutes.
# Usage: bench/peers.sh [BUILD_DIR] [ROUNDS]   (needs the built tools and bench/peer_stiffness)
# Environment: FILMS (default "20k 100k compacted"), THREADS (default "1 2"), WORK (a folder kept
# between runs for the films; default a temporary one), STEPS_20K, STEPS_100K, STEPS_COMPACTED,
# DT (the benchmark runs' time step, default 5e-13 s; the check always runs at 5e-13 s),
# OMP_WAIT_POLICY (dem-run's threads between passes; default libgomp's own).
#
# At the default time step the films do not hold together: without adhesion their primaries push
# apart from their contact overlap, in all three codes alike (the compacted film's coordination
# falls from 3.17 to 1.75 within 50 steps and to 0.13 within 500), so most of a run's steps have
# few contacts, and their cost is the lists' rebuilds. DT=5e-15 measures the films as the adhesion
# and bridges hold them in a compaction: over 1,000 steps the primaries move a hundredth as far,
# every contact of step 0 lasts the whole run, and no code rebuilds its list.
#
# 1. Checks that the peers do what dem-run does: on a film of equal primaries (one size class, so
#    that one Hertz constant is exactly ours), kinetic energy and coordination after 500 and 1000
#    steps of Hertz alone (all three codes) and Hertz with viscous normal damping (LAMMPS'
#    `damping velocity` is our law for one size class), to a relative 1e-6; on every benchmark film,
#    the coordination at step 0 (the same contact pairs) exactly.
# 2. Runs, alternately and ROUNDS times, each code at 1 and 2 cores: dem-run with its contacts-only
#    set (hertz, damping, sliding, rolling), with bridges and walls added, and the full model; the
#    peers with their contacts-only set (Hertz, normal damping, tangential history, rolling
#    friction). Prints particle-steps/s per core (the codes' own loop timers: setup excluded) and
#    the ratio to each peer per round, with medians. docs/performance.md says what cannot match.
set -euo pipefail
HERE=$(cd "$(dirname "$0")/.." && pwd)
. "$HERE/bench/peer_common.sh"
mkdir -p "${1:-$HERE/build}"
B=$(cd "${1:-$HERE/build}" && pwd)
ROUNDS=${2:-3}
FILMS=${FILMS:-20k 100k compacted}
THREADS=${THREADS:-1 2}
DT=${DT:-5e-13}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# dem-run's threads wait between passes as libgomp does by default (a short spin, then sleep),
# as a run with the cores to itself gets them; the peers' MPI ranks poll while they wait. Set
# OMP_WAIT_POLICY=passive to measure the workflows' setting (their `make -j` shares the cores).

missing=()
command -v liggghts >/dev/null || missing+=(liggghts)
command -v lmp >/dev/null || missing+=(lammps)
command -v mpirun >/dev/null || missing+=(openmpi-bin)
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -eq 0 ]; then
    echo "peers: installing ${missing[*]}" >&2
    DEBIAN_FRONTEND=noninteractive apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "peers: needs the Debian packages ${missing[*]}: sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
fi
for t in dem-run deposit convert gen-aggregates bench/peer_stiffness; do
  if [ ! -x "$B/$t" ]; then  # a fresh clone: build the Release tools first
    command -v cmake >/dev/null || { echo "peers: needs cmake and the build packages: run ./quickstart test once, or see README.md" >&2; exit 1; }
    echo "peers: building the Release tools in $B" >&2
    cmake -S "$HERE" -B "$B" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$B" -j "$(nproc)" --target dem-run deposit convert gen-aggregates peer_stiffness >/dev/null
    break
  fi
done
if [ -n "${WORK:-}" ]; then mkdir -p "$WORK"; T=$(cd "$WORK" && pwd); else
  T=$(mktemp -d); trap 'rm -rf "$T"' EXIT; fi

# --- inputs ---------------------------------------------------------------------------------------
# The peers read the contact (DEM) radius, d'/2 = d/2 + 0.075 nm, and density 4230 kg/m3: the
# radius and mass dem-run uses for Hertz overlap and inertia.
SHIFT=0.075e-9
# Neighbour lists as ours: skin 1 nm, checked every step, rebuilt once a particle moved half of it.
NEIGH="neighbor 1e-9 bin
neigh_modify delay 0 every 1 check yes"

# The integration and output both peers share: STEPS THERMO -> input lines (kinetic energy and
# mean coordination every THERMO steps).
run_and_report() {
  cat <<EOF
timestep ${3:-5e-13}
fix 1 all nve/sphere
compute cnt all contact/atom
compute csum all reduce sum c_cnt
compute ke all ke
variable coord equal c_csum/atoms
thermo_style custom step c_ke v_coord
thermo_modify format float %.10g
thermo $2
run $1
EOF
}

# liggghts_input DATA STEPS YOUNG COR MU MUR THERMO [DT]
liggghts_input() {
  cat <<EOF
atom_style granular
atom_modify map array
units si
boundary p p m
newton off
hard_particles yes
communicate single vel yes
read_data $1
$NEIGH
fix m1 all property/global youngsModulus peratomtype $3
fix m2 all property/global poissonsRatio peratomtype 0.28
fix m3 all property/global coefficientRestitution peratomtypepair 1 $4
fix m4 all property/global coefficientFriction peratomtypepair 1 $5
fix m5 all property/global coefficientRollingFriction peratomtypepair 1 $6
pair_style gran model hertz tangential $([ "$5" = 0 ] && echo no_history || echo history) $([ "$6" = 0 ] || echo "rolling_friction epsd2")
pair_coeff * *
$(run_and_report "$2" "$7" "${8:-5e-13}")
EOF
}

# lammps_input DATA STEPS KN ETA TANGENTIAL ROLLING THERMO [DT]
lammps_input() {
  cat <<EOF
units si
atom_style sphere
boundary p p m
read_data $1
pair_style granular
pair_coeff * * hertz $3 $4 damping velocity tangential $5 $6
$NEIGH
comm_modify vel yes
$(run_and_report "$2" "$7" "${8:-5e-13}")
EOF
}

# run_peer PROGRAM INPUT CORES -> its log on stdout
run_peer() {
  local dir=$(dirname "$2")
  if [ "$3" = 1 ]; then (cd "$dir" && "$1" -in "$(basename "$2")" -log none)
  else (cd "$dir" && mpirun --oversubscribe --bind-to core -np "$3" "$1" -in "$(basename "$2")" -log none); fi
}
# thermo rows "step ke coord" of a peer log
thermo_rows() { awk '/^ *Step/{on=1; next} /^Loop time/{on=0} on && NF==3 && $1 ~ /^[0-9]+$/'; }
param() { awk -v k="$2" '$1==k{print $2}' "$1"; }
# close A B TOL: relative agreement
close() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN{d=a-b; if(d<0)d=-d; s=(a<0?-a:a); exit !(d<=t*s || d<1e-300)}'; }

# --- 1. the peers against dem-run -----------------------------------------------------------------
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(date -u +%F)"
echo "peers: LIGGGHTS-PUBLIC $(dpkg-query -W -f='${Version}' liggghts 2>/dev/null), LAMMPS $(dpkg-query -W -f='${Version}' lammps 2>/dev/null) (Debian packages)"
V=$T/validate
mkdir -p "$V"
if [ ! -f "$V/film.h5" ]; then
  "$B/gen-aggregates" --primaries 2000 --dp-median 9 --dp-gsd 1 --dp-min 8.9999 --dp-max 9.0001 \
    --seed 3 -q -o "$V/lib.h5"
  "$B/deposit" "$V/lib.h5" --primaries 2000 --box 2e-7,2e-7 --seed 5 -q -o "$V/film.h5"
fi
"$B/bench/peer_stiffness" "$V/film.h5" > "$V/hertz.txt"
[ "$(param "$V/hertz.txt" classes)" = 1 ] || { echo "peers: validation film has several classes" >&2; exit 1; }
"$B/convert" "$V/film.h5" --to liggghts --atom-style granular --radius-shift $SHIFT -q -o "$V/lig.data"
"$B/convert" "$V/film.h5" --to lammps --atom-style sphere --radius-shift $SHIFT -q -o "$V/lmp.data"
KN=$(param "$V/hertz.txt" lammps_kn)
YOUNG=$(param "$V/hertz.txt" liggghts_youngs_modulus)
# g_n (2 R*)^2 for two equal contact spheres: the damping coefficient of our normal law.
ETA=$(awk -v r="$(param "$V/hertz.txt" R_eff)" 'BEGIN{printf "%.9g", 5e6 * 4 * r * r}')
ours_rows() {  # effects -> "step ke coord" rows
  "$B/dem-run" run "$V/film.h5" --steps 1000 --observe-every 500 --effects "$1" --threads 1 -q \
    --table "$V/ours.tsv" -o "$V/ours.h5" && awk 'NR>1{print $1, $3, $4}' "$V/ours.tsv"
}
liggghts_input lig.data 1000 "$YOUNG" 1.0 0 0 500 > "$V/in.lig_hertz"
lammps_input lmp.data 1000 "$KN" 0 "linear_nohistory 0 0" "" 500 > "$V/in.lmp_hertz"
lammps_input lmp.data 1000 "$KN" "$ETA" "linear_nohistory 0 0" "" 500 > "$V/in.lmp_damped"
fail=0
check() {  # label ours_rows peer_rows
  local ok=yes
  while read -r s k c && read -r s2 k2 c2 <&3; do
    { [ "$s" = "$s2" ] && close "$k" "$k2" 1e-6 && close "$c" "$c2" 1e-9; } || ok=no
    echo "| $1 | $s | $k | $k2 | $c | $c2 |"
  done < <(echo "$2") 3< <(echo "$3")
  [ $ok = yes ] || { echo "peers: $1 differs beyond 1e-6" >&2; fail=1; }
}
echo
echo "Check: $(awk '/atoms$/{print $1}' "$V/lig.data") equal primaries (d = 9 nm), dt 5e-13 s"
echo
echo "| run | step | kinetic energy, dem-run (J) | peer (J) | coordination, dem-run | peer |"
echo "|---|---|---|---|---|---|"
H=$(ours_rows hertz)
check "hertz: LIGGGHTS" "$H" "$(run_peer liggghts "$V/in.lig_hertz" 1 | thermo_rows)"
check "hertz: LAMMPS" "$H" "$(run_peer lmp "$V/in.lmp_hertz" 1 | thermo_rows)"
check "hertz + damping: LAMMPS" "$(ours_rows hertz,damping)" "$(run_peer lmp "$V/in.lmp_damped" 1 | thermo_rows)"
[ $fail = 0 ] || exit 1

# --- 2. the benchmark films -----------------------------------------------------------------------
make_film() {  # name -> $T/NAME.h5
  local f=$T/$1.h5
  [ -f "$f" ] && return 0
  case $1 in
    20k) "$B/deposit" --primaries 20000 --box 4e-7,4e-7 --seed 5 -q -o "$f" ;;
    100k) "$B/deposit" --primaries 100000 --box 8.94e-7,8.94e-7 --seed 5 -q -o "$f" ;;
    compacted)
      # The demo's film (2,344 primaries, 250 nm box) compacted to 3.4 MPa, tiled 3 x 3 laterally
      # (the film is periodic in x and y, so the tiles join without seams): 21,258 primaries.
      make -s -C "$HERE/workflows/demo" BIN="$B" OUT="$T/demo" PRESSURES=3.4 "$T/demo/compact-3.4.h5" >&2
      "$B/convert" "$T/demo/compact-3.4.h5" --to lammps --atom-style "hybrid sphere bond" -q -o "$T/c1.data"
      # Atoms rows: id type x y z diameter density molecule (the aggregate), written tile after
      # tile (each tile's primaries together, as in one larger deposited film); each tile gets
      # its own aggregates; the film is at rest after the tiling (velocities are not carried).
      awk -v n=3 '
        /xlo xhi/{lx=$2-$1; $2=$1+n*lx; print; next} /ylo yhi/{ly=$2-$1; $2=$1+n*ly; print; next}
        / atoms$/{print $1*n*n, "atoms"; next}
        /^Velocities/{exit}
        /^Atoms/{atoms=1; print; next}
        atoms && NF==8 {row[++na]=$0; if ($8+0>m) m=$8; next}
        !atoms || na==0 {print}
        END {for(a=0;a<n;a++) for(b=0;b<n;b++) for(q=1;q<=na;q++) {split(row[q],c," ");
          printf "%d %s %.17g %.17g %s %s %s %d\n", ++k, c[2], c[3]+a*lx, c[4]+b*ly, c[5], c[6], c[7], c[8]+(a*n+b)*(m+1)}}' \
        "$T/c1.data" > "$T/c3.data"
      "$B/convert" "$T/c3.data" -q -o "$f" ;;
  esac
}
steps_for() { case $1 in 20k) echo "${STEPS_20K:-1000}" ;; 100k) echo "${STEPS_100K:-300}" ;; *) echo "${STEPS_COMPACTED:-1000}" ;; esac; }
CONTACTS=hertz,damping,sliding,rolling
BONDED=$CONTACTS,bridges,walls
FULL=capillary,solvation,$BONDED
declare -A RATE
for film in $FILMS; do
  make_film "$film"
  steps=$(steps_for "$film")
  "$B/bench/peer_stiffness" "$T/$film.h5" > "$T/$film.hertz"
  "$B/convert" "$T/$film.h5" --to liggghts --atom-style granular --radius-shift $SHIFT -q -o "$T/$film.lig.data"
  "$B/convert" "$T/$film.h5" --to lammps --atom-style sphere --radius-shift $SHIFT -q -o "$T/$film.lmp.data"
  kn=$(param "$T/$film.hertz" lammps_kn) young=$(param "$T/$film.hertz" liggghts_youngs_modulus)
  eta=$(awk -v r="$(param "$T/$film.hertz" R_eff)" 'BEGIN{printf "%.9g", 5e6 * 4 * r * r}')
  # Tangential and rolling stiffness of the order of the Hertz force at delta_0 over our slip
  # length (a few N/m); friction 0.3, rolling friction 0.1: their values do not change the cost.
  liggghts_input "$film.lig.data" "$steps" "$young" 0.5 0.3 0.1 "$steps" "$DT" > "$T/in.$film.lig"
  lammps_input "$film.lmp.data" "$steps" "$kn" "$eta" "linear_history 5 0 0.3" "rolling sds 5 0 0.1" "$steps" "$DT" > "$T/in.$film.lmp"
  n=$(awk '/ atoms$/{print $1}' "$T/$film.lmp.data")
  # The same contact pairs at step 0 in all three codes.
  c0=$("$B/dem-run" run "$T/$film.h5" --steps 0 --effects $CONTACTS -q --table - -o "$T/o.h5" 2>&1 | awk 'NR==2{print $4}')
  for code in liggghts lmp; do
    ext=$([ $code = lmp ] && echo lmp || echo lig)
    sed "s/^run .*/run 0/" "$T/in.$film.$ext" > "$T/in.$film.$ext.0"
    cp=$(run_peer $code "$T/in.$film.$ext.0" 1 | thermo_rows | awk '{print $3}')
    close "$c0" "$cp" 1e-9 || { echo "peers: $film: coordination $c0 (dem-run) against $cp ($code)" >&2; exit 1; }
  done
  echo "film $film: $n primaries, coordination at step 0 $c0 in all three codes, $steps steps per run" >&2
  for r in $(seq "$ROUNDS"); do
    for th in $THREADS; do
      for set in contacts bonded full; do
        eff=$([ $set = contacts ] && echo $CONTACTS || { [ $set = bonded ] && echo $BONDED || echo $FULL; })
        RATE[$film,$th,$set,$r]=$(OMP_NUM_THREADS=$th "$B/dem-run" run "$T/$film.h5" --steps "$steps" \
          --dt "$DT" --observe-every "$steps" --effects "$eff" -o "$T/o.h5" 2>&1 | our_rate)
      done
      RATE[$film,$th,liggghts,$r]=$(run_peer liggghts "$T/in.$film.lig" "$th" | peer_rate)
      RATE[$film,$th,lammps,$r]=$(run_peer lmp "$T/in.$film.lmp" "$th" | peer_rate)
      echo "  round $r, $th core(s): ours $(for s in contacts bonded full; do printf '%s ' "${RATE[$film,$th,$s,$r]}"; done)liggghts ${RATE[$film,$th,liggghts,$r]} lammps ${RATE[$film,$th,lammps,$r]}" >&2
    done
  done
done

echo
echo "Time step $DT s. Particle-steps per second per core, median of $ROUNDS rounds (each round runs every code once,"
echo "one after the other); ratios are the medians of the per-round ratios, with their range."
echo
echo "| film | cores | LIGGGHTS | LAMMPS | dem-run contacts | vs LIGGGHTS | vs LAMMPS | + bridges, walls | vs LIGGGHTS | full model | 2-core efficiency (contacts / bonded / full / LIGGGHTS / LAMMPS) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
stat() {  # film th what -> median per core
  for r in $(seq "$ROUNDS"); do echo "${RATE[$1,$2,$3,$r]}"; done | median | xargs -I{} awk -v x={} -v c="$2" 'BEGIN{printf "%.3g", x / c}'
}
ratio() {  # film th a b -> "median (min-max)"
  for r in $(seq "$ROUNDS"); do awk -v a="${RATE[$1,$2,$3,$r]}" -v b="${RATE[$1,$2,$4,$r]}" 'BEGIN{printf "%.4f\n", a / b}'; done |
    sort -g | awk '{a[NR]=$1} END{m=(NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2; printf "%.2f (%.2f-%.2f)", m, a[1], a[NR]}'
}
eff() {  # film what -> median over rounds of rate(2)/(2 rate(1))
  for r in $(seq "$ROUNDS"); do awk -v a="${RATE[$1,2,$2,$r]}" -v b="${RATE[$1,1,$2,$r]}" 'BEGIN{printf "%.4f\n", a / (2 * b)}'; done |
    median | awk '{printf "%.0f%%", 100 * $1}'
}
for film in $FILMS; do
  for th in $THREADS; do
    e=""
    if [ "$th" = 2 ] && [[ " $THREADS " == *" 1 "* ]]; then
      e="$(eff "$film" contacts) / $(eff "$film" bonded) / $(eff "$film" full) / $(eff "$film" liggghts) / $(eff "$film" lammps)"
    fi
    echo "| $film | $th | $(stat "$film" "$th" liggghts) | $(stat "$film" "$th" lammps) | $(stat "$film" "$th" contacts) | $(ratio "$film" "$th" contacts liggghts) | $(ratio "$film" "$th" contacts lammps) | $(stat "$film" "$th" bonded) | $(ratio "$film" "$th" bonded liggghts) | $(stat "$film" "$th" full) | $e |"
  done
done

echo
echo "Per round: dem-run's contacts-only rate over each peer's (LIGGGHTS / LAMMPS), rounds in order."
echo
echo "| film | cores | $(for r in $(seq "$ROUNDS"); do printf 'round %s | ' "$r"; done)"
echo "|---|---|$(for r in $(seq "$ROUNDS"); do printf -- '---|'; done)"
for film in $FILMS; do
  for th in $THREADS; do
    printf '| %s | %s | ' "$film" "$th"
    for r in $(seq "$ROUNDS"); do
      awk -v a="${RATE[$film,$th,contacts,$r]}" -v l="${RATE[$film,$th,liggghts,$r]}" \
        -v m="${RATE[$film,$th,lammps,$r]}" 'BEGIN{printf "%.2f / %.2f | ", a / l, a / m}'
    done
    echo
  done
done
