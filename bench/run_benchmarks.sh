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
# psd on the 98%-porous deposited film: pores of 100-400 nm make each point expensive; the rate is
# measured on 1,000 points (one run), and the points a converged run needs come from one run at 2
# threads when PSD_CONVERGED=1 (long).
for threads in 1 2; do
  p=$(seconds "$B/psd" "$F" --threads $threads --batch 500 --min-points 1000 --max-points 1000 -q)
  echo "| psd, 1000 pore points | 600000 | $threads | $p | $(awk -v s=$p 'BEGIN{printf "%.3g pore points/s", 1000/s}') |"
done
if [ "${PSD_CONVERGED:-0}" = 1 ]; then
  t0=$(date +%s.%N); j=$("$B/psd" "$F" --json -q --threads 2); t1=$(date +%s.%N)
  n=$(echo "$j" | sed 's/.*"samples": \([0-9.e+]*\).*/\1/')
  echo "| psd, converged to 0.1% | 600000 | 2 | $(awk -v a=$t0 -v b=$t1 'BEGIN{print b-a}') | $n pore points |"
fi
echo
"$B/deposit" --primaries 20000 --box 4e-7,4e-7 --seed 5 -q -o "$T/f20k.h5"
"$B/bench/bench_dem" "$T/f20k.h5" 300 "$REPEATS"
