#!/usr/bin/env bash
# Whether two builds give the same bits: the same films run by OLD_BIN's and NEW_BIN's dem-run
# from a film compacted to 0.05 MPa (walls in contact, contacts with slip, bridges under load), for
# each effect set, at 1 and 2 threads, with the authors' conventions none and all; every dataset
# of the outputs is compared bit for bit (h5diff without tolerance) Prints a table and exits 1 on any
# difference (the groups of the state: /particles, /connectivity, /observables, /filmdem; the
# provenance in /h5md and /parameters names the binary, the paths and the date). An engine refactor that claims "same bits" runs this against the commit before it.
# Usage: bench/bitcheck.sh OLD_BIN NEW_BIN [STEPS]
# Environment: SETS (effect sets separated by spaces), FILMS (deposit --primaries values).
set -euo pipefail
OLD=$1 NEW=$2
STEPS=${3:-400}
SETS=${SETS:-hertz hertz,damping,sliding,rolling capillary,solvation,hertz sliding,hertz bridges,hertz capillary,solvation,hertz,damping,sliding,rolling,bridges capillary,solvation,hertz,damping,sliding,rolling,bridges,walls,drag}
FILMS=${FILMS:-1500}
export OMP_WAIT_POLICY=passive
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
failed=0
# Blocks of 256 primaries where the binary lets one choose: two threads then split the 1,500
# primaries into two blocks (its default minimum, 2,048, would keep one).
blocks() { "$1/dem-run" --help 2>&1 | grep -q min-primaries-per-block && echo --min-primaries-per-block 256; true; }
echo "bitcheck: $OLD against $NEW, $STEPS steps per run; $(date -u +%F)"
echo
echo "| film | effects | threads | conventions | same bits |"
echo "|---|---|---|---|---|"
for n in $FILMS; do
  film=$T/film_$n.h5
  "$OLD/deposit" --primaries "$n" --box 250e-9,250e-9 --seed 11 -q -o "$film"
  "$OLD/dem-run" compact "$film" --target-pressure 0.05e6 --wall-speed 20 -q -o "$T/moved_$n.h5"
  for set in $SETS; do
    for conv in none all; do
      for th in 1 2; do
        args=(run "$T/moved_$n.h5" --steps "$STEPS")
        for side in old new; do
          bin=$OLD; [ $side = new ] && bin=$NEW
          OMP_NUM_THREADS=$th "$bin/dem-run" "${args[@]}" --effects "$set" --authors.conventions "$conv" \
            --observe-every 100 --threads "$th" $(blocks "$bin") -q -o "$T/$side.h5" 2> "$T/$side.err" || true
        done
        same=yes
        if [ ! -f "$T/old.h5" ] || [ ! -f "$T/new.h5" ]; then
          same="no output ($(tail -c 200 "$T/new.err" "$T/old.err" | tr '\n' ' '))"
        else
          for g in particles connectivity observables filmdem; do
            h5diff -q "$T/old.h5" "$T/new.h5" "/$g" "/$g" > /dev/null 2>&1 || same="no (/$g differs)"
          done
        fi
        [ "$same" = yes ] || failed=1
        echo "| $n | $set | $th | $conv | $same |"
        rm -f "$T/old.h5" "$T/new.h5"
      done
    done
  done
done
# The protocol's stages: a descent through two targets (a branch written on the way), then a
# release from the second, both binaries, 1 and 2 threads.
echo
echo "| stages | threads | same bits |"
echo "|---|---|---|"
for th in 1 2; do
  for side in old new; do
    bin=$OLD; [ $side = new ] && bin=$NEW
    OMP_NUM_THREADS=$th "$bin/dem-run" compact "$T/film_${FILMS%% *}.h5" --target-pressure 0.02e6,0.05e6 \
      --wall-speed 20 --threads "$th" $(blocks "$bin") -q --table "$T/${side}_t_{p}.tsv" -o "$T/${side}_c_{p}.h5"
    OMP_NUM_THREADS=$th "$bin/dem-run" release "$T/${side}_c_0.05.h5" --wall-speed 20 \
      --release-height 10e-9 --steady-time 2e-9 --threads "$th" $(blocks "$bin") -q -o "$T/${side}_r.h5"
  done
  same=yes
  for f in c_0.02.h5 c_0.05.h5 r.h5; do
    for g in particles connectivity observables filmdem; do
      h5diff -q "$T/old_$f" "$T/new_$f" "/$g" "/$g" > /dev/null 2>&1 || same="no ($f /$g differs)"
    done
  done
  cmp -s "$T/old_t_0.02.tsv" "$T/new_t_0.02.tsv" || same="no (the 0.02 MPa branch's table differs)"
  [ "$same" = yes ] || failed=1
  echo "| compact to 0.02 and 0.05 MPa, release | $th | $same |"
done
exit $failed
