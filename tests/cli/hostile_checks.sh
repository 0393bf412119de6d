#!/bin/sh
# Hostile inputs whose checks need a pipeline (docs/quality.md).  Run by run.sh:
#   hostile_checks.sh CASE
set -u
tiny="-l tests/data/tiny-layout.ini"
case $1 in
long_history) # a 1400-character operand: the history line holds it whole and re-runs the command
  p=tests/data/tiny.lst
  i=0
  while [ $i -lt 700 ]; do p=./$p; i=$((i + 1)); done
  decode -q $tiny "$p" > "$IMD_WORK/a"
  args=$(sed -n '1s/^# decode [^|]*| \(.*\) | frames=.*/\1/p' "$IMD_WORK/a")
  [ "$args" = "--quiet --layout=tests/data/tiny-layout.ini $p" ] || { echo "history: $args"; exit 1; }
  # shellcheck disable=SC2086 # the history's words, as written
  decode $args > "$IMD_WORK/b" && cmp -s "$IMD_WORK/a" "$IMD_WORK/b" && echo "re-runs" ;;
wide) # 100,000 columns: read in n log n (27 s before), one of them analysed
  awk 'BEGIN { n = 100000; printf "t_s"; for (i = 0; i < n; i++) printf ",c%d_m", i; print ""
    for (k = 0; k < 4; k++) { printf "%g", k / 10; for (i = 0; i < n; i++) printf ",%d", (i + k) % 3; print "" } }' |
    fftspec -q -c c99999_m | grep -v '^#' ;;
long_line) # 10 MB without a newline: refused at 4 MiB, not read whole into memory
  head -c 10000000 /dev/zero | tr '\0' a | fftspec ;;
dumps) # 0.8 MB of "00E0 00": each line a new dump (570 MB before), refused at the 17th
  awk 'BEGIN { for (i = 0; i < 100000; i++) print "00E0 00" }' | decode -q ;;
*) echo "hostile_checks.sh: no case $1"; exit 2 ;;
esac
