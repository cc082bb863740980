#!/usr/bin/env bash
# Performance tables for docs/performance.md: medians of REPEATS runs of each tool on films of the
# paper's size. Usage: bench/run_benchmarks.sh [BUILD_DIR] [REPEATS]   (needs the built tools)
set -euo pipefail
B=${1:-build}
REPEATS=${2:-3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
seconds() { /usr/bin/time -f %e "$@" 2>&1 >/dev/null | tail -n 1; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo
echo "| stage | primaries | threads | median s | rate |"
echo "|---|---|---|---|---|"
for n in 75000 150000 300000 600000; do
  for threads in 1 2; do
    g=$(for r in $(seq "$REPEATS"); do seconds "$B/gen-aggregates" --primaries $n --threads $threads -q -o "$T/lib$n.h5"; done | median)
    echo "| gen-aggregates | $n | $threads | $g | $(awk -v n=$n -v s=$g 'BEGIN{printf "%.0f aggregates/s", n/39.4/s}') |"
  done
  box=$(awk -v n=$n 'BEGIN{printf "%.3g", 2e-6*sqrt(n/600000)}')
  d=$(for r in $(seq "$REPEATS"); do seconds "$B/deposit" "$T/lib$n.h5" --primaries $n --box $box,$box -q -o "$T/film$n.h5"; done | median)
  echo "| deposit (box ${box} m) | $n | 1 | $d | $(awk -v n=$n -v s=$d 'BEGIN{printf "%.0f aggregates/s", n/39.4/s}') |"
done
F=$T/film600000.h5
for threads in 1 2; do
  p=$(for r in $(seq "$REPEATS"); do seconds "$B/porosity" "$F" --target-error 1e-4 --threads $threads -q; done | median)
  samples=$("$B/porosity" "$F" --target-error 1e-4 --json -q | sed 's/.*"samples": \([0-9.e+]*\).*/\1/')
  echo "| porosity, standard error 1e-4 | 600000 | $threads | $p | $(awk -v n=$samples -v s=$p 'BEGIN{printf "%.3g points/s (%d points)", n/s, n}') |"
done
# psd to convergence (Q2 changes < 0.1% between batches of 2,000 points, the default) on the
# 98%-porous deposited film, whose pores of 100-400 nm make each point expensive.
for threads in 1 2; do
  p=$(for r in $(seq "$REPEATS"); do seconds "$B/psd" "$F" --threads $threads -q -o "$T/psd.h5"; done | median)
  n=$(/usr/bin/python3 -c "import h5py,sys; print(int(h5py.File(sys.argv[1])['results/samples'][()]))" "$T/psd.h5")
  echo "| psd, converged to 0.1% | 600000 | $threads | $p | $(awk -v n=$n -v s=$p 'BEGIN{printf "%.0f pore points/s (%d points)", n/s, n}') |"
done
echo
"$B/deposit" --primaries 20000 --box 4e-7,4e-7 --seed 5 -q -o "$T/f20k.h5"
"$B/bench/bench_dem" "$T/f20k.h5" 300 "$REPEATS"
