# Helpers of the scripts that run dem-run beside LIGGGHTS and LAMMPS (bench/peers.sh,
# bench/peer_instructions.sh, bench/peer_coordination.sh); sourced, not run.

# "Loop time of T on P procs for S steps with N atoms" in a peer's log -> particle-steps/s.
peer_rate() { sed -n 's/^Loop time of \([0-9.e+-]*\) on [0-9]* procs for \([0-9]*\) steps with \([0-9]*\) atoms.*/\1 \2 \3/p' | awk '{printf "%.6g\n", $2 * $3 / $1}'; }
# dem-run's stage rate (setup excluded) from its summary line.
our_rate() { grep -o '([0-9.e+]* particle-steps/s)' | tr -d '(' | awk '{print $1}'; }
median() { sort -g | awk '{a[NR]=$1} END{print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
# peer_input INPUT STEPS DT DATA_DIR: a bench/peers.sh input run for STEPS steps of DT, thermo
# output at its end only, its data file read from DATA_DIR (the copy may live elsewhere).
peer_input() {
  sed -e "s/^run .*/run $2/" -e "s/^thermo [0-9].*/thermo $(($2 > 0 ? $2 : 1))/" \
    -e "s/^timestep .*/timestep $3/" -e "s|^read_data |read_data $4/|" "$1"
}
