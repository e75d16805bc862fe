#!/usr/bin/env bash
# Paired timing of two antipenumbra binaries on a noisy two-core host.
#
#   tools/bench/paired.sh A B ROUNDS ARGS...
#
# Each round runs `A ARGS... -o a.json` and `B ARGS... -o b.json` at the
# same time, each pinned to one core (taskset), swapping the cores every
# round, and prints both user times. Both runs see the same load, so the
# ratio within a round is meaningful where alternating runs are not. Pass
# `--threads 1` in ARGS. The outputs are left in $TMPDIR (or /tmp) as
# paired-a.json and paired-b.json, to compare.
set -euo pipefail
if [ $# -lt 4 ]; then
  sed -n 2,11p "$0" >&2
  exit 2
fi
a=$1 b=$2 rounds=$3
shift 3
dir=${TMPDIR:-/tmp}
for i in $(seq 1 "$rounds"); do
  if [ $((i % 2)) -eq 1 ]; then ca=0 cb=1; else ca=1 cb=0; fi
  /usr/bin/time -f %U -o "$dir/paired-a.t" taskset -c $ca "$a" "$@" -o "$dir/paired-a.json" >/dev/null 2>&1 &
  /usr/bin/time -f %U -o "$dir/paired-b.t" taskset -c $cb "$b" "$@" -o "$dir/paired-b.json" >/dev/null 2>&1 &
  wait
  echo "round $i: $(basename "$a") $(cat "$dir/paired-a.t") s user, $(basename "$b") $(cat "$dir/paired-b.t") s user"
done
