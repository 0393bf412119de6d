#!/bin/sh
# doc_table.sh TEST_HYSTERESIS PAGE: the table under "### Measured" of docs/calib.md is the one
# test_hysteresis prints (its first, without the input noise), row for row, with its goals line:
# a change that moves any cell of it must bring the page with it.
set -eu
bin=$1 page=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$work" && "$bin" > run.txt 2> run.err) || { echo "doc_table: $bin failed:"; cat "$work/run.err"; exit 1; }
rows='^[|] (demo|slow|fast|spin|small|large) [|] '
awk -v rows="$rows" '/^goals met/ { print; exit } $0 ~ rows { print }' "$work/run.txt" > "$work/run"
awk -v rows="$rows" '/^### Measured/ { f = 1 } f && /^goals met/ { print; exit } f && $0 ~ rows { print }' \
  "$page" > "$work/page"
n=$(wc -l < "$work/run")
[ "$n" -eq 25 ] || { echo "doc_table: test_hysteresis printed $n table rows and goals lines, want 25"; exit 1; }
if diff "$work/page" "$work/run"; then
  echo "the page's table is test_hysteresis's"
else
  echo "doc_table: $page's table differs from test_hysteresis's (<: the page, >: the run)"
  exit 1
fi
