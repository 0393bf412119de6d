#!/bin/sh
# Hostile inputs whose checks need a pipeline (docs/quality.md).  Run by run.sh:
#   hostile_checks.sh CASE
set -u
tiny="-l tests/data/tiny-layout.ini"
case $1 in
long_history) # a 1400-character operand: the history line holds it whole and re-runs the command
  p=tests/data/tiny.lst
  i=0
  while [ $i -lt 700 ]; do p=./$p; i=$((i + 1)); done
  decode -q $tiny "$p" > "$IMD_WORK/a"
  args=$(sed -n '1s/^# decode [^|]*| \(.*\) | frames=.*/\1/p' "$IMD_WORK/a")
  [ "$args" = "--quiet --layout=tests/data/tiny-layout.ini $p" ] || { echo "history: $args"; exit 1; }
  # shellcheck disable=SC2086 # the history's words, as written
  decode $args > "$IMD_WORK/b" && cmp -s "$IMD_WORK/a" "$IMD_WORK/b" && echo "re-runs" ;;
wide) # 100,000 columns: read in n log n (27 s before), one of them analysed
  awk 'BEGIN { n = 100000; printf "t_s"; for (i = 0; i < n; i++) printf ",c%d_m", i; print ""
    for (k = 0; k < 4; k++) { printf "%g", k / 10; for (i = 0; i < n; i++) printf ",%d", (i + k) % 3; print "" } }' |
    fftspec -q -c c99999_m | grep -v '^#' ;;
long_line) # 10 MB without a newline: refused at 4 MiB, not read whole into memory
  head -c 10000000 /dev/zero | tr '\0' a | fftspec ;;
dumps) # 0.8 MB of "00E0 00": each line a new dump (570 MB before), refused at the 17th
  awk 'BEGIN { for (i = 0; i < 100000; i++) print "00E0 00" }' | decode -q ;;
long_names) # 20 columns with 1500-character names, all corrected: a stack overflow in fftspec
  awk 'BEGIN { n = ""; for (i = 0; i < 1500; i++) n = n "x"
    printf "t_s"; for (c = 0; c < 20; c++) printf ",c%02d_%s_m", c, n; print ""
    for (r = 0; r < 8; r++) { printf "%g", r / 10; for (c = 0; c < 20; c++) printf ",%d", (r * c) % 7; print "" } }' > "$IMD_WORK/in.csv"
  add=$(head -1 "$IMD_WORK/in.csv" | tr , '\n' | tail -n +2 | sed 's/$/=1/' | paste -sd, -)
  fftspec -m filter --bias-add "$add" "$IMD_WORK/in.csv" > "$IMD_WORK/out.csv" || exit 1
  n=$(grep -c "^#@ fftspec.bias c[0-9][0-9]_x\{1500\}_m mean=" "$IMD_WORK/out.csv")
  grep -q "^# fftspec .* --bias-add=$add " "$IMD_WORK/out.csv" && echo "$n bias lines, history whole" ;;
huge) # values near 1e308: their spectra overflow a double (empty cells with status 0 before)
  awk -F, 'BEGIN { OFS = "," } /^[0-9]/ { $2 = $2 * 1e307 } { print }' tests/data/tones.csv |
    fftspec -m "$2" --partition 3.2:1.6 ;;
denormal) # a time step of 5e-324 s: an infinite rate (empty frequency cells before)
  printf 't_s,a_m\n0,1\n5e-324,2\n1e-323,1\n' | fftspec ;;
plot_injection) # a file name and a prefix that close gnuplot's quotes and call the shell:
  # every name reaches gnuplot quoted (imd_gnuplot_string); before, kin, kinfit and fftspec ran it
  root=$(pwd)
  cd "$IMD_WORK" || exit 1
  run() { # TOOL ARGS...: status 0, the pictures drawn, no shell command run
    "$@" > out.csv 2> err || { echo "$1: exit status $?: $(cat err)"; exit 1; }
    [ ! -e pwned ] || { echo "$1: gnuplot ran the shell"; exit 1; }
  }
  bad="x'; system 'touch pwned'; '"
  decode -q "$root/drops/demo/demo.lst" | calib -q | fftspec -q -m filter --lowpass dp_mmH2O=2.5 > "$bad.csv"
  run kin -q --drop "$root/drops/demo/demo.ini" --ic ic.ini --plot "$bad" "$bad.csv"
  cp out.csv "$bad.kin.csv"
  run kinfit -q --mc 0 --drop "$root/drops/demo/demo.ini" --plot "$bad" "$bad.csv"
  run fftspec -q -c p_rad_s --plot "$bad.svg" "$bad.csv"
  run sim -q -m "$root/drops/demo/model.ini" --ic ic.ini --plot "$bad.sim"
  cp out.csv "$bad.sim.csv"
  run compare -q --plot "$bad.cmp" "$bad.kin.csv" "$bad.sim.csv"
  n=$(ls | grep -c "^x'; system 'touch pwned'; '.*svg$")
  [ "$n" = 11 ] && echo "11 pictures, no command run" || echo "$n pictures" ;;
plot_missing_dir) # refused before any input is read; gnuplot's error and SVG went into the stream
  # (fftspec), or the whole stream went out first and gnuplot was blamed (kin kinfit sim compare)
  x=$IMD_WORK/no/such/dir/x
  case ${2:-fftspec} in
    fftspec) fftspec --plot "$x.svg" tests/data/tones.csv ;;
    kin) kin -q --drop drops/demo/demo.ini --plot "$x" tests/golden/calib_demo.csv ;;
    kinfit) kinfit -q --mc 0 --drop drops/demo/demo.ini --plot "$x" tests/golden/calib_demo.csv ;;
    sim) sim -q -m drops/models/baseline.ini --until 2 --plot "$x" ;;
    compare) sim -q -m drops/models/baseline.ini --until 2 > "$IMD_WORK/a" &&
      compare -q --plot "$x" "$IMD_WORK/a" "$IMD_WORK/a" ;;
  esac > "$IMD_WORK/out"
  status=$?
  echo "standard output: $(wc -c < "$IMD_WORK/out") bytes"
  exit $status ;;
gnuplot) # a gnuplot that fails ($2 = fails), or none on the PATH ($2 = missing)
  mkdir "$IMD_WORK/bin" || exit 2
  if [ "$2" = fails ]; then
    printf '#!/bin/sh\ncat > /dev/null\nexit 3\n' > "$IMD_WORK/bin/gnuplot"
    chmod +x "$IMD_WORK/bin/gnuplot"
  fi
  kin="kin -q --drop drops/demo/demo.ini --plot $IMD_WORK/p tests/golden/calib_demo.csv"
  # shellcheck disable=SC2086 # the command's words
  if [ "$2" = fails ]; then
    PATH=$IMD_WORK/bin:$PATH $kin > /dev/null
  else # the tool itself by its path: no PATH is left to find it (or valgrind) by
    PATH=$IMD_WORK/bin "$IMD_TOOLS_DIR"/$kin > /dev/null
  fi ;;
too_large) # a small file that cannot be written whole names the cause (it was "write failed"
  # alone, or "cannot write"): at most 0 bytes a file (ulimit -f), the messages through a pipe,
  # which the limit does not touch
  case $2 in
    kin) set -- kin -q --drop drops/demo/demo.ini --ic "$IMD_WORK/f" tests/golden/calib_demo.csv ;;
    kinfit) set -- kinfit -q --mc 0 --drop drops/demo/demo.ini --bias "$IMD_WORK/f" tests/golden/calib_demo.csv ;;
  esac
  msg=$( (trap '' XFSZ; ulimit -f 0; exec "$@") 2>&1 >/dev/null)
  status=$?
  echo "$msg" >&2
  exit $status ;;
not_wisdom) # a file that is not FFTW wisdom is refused and left as it was (it was overwritten)
  echo "my notes" > "$IMD_WORK/w"
  fftspec --wisdom "$IMD_WORK/w" tests/data/tones.csv > /dev/null
  status=$?
  cat "$IMD_WORK/w"
  exit $status ;;
*) echo "hostile_checks.sh: no case $1"; exit 2 ;;
esac
