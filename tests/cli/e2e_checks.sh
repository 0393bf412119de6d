#!/bin/sh
# End-to-end cases on synthetic drops with known truth (synth): run by run.sh.
#   e2e_checks.sh CASE
set -u
syn="synth -c drops/demo/synth.ini -d drops/demo/demo.ini"
w=$IMD_WORK
rows() { grep -v '^#' | tail -n +2; }
# the truth's codes, column by column: true (before the fault) or listed (after)
truth_codes() { # FILE true|listed
  rows < "$1" | awk -F, -v which="$2" 'BEGIN { OFS = "," }
    { o = ""; for (c = 0; c < 8; c++) o = o (c ? "," : "") $(18 + 2 * c + (which == "listed")); print $1 "," o }'
}
decoded_codes() { rows | cut -d, -f1-9; }
case $1 in
reproducible) # the same files and seed: the same bytes
  $syn -t "$w/t" > "$w/a" 2>/dev/null && mv "$w/t" "$w/t1"
  $syn -t "$w/t" > "$w/b" 2>/dev/null
  cmp -s "$w/a" "$w/b" && cmp -s "$w/t" "$w/t1" && echo same ;;
faults_fixed) # decode's filter gives back the codes before the fault, every one
  $syn -t "$w/truth" > "$w/lst" 2>/dev/null
  decode -q "$w/lst" | decoded_codes > "$w/got"
  truth_codes "$w/truth" true > "$w/want"
  decode -q --no-fault-filter "$w/lst" | decoded_codes > "$w/raw"
  truth_codes "$w/truth" listed > "$w/listed"
  cmp -s "$w/got" "$w/want" && cmp -s "$w/raw" "$w/listed" && ! cmp -s "$w/raw" "$w/want" && echo fixed ;;
double_damage) # one line damaged in both dumps: its readings missing, every other one true
  $syn -t "$w/truth" --damage 1:0x0500:nonhex,2:0x0500:cut > "$w/lst" 2>/dev/null
  decode -q "$w/lst" > "$w/dec"; status=$?
  decoded_codes < "$w/dec" > "$w/got"
  truth_codes "$w/truth" true > "$w/want"
  paste -d, "$w/got" "$w/want" | awk -F, -v status=$status '
    { for (c = 2; c <= 9; c++) { if ($c == "") missing++; else if ($c != $(c + 9)) wrong++ } }
    END { if (status == 1 && missing == 11 && !wrong) print "ok: " missing " missing, none wrong" }' ;;
kinematics) # the whole reduction against the truth (calib's options in E2E_CALIB):
  # [SYNTH_INI DROP_INI LAYOUT MAX_ANGLE_DEG MAX_UV_M_S MAX_POSITION_M]
  sy=${2:-drops/demo/synth.ini} dr=${3:-drops/demo/demo.ini} la=${4:-calib/f8-layout.ini}
  ba=${5:-1.5} bv=${6:-0.5} bx=${7:-5}
  synth -c "$sy" -d "$dr" -l "$la" -t "$w/truth" > "$w/lst" 2>/dev/null || { echo "synth failed"; exit 1; }
  # shellcheck disable=SC2086 # E2E_CALIB: calib's options, word by word
  decode -q -l "$la" "$w/lst" | calib -q ${E2E_CALIB:-} | fftspec -q -m filter --lowpass dp_mmH2O=2.5 |
    kin -q --drop "$dr" | rows > "$w/kin"
  rows < "$w/truth" > "$w/true"
  # kin's rows are every 0.1 s: the truth's rows at those times
  awk -F, 'NR == FNR { want[sprintf("%.3f", $1)] = 1; next } (sprintf("%.3f", $1) in want)' "$w/kin" "$w/true" |
    paste -d, "$w/kin" - | awk -F, -v ba="$ba" -v bv="$bv" -v bx="$bx" '
    function abs(x) { return x < 0 ? -x : x }
    { n = 31  # kin writes 31 columns: the truth starts at field 32
      for (k = 2; k <= 4; k++) if (abs($k - $(n + k)) > ea) ea = abs($k - $(n + k))
      if ($1 >= 1.5) for (k = 8; k <= 9; k++) if (abs($k - $(n + k)) > ev) ev = abs($k - $(n + k))
      for (k = 11; k <= 13; k++) if (abs($k - $(n + k)) > ex) ex = abs($k - $(n + k)) }
    END { printf "angles %.3f deg, u v %.3f m/s, position %.3f m\n", ea, ev, ex
          if (ea < ba && ev < bv && ex < bx) print "within bounds" }' ;;
rules) # calib's two hysteresis rules downstream: the demo drop with seeds 1 to 8, kin's worst
  # errors with each; the default (turns) must do better than the seed's rule on the mean
  # velocity and position errors, and keep every angle error within MAX_ANGLE_DEG
  # [MAX_ANGLE_DEG]
  ba=${2:-5}
  for rule in previous turns; do
    for seed in 1 2 3 4 5 6 7 8; do
      sed "s/^seed = .*/seed = $seed/" drops/demo/synth.ini > "$w/s.ini"
      got=$(E2E_CALIB="--direction $rule" sh tests/cli/e2e_checks.sh kinematics "$w/s.ini" | head -n 1)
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
