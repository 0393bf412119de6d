#!/bin/sh
# End-to-end cases on synthetic drops with known truth (synth): run by run.sh.
#   e2e_checks.sh CASE
set -u
syn="synth -c drops/demo/synth.ini -d drops/demo/demo.ini"
w=$IMD_WORK
. tests/cli/stages.sh # rows, nrows, stage, same_rows
# the truth's codes, column by column: true (before the fault) or listed (after)
truth_codes() { # FILE true|listed
  rows < "$1" | awk -F, -v which="$2" 'BEGIN { OFS = "," }
    { o = ""; for (c = 0; c < 8; c++) o = o (c ? "," : "") $(18 + 2 * c + (which == "listed")); print $1 "," o }'
}
decoded_codes() { rows | cut -d, -f1-9; }
case $1 in
reproducible) # the same files and seed: the same bytes
  stage 0 "$w/a" $syn -t "$w/t" && mv "$w/t" "$w/t1" # the same name: it is in the history
  stage 0 "$w/b" $syn -t "$w/t"
  [ -s "$w/a" ] && [ "$(nrows "$w/t1")" -gt 0 ] || { echo "synth wrote nothing"; exit 1; }
  cmp -s "$w/a" "$w/b" && cmp -s "$w/t" "$w/t1" && echo same ;;
faults_fixed) # decode's filter gives back the codes before the fault, every one
  stage 0 "$w/lst" $syn -t "$w/truth"
  stage 0 "$w/dec" decode -q "$w/lst"
  stage 0 "$w/dec-raw" decode -q --no-fault-filter "$w/lst"
  same_rows decode "$w/dec" "$(nrows "$w/truth")"
  same_rows "decode --no-fault-filter" "$w/dec-raw" "$(nrows "$w/truth")"
  decoded_codes < "$w/dec" > "$w/got"
  truth_codes "$w/truth" true > "$w/want"
  decoded_codes < "$w/dec-raw" > "$w/raw"
  truth_codes "$w/truth" listed > "$w/listed"
  cmp -s "$w/got" "$w/want" && cmp -s "$w/raw" "$w/listed" && ! cmp -s "$w/raw" "$w/want" && echo fixed ;;
double_damage) # one line damaged in both dumps: its readings missing, every other one true
  stage 0 "$w/lst" $syn -t "$w/truth" --damage 1:0x0500:nonhex,2:0x0500:cut
  stage 1 "$w/dec" decode -q "$w/lst"
  same_rows decode "$w/dec" "$(nrows "$w/truth")"
  decoded_codes < "$w/dec" > "$w/got"
  truth_codes "$w/truth" true > "$w/want"
  paste -d, "$w/got" "$w/want" | awk -F, '
    { for (c = 2; c <= 9; c++) { if ($c == "") missing++; else if ($c != $(c + 9)) wrong++ } }
    END { if (missing == 11 && !wrong) print "ok: " missing " missing, none wrong" }' ;;
kinematics) # the whole reduction against the truth (calib's options in E2E_CALIB):
  # [SYNTH_INI DROP_INI LAYOUT MAX_ANGLE_DEG MAX_UV_M_S MAX_POSITION_M]
  sy=${2:-drops/demo/synth.ini} dr=${3:-drops/demo/demo.ini} la=${4:-calib/f8-layout.ini}
  ba=${5:-1.5} bv=${6:-0.5} bx=${7:-5}
  stage 0 "$w/lst" synth -c "$sy" -d "$dr" -l "$la" -t "$w/truth"
  frames=$(nrows "$w/truth")
  stage 0 "$w/dec" decode -q -l "$la" "$w/lst"
  same_rows decode "$w/dec" "$frames"
  # shellcheck disable=SC2086 # E2E_CALIB: calib's options, word by word
  stage 0 "$w/cal" calib -q ${E2E_CALIB:-} "$w/dec"
  same_rows calib "$w/cal" "$frames"
  stage 0 "$w/fil" fftspec -q -m filter --lowpass dp_mmH2O=2.5 "$w/cal"
  same_rows fftspec "$w/fil" "$frames"
  stage 0 "$w/out" kin -q --drop "$dr" "$w/fil"
  # kin's rows: every 0.1 s from the first sample to 0.2 s before the last, the last at or
  # before the drop's touchdown when it gives one (docs/kin.md)
  rate=$(sed -n 's/^#@ rate_hz //p' "$w/dec" | tail -n 1)
  td=$(sed -n 's/^touchdown_s *= *\([0-9.]*\).*/\1/p' "$dr")
  want=$(awk -v n="$frames" -v r="$rate" -v td="${td:-0}" 'BEGIN {
    last = (n - 1) / r; if (td > 0 && td < last) last = int(td * r + 1e-9) / r
    printf "%d", (last - 0.2) / 0.1 + 1 + 1e-9 }')
  same_rows kin "$w/out" "$want"
  rows < "$w/out" > "$w/kin"
  rows < "$w/truth" > "$w/true"
  # kin's rows are every 0.1 s: the truth's rows at those times, one for each
  awk -F, 'NR == FNR { want[sprintf("%.3f", $1)] = 1; next } (sprintf("%.3f", $1) in want)' "$w/kin" "$w/true" > "$w/paired"
  [ "$(wc -l < "$w/paired")" -eq "$want" ] || { echo "the truth has $(wc -l < "$w/paired") of kin's $want times"; exit 1; }
  paste -d, "$w/kin" "$w/paired" | awk -F, -v ba="$ba" -v bv="$bv" -v bx="$bx" '
    function abs(x) { return x < 0 ? -x : x }
    { n = 31  # kin writes 31 columns: the truth starts at field 32
      if ($1 != $(n + 1)) bad++
      for (k = 2; k <= 4; k++) if (abs($k - $(n + k)) > ea) ea = abs($k - $(n + k))
      if ($1 >= 1.5) for (k = 8; k <= 9; k++) if (abs($k - $(n + k)) > ev) ev = abs($k - $(n + k))
      for (k = 11; k <= 13; k++) if (abs($k - $(n + k)) > ex) ex = abs($k - $(n + k)) }
    END { printf "angles %.3f deg, u v %.3f m/s, position %.3f m (%d rows)\n", ea, ev, ex, NR
          if (bad) print bad " rows paired with the truth at another time"
          else if (ea < ba && ev < bv && ex < bx) print "within bounds" }' ;;
rules) # calib's two hysteresis rules downstream: the prescribed motion that was the demo drop
  # (tests/data/e2e/motion-synth.ini) with seeds 1 to 8, kin's worst
  # errors with each; the default (turns) must do better than the seed's rule on the mean
  # velocity and position errors, and keep every angle error within MAX_ANGLE_DEG
  # [MAX_ANGLE_DEG]
  ba=${2:-5}
  for rule in previous turns; do
    for seed in 1 2 3 4 5 6 7 8; do
      sed "s/^seed = .*/seed = $seed/" tests/data/e2e/motion-synth.ini > "$w/s.ini"
      got=$(E2E_CALIB="--direction $rule" sh tests/cli/e2e_checks.sh kinematics "$w/s.ini" \
            tests/data/e2e/motion-drop.ini | head -n 1)
      case $got in angles*) ;; *) echo "seed $seed, $rule: $got"; exit 1 ;; esac
      echo "$rule $seed $got"
    done
  done | awk -v ba="$ba" '{ e[$1, "a"] += $4; e[$1, "v"] += $8; e[$1, "x"] += $11; n[$1]++
      if ($4 > m[$1]) m[$1] = $4; print }
    END { for (r in n) printf "%s: mean angles %.3f deg, u v %.3f m/s, position %.3f m; worst angles %.3f deg\n",
            r, e[r, "a"] / n[r], e[r, "v"] / n[r], e[r, "x"] / n[r], m[r]
          if (n["turns"] == 8 && n["previous"] == 8 && e["turns", "v"] < e["previous", "v"] &&
              e["turns", "x"] < e["previous", "x"] && m["turns"] < ba) print "turns better downstream" }' ;;
*) echo "e2e_checks.sh: no case $1"; exit 2 ;;
esac
