#!/usr/bin/env bash
# Memory per rank of a distributed run: the peak resident memory (maximum RSS over the whole run,
# output included) of every rank of `dem-run run` on a deposited film of 100,000 primaries at 1,
# 2, 4 and 8 ranks (oversubscribed: memory needs no core per rank), beside what the rank's share
# of the film predicts:
#   predicted(P) = base(P) + (M(1) - base(1)) * held(P) / N
# where M(1) is one process's peak on the film, base(P) a rank's peak at P ranks on a film of 2,000
# primaries (the process, MPI and libraries), and held(P) the primaries the busiest rank holds
# (owned + ghosts, from the run's own report). Rank 0 also assembles the output film: it is shown
# apart. Needs the MPI build:
#   cmake -S . -B build-mpi -DFILMDEM_MPI=ON && cmake --build build-mpi -j
#   bench/mpi_memory.sh build-mpi [STEPS]
set -euo pipefail
B=${1:-build-mpi}
STEPS=${2:-200}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
N=100000
FILM=${FILM:-$T/f100k.h5}
[ -f "$FILM" ] || "$B/deposit" --primaries $N --box 8.94e-7,8.94e-7 --seed 5 -q -o "$FILM"
"$B/deposit" --primaries 2000 --box 2.5e-7,2.5e-7 --seed 5 -q -o "$T/small.h5"

# One run: "rank maxrss_kB" per rank on stdout, the parallel report line in $T/report.
run() {  # ranks film
  local cmd=("$B/dem-run" run "$2" --steps "$STEPS" -o "$T/out.h5")
  if [ "$1" = 1 ]; then
    /usr/bin/time -f "0 %M" "${cmd[@]}" 2>&1 >/dev/null | grep -E '^0 [0-9]+$'
    : > "$T/report"
  else
    mpirun --oversubscribe -np "$1" sh -c \
      '/usr/bin/time -f "$OMPI_COMM_WORLD_RANK %M" "$@" 2>&1 >/dev/null' sh "${cmd[@]}" |
      tee "$T/log" | grep -E '^[0-9]+ [0-9]+$'
    grep 'ranks (' "$T/log" > "$T/report" || true
  fi
}
echo "| ranks | primaries held by the busiest rank | predicted MB | measured MB, ranks 1.. (max) | rank 0 MB (with the output) | measured / predicted |"
echo "|---|---|---|---|---|---|"
base1=$(run 1 "$T/small.h5" | awk '{print $2/1024}')
m1=$(run 1 "$FILM" | awk '{print $2/1024}')
awk -v m="$m1" -v n=$N 'BEGIN{printf "| 1 | %d | - | - | %.0f | - |\n", n, m}'
for P in 2 4 8; do
  baseP=$(run "$P" "$T/small.h5" | awk '$1 > 0 {if ($2 > m) m = $2} END{print m/1024}')
  run "$P" "$FILM" > "$T/mem"
  held=$(grep -o 'per rank [0-9.e+-]* primaries held' "$T/report" | awk '{split($3, r, "-"); print r[length(r)]}')
  awk -v P="$P" -v b1="$base1" -v bP="$baseP" -v m1="$m1" -v n=$N -v held="$held" '
    $1 == 0 {root = $2/1024; next}
    {if ($2/1024 > top) top = $2/1024}
    END{pred = bP + (m1 - b1) * held / n
        printf "| %d | %.0f | %.0f | %.0f | %.0f | %.2f |\n", P, held, pred, top, root, top/pred}' "$T/mem"
done
