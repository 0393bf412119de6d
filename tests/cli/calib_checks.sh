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
no_loss) # every reading the curves convert comes out converted: kinfit's coverage case 9
  # (still-synth.ini with its seed, swings and biases), where the chain's weights near a
  # double's range once overflowed with a doubtful reading's own value joined, leaving 7 empty
  # cells counted as converted
  sed -e 's/^seed = .*/seed = 9/' -e 's/^phi_amp_deg = .*/phi_amp_deg = 4/' \
      -e 's/^theta_amp_deg = .*/theta_amp_deg = 9/' -e 's/^bias_ax_m_s2 = .*/bias_ax_m_s2 = 0.236/' \
      -e 's/^bias_ay_m_s2 = .*/bias_ay_m_s2 = -0.910/' tests/data/kinfit/still-synth.ini > "$w/s.ini"
  synth -c "$w/s.ini" -d tests/data/e2e/motion-drop.ini > "$w/lst" || exit 1
  decode -q "$w/lst" > "$w/codes" || exit 1
  calib -q "$w/codes" > "$w/cal" || exit 1
  awk -F, '!/^#/ && $1 != "t_s" { r++; for (c = 2; c <= 7; c++) if ($c == "") n++ }
    END { print "empty cells:", n + 0, "rows:", r }' "$w/cal" ;;
*) echo "calib_checks.sh: no case $1"; exit 2 ;;
esac
