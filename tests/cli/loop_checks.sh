#!/bin/sh
# The whole loop on the demo drop, which drop 2's model flew (drops/demo/synth.ini): run by run.sh.
#   loop_checks.sh truth_start [MODEL]   sim from the truth's state at 8 s flies the truth again
#   loop_checks.sh reduced [MODEL]       model -> synth -> decode -> calib -> fftspec -> kin ->
#                                        initial conditions -> sim -> compare, against bounds
#                                        derived from the reduction's own errors (docs/compare.md)
#   loop_checks.sh wrong_model           the same with another model must fail the bounds
# MODEL is the model sim flies (drops/demo/model.ini, the one that flew the drop).
set -u
w=$IMD_WORK
model=${2:-drops/demo/model.ini}
drop=drops/demo/demo.ini
. tests/cli/stages.sh # rows, nrows, stage, same_rows
# the value of column NAME in the row of FILE at time T
at() { # FILE NAME T
  rows < "$1" > "$w/at.rows"
  grep -v '^#' "$1" | head -n 1 | tr ',' '\n' | awk -v name="$2" '$0 == name { print NR; exit }' > "$w/at.col"
  [ -s "$w/at.col" ] || { echo "$1 has no column $2" >&2; exit 1; }
  awk -F, -v c="$(cat "$w/at.col")" -v t="$3" '$1 + 0 == t + 0 { print $c; exit }' "$w/at.rows"
}
meta() { sed -n "s/^#@ $2 //p" "$1" | tail -n 1; } # FILE KEY
field() { echo "$1" | tr ' ' '\n' | sed -n "s/^$2=//p"; } # "k=v k=v" KEY
t_ic=8 t_end=40.5
z_ref=$(sed -n 's/^reference_z_m *= *\([-0-9.]*\).*/\1/p' "$drop")
# the flight and its truth: 408 frames at 10 Hz
stage 0 "$w/lst" synth -c drops/demo/synth.ini -d "$drop" -t "$w/truth"
frames=$(nrows "$w/truth")
[ "$frames" = 408 ] || { echo "synth's truth: $frames rows, want 408"; exit 1; }
sim_rows=$(awk -v a="$t_ic" -v b="$t_end" 'BEGIN { printf "%d", (b - a) / 0.1 + 1 + 1e-9 }')
# The truth's state at t_ic as sim's initial conditions: P is the drop configuration's reference
# point, its velocity u_O + w x (0, 0, z_ref).
truth_ic() {
  tr=$w/truth
  p=$(at "$tr" p_rad_s $t_ic) q=$(at "$tr" q_rad_s $t_ic)
  awk -v z="$z_ref" -v phi="$(at "$tr" phi_deg $t_ic)" -v th="$(at "$tr" theta_deg $t_ic)" \
      -v psi="$(at "$tr" psi_deg $t_ic)" -v uO="$(at "$tr" u_O_m_s $t_ic)" \
      -v vO="$(at "$tr" v_O_m_s $t_ic)" -v wO="$(at "$tr" w_O_m_s $t_ic)" -v p="$p" -v q="$q" \
      -v r="$(at "$tr" r_rad_s $t_ic)" -v X="$(at "$tr" X_P_m $t_ic)" \
      -v Y="$(at "$tr" Y_P_m $t_ic)" -v Z="$(at "$tr" Z_P_m $t_ic)" -v t="$t_ic" 'BEGIN {
    print "[initial_conditions]"
    printf "t_s = %s\npoint_z_m = %s\nphi_deg = %.17g\ntheta_deg = %.17g\npsi_deg = %.17g\n", t, z, phi, th, psi
    printf "u_m_s = %.17g\nv_m_s = %.17g\nw_m_s = %.17g\n", uO + q * z, vO - p * z, wO
    printf "p_rad_s = %.17g\nq_rad_s = %.17g\nr_rad_s = %.17g\n", p, q, r
    printf "X_m = %.17g\nY_m = %.17g\nZ_m = %.17g\n", X, Y, Z }'
}
case $1 in
truth_start) # the model, synth's flight and sim agree: sim started from the truth flies it again
  truth_ic > "$w/ic.ini"
  stage 0 "$w/sim" sim -q -m "$model" --ic "$w/ic.ini"
  same_rows sim "$w/sim" "$sim_rows"
  rows < "$w/sim" > "$w/s" && rows < "$w/truth" > "$w/t"
  awk -F, 'function abs(x) { return x < 0 ? -x : x }
    NR == FNR { for (k = 2; k <= 13; k++) truth[sprintf("%.3f", $1), k] = $k; next }
    { key = sprintf("%.3f", $1); n++
      if (!((key, 2) in truth)) { missing++; next }
      for (k = 2; k <= 4; k++) { d = abs($k - truth[key, k]); d = d > 180 ? 360 - d : d; if (d > ea) ea = d }
      for (k = 11; k <= 13; k++) if (abs($k - truth[key, k]) > ex) ex = abs($k - truth[key, k]) }
    END { printf "sim from the truth at 8 s: angles within %.2g deg, P within %.2g m (%d rows)\n", ea, ex, n
          if (!missing && ea < 1e-3 && ex < 1e-3) print "the model flies the truth again" }' "$w/t" "$w/s" ;;
reduced) # the whole loop, as the README's first command runs it
  stage 0 "$w/dec" decode -q "$w/lst"
  same_rows decode "$w/dec" "$frames"
  stage 0 "$w/cal" calib -q "$w/dec"
  same_rows calib "$w/cal" "$frames"
  stage 0 "$w/fil" fftspec -q -m filter --lowpass dp_mmH2O=2.5 "$w/cal"
  same_rows fftspec "$w/fil" "$frames"
  stage 0 "$w/kin" kin -q --drop "$drop" --ic "$w/ic.ini" "$w/fil"
  same_rows kin "$w/kin" 406
  [ -s "$w/ic.ini" ] || { echo "kin wrote no initial conditions"; exit 1; }
  stage 0 "$w/sim" sim -q -m "$model" --ic "$w/ic.ini"
  same_rows sim "$w/sim" "$sim_rows"
  stage 0 "$w/cmp" compare -q "$w/kin" "$w/sim"
  same_rows compare "$w/cmp" "$sim_rows"
  # The reduction's errors, against the truth: the state at t_ic that sim starts from, and kin's
  # own angle and distance errors over the window, which the measured side of compare carries.
  truth_ic > "$w/true-ic.ini"
  ic_err=$(awk -F' = ' '/^\[/ { next } NR == FNR { v[$1] = $2; next } ($1 in v) && $1 != "t_s" && $1 != "point_z_m" {
      d = $2 - v[$1]; printf "%s=%.6g ", $1, d < 0 ? -d : d }' "$w/true-ic.ini" "$w/ic.ini")
  rows < "$w/kin" > "$w/k" && rows < "$w/truth" > "$w/t"
  kin_err=$(awk -F, -v a="$t_ic" 'function abs(x) { return x < 0 ? -x : x }
    NR == FNR { for (k = 2; k <= 13; k++) truth[sprintf("%.3f", $1), k] = $k; next }
    $1 + 0 >= a - 1e-9 { key = sprintf("%.3f", $1)
      for (k = 2; k <= 3; k++) if (abs($k - truth[key, k]) > ea) ea = abs($k - truth[key, k])
      dz = $13 - truth[key, 13]; if (!started) { dz0 = dz; started = 1 }; last = dz }
    END { printf "angles=%.6g window_Z=%.6g", ea, abs(last - dz0) }' "$w/t" "$w/k")
  echo "state errors at $t_ic s: $ic_err"
  echo "kin's errors over the window: $kin_err"
  # The bounds (docs/compare.md, "The loop"), first order in the state's errors at t_ic:
  # - the distance over the window: kin's own error plus P's speed error at the start, each
  #   component relaxed with the descent's time constant tau = (m + A33) / m * W / (2 g)
  #   (quadratic drag; the model's own sensitivities are 0.62 s axial, 0.22 and 0.18 s lateral);
  # - each angle's mean peak amplitude: kin's angle error plus the start's (its angle, its rate
  #   over the mode's circular frequency, and the angle of attack its velocity error makes at
  #   the cp, |d(u, v)_P| / W), plus, for phi and theta, the other's amplitude times the turn of
  #   the swing's plane against the body, d(psi) + d(r) T / 2 over the window of T s;
  # - the frequencies within 2 % (issue 11).
  awk -v ic="$ic_err" -v ke="$kin_err" -v fallen="$(meta "$w/cmp" compare.window_fallen_m)" \
      -v descent="$(meta "$w/cmp" compare.descent_m_s)" -v mass="$(meta "$w/sim" sim.mass_kg)" \
      -v a33="$(meta "$w/sim" sim.A33_kg)" -v g="$(sed -n 's/^g_m_s2 *= *\([0-9.]*\).*/\1/p' "$model")" \
      -v phm="$(meta "$w/cmp" compare.phi_deg.measured)" -v phs="$(meta "$w/cmp" compare.phi_deg.simulated)" \
      -v thm="$(meta "$w/cmp" compare.theta_deg.measured)" -v ths="$(meta "$w/cmp" compare.theta_deg.simulated)" \
      -v atm="$(meta "$w/cmp" compare.attitude_deg.measured)" -v ats="$(meta "$w/cmp" compare.attitude_deg.simulated)" \
      -v T="$(awk -v a="$t_ic" -v b="$t_end" 'BEGIN { print b - a }')" '
    function abs(x) { return x < 0 ? -x : x }
    function kv(s, k,   n, i, f) { n = split(s, f, " "); for (i = 1; i <= n; i++) if (index(f[i], k "=") == 1) return substr(f[i], length(k) + 2) + 0; return "none" }
    function check(what, got, bound) { printf "%-22s %10.4g  bound %10.4g\n", what, got, bound
      if (got == "none" || bound == "none" || !(got <= bound)) bad++ }
    BEGIN { deg = 45 / atan2(1, 1)
      W = kv(descent, "measured"); tau = (mass + a33) / mass * W / (2 * g)
      dV = kv(ic, "u_m_s") + kv(ic, "v_m_s") + kv(ic, "w_m_s")
      check("window fallen, m", abs(kv(fallen, "measured") - kv(fallen, "simulated")), kv(ke, "window_Z") + dV * tau)
      turn = kv(ic, "psi_deg") / deg + kv(ic, "r_rad_s") * T / 2
      fm = kv(phm, "frequency_Hz"); Om = 2 * atan2(0, -1) * fm
      alpha = sqrt(kv(ic, "u_m_s") ^ 2 + kv(ic, "v_m_s") ^ 2) / W * deg
      check("phi amplitude, deg", abs(kv(phm, "amplitude") - kv(phs, "amplitude")), kv(ke, "angles") + kv(ic, "phi_deg") + kv(ic, "p_rad_s") / Om * deg + alpha + kv(thm, "amplitude") * turn)
      check("theta amplitude, deg", abs(kv(thm, "amplitude") - kv(ths, "amplitude")), kv(ke, "angles") + kv(ic, "theta_deg") + kv(ic, "q_rad_s") / Om * deg + alpha + kv(phm, "amplitude") * turn)
      both = kv(ic, "phi_deg") > kv(ic, "theta_deg") ? kv(ic, "phi_deg") : kv(ic, "theta_deg")
      rate = kv(ic, "p_rad_s") > kv(ic, "q_rad_s") ? kv(ic, "p_rad_s") : kv(ic, "q_rad_s")
      check("attitude amplitude, deg", abs(kv(atm, "amplitude") - kv(ats, "amplitude")), kv(ke, "angles") + both + rate / Om * deg + alpha)
      check("phi frequency, %", 100 * abs(kv(phs, "frequency_Hz") / fm - 1), 2)
      check("theta frequency, %", 100 * abs(kv(ths, "frequency_Hz") / kv(thm, "frequency_Hz") - 1), 2)
      check("attitude frequency, %", 100 * abs(kv(ats, "frequency_Hz") / kv(atm, "frequency_Hz") - 1), 2)
      if (!bad) print "the loop closes within the reduction'\''s errors" }' ;;
wrong_model) # the negative control: drop 2's model with 1.33 times its K11 did not fly the drop
  sed -e 's/^K11 = 0.3 /K11 = 0.4 /' -e "s|^table = ../..|table = $(pwd)|" drops/demo/model.ini > "$w/k11.ini"
  grep -q '^K11 = 0.4 ' "$w/k11.ini" || { echo "no K11 to change"; exit 1; }
  sh "$0" reduced "$w/k11.ini" > "$w/wrong.out"
  cat "$w/wrong.out"
  grep -q '^attitude frequency' "$w/wrong.out" && ! grep -q 'the loop closes' "$w/wrong.out" &&
    echo "a model that did not fly the drop fails the loop" ;;
*) echo "loop_checks.sh: no case $1"; exit 2 ;;
esac
