#!/bin/sh
# Every cell of the accelerometer tables on its reading grid (calib/README.md, "The grid"):
# Table C4.7 is the factory's 6.00 V readings, taken to 0.5 mV, scaled to the 5.044 V
# excitation; Table C4.8 the recalibration's 5 V readings, taken to 1 mV, scaled likewise.
# So each value times 6/5.044 (C4.7) or 5/5.044 (C4.8) lies on its grid to within one unit of
# the printed fifth decimal, scaled (11.9 and 9.9 microvolts).  Prints one line a file: its
# cells, its empty (unreadable) cells, and every cell off the grid; exits 1 if any is off.
#   accel_grid.sh [CALIB_DIR]
set -u
dir=${1:-calib}
status=0
for f in "$dir"/accel-[xyz]-c4.7.csv "$dir"/accel-[xyz]-c4.8.csv; do
  case $f in
    *c4.7.csv) volts=6 grid=0.0005 ;;
    *c4.8.csv) volts=5 grid=0.001 ;;
  esac
  awk -F, -v name="${f##*/}" -v volts=$volts -v grid=$grid '
    function abs(x) { return x < 0 ? -x : x }
    NR == 1 { if ($0 != "input_g,output_rising_V,output_falling_V") { print name ": not a two-branch table"; bad++ } next }
    { for (c = 2; c <= 3; c++) {
        if ($c == "") { empty++; continue }
        cells++
        s = $c * volts / 5.044; n = s / grid; n = n < 0 ? int(n - 0.5) : int(n + 0.5)
        off = abs(s - n * grid)
        if (off > 1e-5 * volts / 5.044 + 1e-12) {
          printf "%s: %s g %s: %s V is %.4f mV off the %g mV grid\n", name, $1, c == 2 ? "rising" : "falling", $c, off * 1000, grid * 1000
          bad++ } } }
    END { printf "%s: %d cells, %d empty, %d off the grid\n", name, cells, empty, bad; exit bad ? 1 : 0 }' "$f" || status=1
done
exit $status
