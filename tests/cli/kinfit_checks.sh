#!/bin/sh
# kinfit's checks (docs/kinfit.md): run by run.sh, or alone from the source tree
# with the built tools on PATH.
#   kinfit_checks.sh consistent
#   kinfit_checks.sh coverage FIRST LAST [NOISE]
set -u
w=${IMD_WORK:-$(mktemp -d)}
mkdir -p "$w"
rows() { grep -v '^#' | tail -n +2; }
filtered() { fftspec -q -m filter --lowpass dp_mmH2O=2.5; }
case $1 in
consistent) # the fit's stream is kin's kinematics with the fitted [bias]
  decode -q drops/demo/demo.lst | calib -q | filtered > "$w/f.csv" || exit 1
  kinfit -q --mc 0 --drop drops/demo/demo.ini --bias "$w/bias.ini" "$w/f.csv" > "$w/fit.csv" ||
    { echo "kinfit failed"; exit 1; }
  # the drop configuration with the fitted [bias] in place of its own
  awk '/^\[/ { skip = ($0 ~ /^\[bias\]/) } !skip' drops/demo/demo.ini > "$w/drop.ini"
  cat "$w/bias.ini" >> "$w/drop.ini"
  kin -q --drop "$w/drop.ini" "$w/f.csv" > "$w/kin.csv" || { echo "kin failed"; exit 1; }
  # t, u_P, v_P, w_P, V_cp, Z_P
  rows < "$w/kin.csv" | awk -F, '{ print $1 "," $14 "," $15 "," $16 "," $17 "," $13 }' > "$w/a"
  rows < "$w/fit.csv" | awk -F, '{ print $1 "," $3 "," $4 "," $5 "," $8 "," $9 }' > "$w/b"
  n=$(wc -l < "$w/a")
  [ "$n" -gt 400 ] && cmp -s "$w/a" "$w/b" && echo "same: $n rows" ;;
coverage) # synthetic drops with known a_x, a_y biases, noise and hysteresis
  # [NOISE: the synth configuration's noise: 1 as it is, 0 none]
  first=$2 last=$3 noise=${4:-1}
  s=$first n=0 inside=0
  : > "$w/cases"
  while [ "$s" -le "$last" ]; do
    # each case's biases in [-1, 1] m/s^2 and swings from its number
    bx=$(awk -v s="$s" 'BEGIN { printf "%.3f", ((s * 7919) % 2001 - 1000) / 1000 }')
    by=$(awk -v s="$s" 'BEGIN { printf "%.3f", ((s * 104729) % 2001 - 1000) / 1000 }')
    pa=$((4 + s * 31 % 9)) ta=$((3 + s * 17 % 7))
    sed -e "s/^seed = .*/seed = $s/" -e "s/^bias_ax_m_s2 = .*/bias_ax_m_s2 = $bx/" \
        -e "s/^bias_ay_m_s2 = .*/bias_ay_m_s2 = $by/" -e "s/^phi_amp_deg = .*/phi_amp_deg = $pa/" \
        -e "s/^theta_amp_deg = .*/theta_amp_deg = $ta/" tests/data/kinfit/still-synth.ini > "$w/s.ini"
    [ "$noise" = 0 ] && sed -i -e 's/^noise_\(.*\) = .*/noise_\1 = 0/' "$w/s.ini"
    synth -c "$w/s.ini" -d tests/data/e2e/motion-drop.ini > "$w/lst" 2>/dev/null || { echo "seed $s: synth failed"; exit 1; }
    decode -q "$w/lst" > "$w/codes"; st=$?
    [ $st = 0 ] || { echo "seed $s: decode status $st"; exit 1; }
    calib -q "$w/codes" > "$w/cal" || { echo "seed $s: calib failed"; exit 1; }
    filtered < "$w/cal" > "$w/f.csv" || { echo "seed $s: fftspec failed"; exit 1; }
    [ "$(rows < "$w/f.csv" | wc -l)" = 408 ] || { echo "seed $s: not 408 rows"; exit 1; }
    kinfit -q ${KINFIT_OPTS:-} --drop tests/data/e2e/motion-drop.ini "$w/f.csv" > "$w/fit.csv"; st=$?
    [ $st = 0 ] || { echo "seed $s: kinfit status $st"; exit 1; }
    # the true correction undoes the bias
    grep '^#@ kinfit.a[xy]_m_s2 ' "$w/fit.csv" | awk -v s="$s" -v bx="$bx" -v by="$by" '
      { name = substr($2, 8); split($3, v, "="); split($4, e, "="); split($7, f, "=")
        want = name == "ax_m_s2" ? -bx : -by; err = v[2] - want
        printf "seed %d %s: true %.3f fitted %.4f error %+.4f standard error %.4f %s (fit share %.4f)\n",
          s, name, want, v[2], err, e[2], (err * err <= (1.96 * e[2]) ^ 2) ? "inside" : "OUTSIDE", f[2] }' >> "$w/cases"
    s=$((s + 1))
  done
  cat "$w/cases"
  awk -v want=$(( 2 * (last - first + 1) )) '
    { n++; err = $9 + 0; se = $12 + 0; e2 += err * err; z2 += (err / se) ^ 2; hw += 1.96 * se
      if ($13 == "inside") ins++; if (err * err <= (1.96 * $16) ^ 2) fit++
      if (err < 0) err = -err; if (err > worst) worst = err }
    END { if (n != want) { print "coverage: " n " intervals, not " want; exit 1 }
          printf "coverage: %d of %d inside the 95 %% intervals (%.0f %%); errors rms %.4f, worst %.4f m/s^2; rms error/se %.2f; mean half-width %.4f m/s^2\n",
            ins, n, 100 * ins / n, sqrt(e2 / n), worst, sqrt(z2 / n), hw / n
          printf "by the fit share alone: %d of %d inside\n", fit, n
          if (ins >= 0.9 * n) print "ok: at least 90 %" }' "$w/cases" ;;
*) echo "kinfit_checks.sh: no case $1"; exit 2 ;;
esac
