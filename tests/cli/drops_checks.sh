#!/bin/sh
# Checks of drops/ against itself (drops/README.md): run by run.sh.
#   drops_checks.sh geometry   Fig. 3.7's ratios against Table 4.3's D_p and the stores' size,
#                              and the plot headers' separations against Fig. 3.7's
#   drops_checks.sh points     each reduction configuration's cp and nose from its
#                              configuration's geometry (O at mid-store, h_c = 0.271 D_p)
set -u
conf=drops/configurations.csv
# the configurations' rows, with their columns by name
table() { grep -v '^#' "$conf"; }
case $1 in
geometry)
  table | awk -F, '
    function abs(x) { return x < 0 ? -x : x }
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { n++
      ds = $c["store_diameter_m"]; Dp = $c["projected_diameter_m"]
      if (abs(ds / Dp - $c["ds_over_Dp_fig37_ratio"]) > 0.0011) { print $1 ": d_s/D_p " ds / Dp " against " $c["ds_over_Dp_fig37_ratio"]; bad++ }
      l = $c["lL_over_ds_fig37_ratio"] * ds
      if (abs(l - $c["base_separation_fig37_m"]) > 0.005) { print $1 ": l_L " l " against " $c["base_separation_fig37_m"]; bad++ }
      h = $c["base_separation_header_m"]
      if (abs(h - l) > 0.05 * l) { print $1 ": header l_L " h " m more than 5 % from Fig. 3.7'"'"'s " l; bad++ } }
    END { printf "%d configurations, %d disagreements\n", n, bad }' ;;
points)
  for d in 02 10 25 29; do
    c=$(grep -v '^#' drops/catalog.csv | awk -F, -v d=$((1$d - 100)) '$1 == d { print $4 }')
    zcp=$(sed -n 's/^cp_z_m *= *\([-0-9.]*\).*/\1/p' drops/drop$d.ini)
    zn=$(sed -n 's/^nose_z_m *= *\([-0-9.]*\).*/\1/p' drops/drop$d.ini)
    table | awk -F, -v name="$c" -v zcp="$zcp" -v zn="$zn" -v drop="$d" '
      function abs(x) { return x < 0 ? -x : x }
      NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
      $1 == name { found = 1
        half = $c["store_length_m"] / 2
        want = -(half + $c["base_separation_header_m"] + 0.25 * 1.76 / 6.50 * $c["projected_diameter_m"])
        ok = abs(zcp - want) <= 0.005 && abs(zn - half) <= 0.005
        printf "drop %s %s: cp %s (want %.3f), nose %s (want %.3f): %s\n", drop, name, zcp, want, zn, half, ok ? "ok" : "WRONG" }
      END { if (!found) print "drop " drop ": no configuration " name }'
  done ;;
*) echo "drops_checks.sh: no case $1"; exit 2 ;;
esac
