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
# fail NAME...: the case ends here (not only the $(...) that found the fault)
fail() { echo "$*"; exit 1; }
# the value of column NAME in the row of FILE at time T (to a microsecond), or nothing: callers
# check with need
at() { # FILE NAME T
  grep -v '^#' "$1" | awk -F, -v name="$2" -v t="$3" '
    NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) c = i; next }
    c && ($1 - t < 1e-6 && t - $1 < 1e-6) && $c != "" { print $c; exit }'
}
# need VAR FILE NAME T: VAR set to at's value; a missing column, row or cell ends the case
need() {
  v=$(at "$2" "$3" "$4")
  [ -n "$v" ] || fail "$2: no $3 at t = $4 s"
  eval "$1=\$v"
}
meta() { sed -n "s/^#@ $2 //p" "$1" | tail -n 1; } # FILE KEY
# need_meta VAR FILE KEY: a metadata value that must be there
need_meta() {
  v=$(meta "$2" "$3")
  [ -n "$v" ] || fail "$2: no #@ $3"
  eval "$1=\$v"
}
t_ic=8 t_end=40.5
z_ref=$(sed -n 's/^reference_z_m *= *\([-+0-9.eE]*\).*/\1/p' "$drop")
[ -n "$z_ref" ] || fail "$drop: no [points] reference_z_m"
# the flight and its truth: 408 frames at 10 Hz
stage 0 "$w/lst" synth -c drops/demo/synth.ini -d "$drop" -t "$w/truth"
frames=$(nrows "$w/truth")
[ "$frames" = 408 ] || fail "synth's truth: $frames rows, want 408"
sim_rows=$(awk -v a="$t_ic" -v b="$t_end" 'BEGIN { printf "%d", (b - a) / 0.1 + 1 + 1e-9 }')
# The truth's state at t_ic as sim's initial conditions: P is the drop configuration's reference
# point, its velocity u_O + w x (0, 0, z_ref). Every value must be found.
truth_ic() { # OUTPUT
  tr=$w/truth
  for c in phi_deg theta_deg psi_deg u_O_m_s v_O_m_s w_O_m_s p_rad_s q_rad_s r_rad_s X_P_m Y_P_m Z_P_m; do
    need "t_$c" "$tr" "$c" "$t_ic"
  done
  # shellcheck disable=SC2154 # t_* are set by need
  awk -v z="$z_ref" -v phi="$t_phi_deg" -v th="$t_theta_deg" -v psi="$t_psi_deg" \
      -v uO="$t_u_O_m_s" -v vO="$t_v_O_m_s" -v wO="$t_w_O_m_s" -v p="$t_p_rad_s" -v q="$t_q_rad_s" \
      -v r="$t_r_rad_s" -v X="$t_X_P_m" -v Y="$t_Y_P_m" -v Z="$t_Z_P_m" -v t="$t_ic" 'BEGIN {
    print "[initial_conditions]"
    printf "t_s = %s\npoint_z_m = %s\nphi_deg = %.17g\ntheta_deg = %.17g\npsi_deg = %.17g\n", t, z, phi, th, psi
    printf "u_m_s = %.17g\nv_m_s = %.17g\nw_m_s = %.17g\n", uO + q * z, vO - p * z, wO
    printf "p_rad_s = %.17g\nq_rad_s = %.17g\nr_rad_s = %.17g\n", p, q, r
    printf "X_m = %.17g\nY_m = %.17g\nZ_m = %.17g\n", X, Y, Z }' > "$1"
}
case $1 in
truth_start) # the model, synth's flight and sim agree: sim started from the truth flies it again
  truth_ic "$w/ic.ini"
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
  [ -s "$w/ic.ini" ] || fail "kin wrote no initial conditions"
  stage 0 "$w/sim" sim -q -m "$model" --ic "$w/ic.ini"
  same_rows sim "$w/sim" "$sim_rows"
  stage 0 "$w/cmp" compare -q "$w/kin" "$w/sim"
  same_rows compare "$w/cmp" "$sim_rows"
  # The reduction's errors, against the truth: the state at t_ic that sim starts from, and kin's
  # own angle and distance errors over the window, which the measured side of compare carries.
  truth_ic "$w/true-ic.ini"
  ic_err=$(awk -F' = ' '/^[[;]/ || !/ = / { next } NR == FNR { v[$1] = $2; next }
    $1 != "t_s" && $1 != "point_z_m" { if (!($1 in v)) { print "missing=" $1; exit }
      d = $2 - v[$1]; printf "%s=%.6g ", $1, d < 0 ? -d : d; n++ }
    END { if (n != 12) print "missing=" 12 - n " of the 12 values" }' "$w/true-ic.ini" "$w/ic.ini")
  case $ic_err in *missing=*) fail "the initial conditions: $ic_err" ;; esac
  rows < "$w/kin" > "$w/k" && rows < "$w/truth" > "$w/t"
  kin_err=$(awk -F, -v a="$t_ic" 'function abs(x) { return x < 0 ? -x : x }
    NR == FNR { for (k = 2; k <= 13; k++) truth[sprintf("%.3f", $1), k] = $k; next }
    $1 + 0 >= a - 1e-9 { key = sprintf("%.3f", $1); n++
      if (!((key, 13) in truth)) { missing++; next }
      for (k = 2; k <= 3; k++) if (abs($k - truth[key, k]) > ea) ea = abs($k - truth[key, k])
      dz = $13 - truth[key, 13]; if (!started) { dz0 = dz; started = 1 }; last = dz }
    END { if (missing || n == 0) printf "missing=%d of %d rows", missing, n
          else printf "angles=%.6g window_Z=%.6g", ea, abs(last - dz0) }' "$w/t" "$w/k")
  case $kin_err in *missing=*) fail "kin's rows against the truth: $kin_err" ;; esac
  echo "state errors at $t_ic s: $ic_err"
  echo "kin's errors over the window: $kin_err"
  need_meta fallen "$w/cmp" compare.window_fallen_m
  need_meta descent "$w/cmp" compare.descent_m_s
  need_meta mass "$w/sim" sim.mass_kg
  need_meta a33 "$w/sim" sim.A33_kg
  for q in phi theta attitude; do
    need_meta "${q}_m" "$w/cmp" "compare.${q}_deg.measured"
    need_meta "${q}_s" "$w/cmp" "compare.${q}_deg.simulated"
  done
  g=$(sed -n 's/^g_m_s2 *= *\([-+0-9.eE]*\).*/\1/p' "$model")
  [ -n "$g" ] || fail "$model: no [environment] g_m_s2"
  # The reduction's errors have ceilings of their own (the figures docs/compare.md gives, with
  # room): a reduction that goes wrong must not widen the bounds below until they hold.
  # The bounds (docs/compare.md, "The loop"), first order in the state's errors at t_ic:
  # - the distance over the window: kin's own error plus P's speed error at the start, each
  #   component relaxed with the descent's time constant tau = (m + A33) / m * W / (2 g)
  #   (quadratic drag; the model's own sensitivities are 0.62 s axial, 0.22 and 0.18 s lateral);
  # - each angle's mean peak amplitude: kin's angle error plus the start's (its angle, its rate
  #   over the mode's circular frequency, and the angle of attack its velocity error makes at
  #   the cp, |d(u, v)_P| / W), plus, for phi and theta, the other's amplitude times the turn of
  #   the swing's plane against the body, d(psi) + d(r) T / 2 over the window of T s;
  # - the frequencies within 2 % (issue 11).
  # Every figure is checked for being a finite number first (mawk takes NaN <= 2 as true).
  # shellcheck disable=SC2154 # set by need_meta
  awk -v ic="$ic_err" -v ke="$kin_err" -v fallen="$fallen" -v descent="$descent" -v mass="$mass" \
      -v a33="$a33" -v g="$g" -v phm="$phi_m" -v phs="$phi_s" -v thm="$theta_m" -v ths="$theta_s" \
      -v atm="$attitude_m" -v ats="$attitude_s" \
      -v T="$(awk -v a="$t_ic" -v b="$t_end" 'BEGIN { print b - a }')" '
    function abs(x) { return x < 0 ? -x : x }
    function finite(x) { return x == x && x < 1e300 && x > -1e300 }
    function kv(s, k,   n, i, f) { n = split(s, f, " ")
      for (i = 1; i <= n; i++) if (index(f[i], k "=") == 1) return substr(f[i], length(k) + 2) + 0
      printf "no %s in \"%s\"\n", k, s; bad++; return 0 }
    function check(what, got, bound) { printf "%-24s %10.4g  bound %10.4g\n", what, got, bound
      if (!finite(got) || !finite(bound) || !(bound > 0) || !(got <= bound)) bad++ }
    BEGIN { deg = 45 / atan2(1, 1)
      check("start: angles, deg", ic_max("phi_deg theta_deg psi_deg"), 0.3)
      check("start: rates, rad/s", ic_max("p_rad_s q_rad_s r_rad_s"), 0.02)
      check("start: speeds at P, m/s", ic_max("u_m_s v_m_s w_m_s"), 0.1)
      check("kin: angles, deg", kv(ke, "angles"), 0.3)
      check("kin: window fallen, m", kv(ke, "window_Z"), 1.5)
      W = kv(descent, "measured"); fm = kv(phm, "frequency_Hz")
      if (!(W > 0) || !(g > 0) || !(mass > 0) || !(fm > 0)) { print "no descent, g, mass or frequency"; bad++; W = g = mass = fm = 1 }
      tau = (mass + a33) / mass * W / (2 * g)
      dV = kv(ic, "u_m_s") + kv(ic, "v_m_s") + kv(ic, "w_m_s")
      check("window fallen, m", abs(kv(fallen, "measured") - kv(fallen, "simulated")), kv(ke, "window_Z") + dV * tau)
      turn = kv(ic, "psi_deg") / deg + kv(ic, "r_rad_s") * T / 2
      Om = 2 * atan2(0, -1) * fm
      alpha = sqrt(kv(ic, "u_m_s") ^ 2 + kv(ic, "v_m_s") ^ 2) / W * deg
      check("phi amplitude, deg", abs(kv(phm, "amplitude") - kv(phs, "amplitude")), kv(ke, "angles") + kv(ic, "phi_deg") + kv(ic, "p_rad_s") / Om * deg + alpha + kv(thm, "amplitude") * turn)
      check("theta amplitude, deg", abs(kv(thm, "amplitude") - kv(ths, "amplitude")), kv(ke, "angles") + kv(ic, "theta_deg") + kv(ic, "q_rad_s") / Om * deg + alpha + kv(phm, "amplitude") * turn)
      both = kv(ic, "phi_deg") > kv(ic, "theta_deg") ? kv(ic, "phi_deg") : kv(ic, "theta_deg")
      rate = kv(ic, "p_rad_s") > kv(ic, "q_rad_s") ? kv(ic, "p_rad_s") : kv(ic, "q_rad_s")
      check("attitude amplitude, deg", abs(kv(atm, "amplitude") - kv(ats, "amplitude")), kv(ke, "angles") + both + rate / Om * deg + alpha)
      check("phi frequency, %", 100 * abs(kv(phs, "frequency_Hz") / fm - 1), 2)
      check("theta frequency, %", 100 * abs(kv(ths, "frequency_Hz") / kv(thm, "frequency_Hz") - 1), 2)
      check("attitude frequency, %", 100 * abs(kv(ats, "frequency_Hz") / kv(atm, "frequency_Hz") - 1), 2)
      if (!bad) print "the loop closes within the reduction'\''s errors" }
    function ic_max(names,   n, i, f, m, x) { n = split(names, f, " "); m = -1
      for (i = 1; i <= n; i++) { x = kv(ic, f[i]); if (!(x <= m)) m = x }
      return m }' ;;
wrong_model) # the negative control: drop 2's model with 1.33 times its K11 did not fly the drop
  sed -e 's/^K11 = 0.3 /K11 = 0.4 /' -e "s|^table = ../..|table = $(pwd)|" drops/demo/model.ini > "$w/k11.ini"
  grep -q '^K11 = 0.4 ' "$w/k11.ini" || fail "no K11 to change"
  sh "$0" reduced "$w/k11.ini" > "$w/wrong.out"
  cat "$w/wrong.out"
  grep -q '^attitude frequency' "$w/wrong.out" && ! grep -q 'the loop closes' "$w/wrong.out" &&
    echo "a model that did not fly the drop fails the loop" ;;
*) echo "loop_checks.sh: no case $1"; exit 2 ;;
esac
