#!/usr/bin/env bash
# Accuracy against time for the analysers (docs/accuracy.md). Usage: bench/accuracy.sh [BUILD_DIR]
set -euo pipefail
B=${1:-build}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
field() { sed "s/.*\"$1\": \([-0-9.e+]*\).*/\1/"; }
now() { date +%s.%N; }
echo "## porosity: body-centred cubic lattice (exact porosity 1 - pi sqrt(3)/8 = 0.319825)"
"$B/../bench/make_lattice.py" "$T/bcc.txt"
"$B/convert" "$T/bcc.txt" --length-unit nm --box 80.82904,80.82904,230 -o "$T/bcc.h5"
echo "| samples | porosity | error | standard error | time (s) |"
echo "|---|---|---|---|---|"
for n in 1000 10000 100000 1000000 10000000; do
  t0=$(now); j=$("$B/porosity" "$T/bcc.h5" --zmin 3.30940e-8 --zmax 1.48564e-7 --samples $n --json -q); t1=$(now)
  p=$(echo "$j" | field porosity); se=$(echo "$j" | field standard_error)
  awk -v n=$n -v p=$p -v se=$se -v t=$(awk -v a=$t0 -v b=$t1 'BEGIN{print b-a}') 'BEGIN{printf "| %d | %.6f | %.2e | %.2e | %.2f |\n", n, p, p - (1 - 3.14159265358979 * sqrt(3) / 8), se, t}'
done
echo
echo "## psd: deposited film of 20,000 primaries, change of d50 against the tightest tolerance"
"$B/deposit" --primaries 20000 --box 4e-7,4e-7 --seed 5 -q -o "$T/f.h5"
ref=$("$B/psd" "$T/f.h5" --tolerance 0.001 --json -q | field d50)
echo "| tolerance | pore points | d50 (nm) | change of d50 | time (s) |"
echo "|---|---|---|---|---|"
for tol in 0.05 0.02 0.01 0.005 0.002; do
  t0=$(now); j=$("$B/psd" "$T/f.h5" --tolerance $tol --min-points 1000 --json -q); t1=$(now)
  d=$(echo "$j" | field d50); n=$(echo "$j" | field samples)
  awk -v tol=$tol -v n=$n -v d=$d -v r=$ref -v t=$(awk -v a=$t0 -v b=$t1 'BEGIN{print b-a}') 'BEGIN{printf "| %g | %d | %.2f | %.2e | %.1f |\n", tol, n, d * 1e9, (d - r) / r, t}'
done
echo "(reference: tolerance 0.001, d50 = $(awk -v r=$ref 'BEGIN{printf "%.3f", r * 1e9}') nm)"
