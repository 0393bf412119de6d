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
*) echo "hostile_checks.sh: no case $1"; exit 2 ;;
esac
