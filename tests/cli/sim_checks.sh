#!/bin/sh
# sim and peaks cases: run by run.sh (in the source tree, the tools on PATH).
#   sim_checks.sh edit SED_EXPR [SIM_OPTION]...  sim on the baseline model edited by SED_EXPR
#   sim_checks.sh edit2 SED_EXPR SED_EXPR [SIM_OPTION]...
#   sim_checks.sh CASE
set -u
w=$IMD_WORK
base=drops/models/baseline.ini
rows() { grep -v '^#' | tail -n +2; }
# the model in the scratch folder: its table named from the source tree
edited() { sed -e "s|^table = [^;]*|table = $PWD/calib/canopy/ayres-0.csv |" -e "$1" -e "${2:-}" "$base" > "$w/m.ini"; }
meta() { sed -n "s/^#@ $1 //p" "$2"; } # KEY FILE
case $1 in
edit)
  edited "$2"; shift 2
  exec sim -m "$w/m.ini" "$@" ;;
plot) # the pictures drawn, and a model's name (text from input) never run by gnuplot
  edited "s|^name = .*|name = x\";system(\"touch $w/ran\");set title \"'y|"
  sim -q -m "$w/m.ini" --until 2 --plot "$w/p'q" > /dev/null || exit 1
  n=$(ls "$w"/p\'q.*.svg | wc -l)
  [ -e "$w/ran" ] || echo "$n pictures, nothing run" ;;
edit2) # two edits
  edited "$2" "$3"; shift 3
  exec sim -m "$w/m.ini" "$@" ;;
baseline) # the seed's baseline through the tools: 0.184 Hz within 2 %, the last peak 18.5-21 deg
  sim -q -m $base > "$w/sim"; s1=$?
  peaks -q -c theta_deg "$w/sim" > "$w/pk"; s2=$?
  n=$(rows < "$w/sim" | wc -l)
  f=$(meta peaks.theta_deg.mean_frequency_Hz "$w/pk")
  a=$(meta peaks.theta_deg.last_amplitude "$w/pk")
  z=$(meta peaks.theta_deg.mean_damping_ratio "$w/pk")
  [ $s1 = 0 ] && [ $s2 = 0 ] && [ "$n" = 401 ] || { echo "sim $s1, peaks $s2, $n rows"; exit 1; }
  awk -v f="$f" -v a="$a" -v z="$z" 'BEGIN {
    if (f / 0.184 > 0.98 && f / 0.184 < 1.02 && a >= 18.5 && a <= 21 && z >= 0.004 && z <= 0.010)
      print "baseline: " f " Hz, last peak " a " deg, damping " z
    else print "off: " f " Hz, " a " deg, " z }' ;;
ic) # kin's --ic file is what sim starts from: its state comes back as the first row
  cat > "$w/ic.ini" <<IC
; imudrop initial conditions for the simulator (docs/kin.md), from kin 0.1.0
[initial_conditions]
t_s = 8
point_z_m = -1
phi_deg = 2
theta_deg = 12
psi_deg = -30
u_m_s = 0.5
v_m_s = -0.25
w_m_s = 5.5
p_rad_s = 0.01
q_rad_s = -0.05
r_rad_s = 0.02
X_m = 1.5
Y_m = -2
Z_m = 40
IC
  sim -q -m $base --ic "$w/ic.ini" --until 9 > "$w/sim" || exit 1
  rows < "$w/sim" | head -n 1 | awk -F, '{ printf "%s %.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g\n",
    $1, $2, $3, $4, $14, $15, $16, $11, $13 }'
  rows < "$w/sim" | tail -n 1 | cut -d, -f1 ;;
geometry) # a drop's model and its reduction configuration put the cp and the nose at one place
  d=$2
  key() { sed -n "/^\[$2\]/,/^\[/s/^$3 *= *\([^ ;]*\).*/\1/p" "$1"; } # FILE SECTION KEY
  imu=$(key drops/models/drop$d.ini points imu_z_m) cp=$(key drops/models/drop$d.ini canopy cp_z_m)
  nose=$(key drops/models/drop$d.ini store nose_z_m)
  kcp=$(key drops/drop$d.ini points cp_z_m) knose=$(key drops/drop$d.ini points nose_z_m)
  [ -n "$imu" ] && [ -n "$kcp" ] && [ -n "$knose" ] || { echo "keys not found"; exit 1; }
  awk -v imu="$imu" -v cp="$cp" -v nose="$nose" -v kcp="$kcp" -v knose="$knose" 'BEGIN {
    d1 = cp - imu - kcp; d2 = nose - imu - knose
    if (d1 < 0) d1 = -d1; if (d2 < 0) d2 = -d2
    if (d1 <= 0.01 && d2 <= 0.01) print "same points"; else print "cp off by " d1 ", nose by " d2 }' ;;
*) echo "sim_checks.sh: no case $1"; exit 2 ;;
esac
