#!/bin/sh
# calib's CLI cases that need more than one line of shell: run by run.sh.
#   calib_checks.sh CASE
set -u
w=$IMD_WORK
tiny="--set tests/data/tinyset/tiny-set.ini"
case $1 in
wide) # 70 columns to pass through besides the codes (calib kept 64)
  awk -F, 'BEGIN { OFS = "," }
    /^#/ { print; next }
    { h = !seen++
      x = ""
      for (i = 1; i <= 70; i++) x = x "," (h ? "x" i "_m" : i)
      print $1 x, $3, $4, $5, $6, $7 }' \
    tests/data/codes-edge.csv > "$w/wide.csv"
  # shellcheck disable=SC2086
  calib -q $tiny "$w/wide.csv" > "$w/out.csv"
  echo "status $?"
  grep -v '^#' "$w/out.csv" | head -n 2 | cut -d, -f70-73 ;;
no_channels) # '#@ channels' and '#@ mux' without a channel
  # shellcheck disable=SC2086
  sed -e 's/^#@ channels .*/#@ channels/' -e 's/^#@ mux .*/#@ mux/' tests/data/codes-edge.csv | calib $tiny ;;
long_curve) # a curve file of 100,000 rows, as a loop: 0, up to 320 deg/s, down to -320, back
  cp calib/*.csv calib/post-trial.ini "$w/"
  awk 'BEGIN { print "step,table_rate_deg_s,gyro_output_mV"
    n = 100000
    q = n / 4
    for (i = 0; i < n; i++) {
      x = i < q ? i / q : i < 3 * q ? 1 - (i - q) / q : -1 + (i - 3 * q) / q
      h = (i >= q && i < 3 * q) ? 5 : -5
      printf "%d,%.6f,%.6f\n", i + 1, 320 * x, -1920 * x + h * (1 - (x < 0 ? -x : x))
    } }' > "$w/gyro-024-1980-01-29.csv"
  decode -q drops/demo/demo.lst | calib -q --set "$w/post-trial.ini" | grep -c '^[0-9]' ;;
*) echo "calib_checks.sh: no case $1"; exit 2 ;;
esac
