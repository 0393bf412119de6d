#!/bin/sh
# The install works without the source tree: copy the tracked sources into a
# temporary folder, build and install them into a temporary prefix, delete the
# copy and its build tree, and reduce the demo drop with the installed tools
# and data alone, as the README's first command does in the source tree.
# Every stage's status and row count are checked; the man pages must not name
# the folder they were built in.
#   tests/install_check.sh      (from the source tree; CI runs it)
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "install_check: $*"; exit 1; }

mkdir "$tmp/src"
if git -C "$src" rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  (cd "$src" && git ls-files -z | xargs -0 cp --parents -t "$tmp/src")
else
  (cd "$src" && tar cf - --exclude='./build*' --exclude=./out .) | (cd "$tmp/src" && tar xf -)
fi
cmake -S "$tmp/src" -B "$tmp/build" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF > "$tmp/log" 2>&1 &&
  cmake --build "$tmp/build" -j2 >> "$tmp/log" 2>&1 &&
  cmake --install "$tmp/build" --prefix "$tmp/prefix" >> "$tmp/log" 2>&1 ||
  { tail -n 30 "$tmp/log"; fail "build or install failed"; }
rm -rf "$tmp/src" "$tmp/build"

p=$tmp/prefix data=$tmp/prefix/share/imudrop
for tool in decode calib fftspec kin sim; do [ -x "$p/bin/$tool" ] || fail "no $p/bin/$tool"; done
[ -f "$data/calib/f8-layout.ini" ] && [ -f "$data/drops/demo/demo.lst" ] || fail "no data in $data"
for f in "$p"/share/man/man1/*.1 "$p"/bin/*; do # roff writes - as \-
  if sed 's/\\-/-/g' "$f" | grep -q -e "$tmp/src" -e "$tmp/build"; then
    fail "$f names the folder it was built in"
  fi
done
mkdir "$tmp/run"
cd "$tmp/run"
PATH=$p/bin:$PATH
rows() { grep -v '^#' "$1" | tail -n +2 | wc -l | tr -d ' '; }
run() { # STATUS OUTPUT ROWS COMMAND...: the status wanted, then ROWS data rows (- : any)
  want=$1 out=$2 n=$3
  shift 3
  "$@" > "$out" 2> "$out.err" && got=0 || got=$?
  [ "$got" = "$want" ] || { cat "$out.err"; fail "$1: exit status $got, want $want"; }
  [ "$n" = - ] || [ "$(rows "$out")" = "$n" ] || fail "$1: $(rows "$out") data rows, want $n"
}
run 0 demo.codes.csv 408 decode "$data/drops/demo/demo.lst"
run 0 demo.calibrated.csv 408 calib demo.codes.csv
run 0 demo.filtered.csv 408 fftspec -m filter --lowpass dp_mmH2O=2.5 demo.calibrated.csv
run 0 demo.rates-spectra.csv - fftspec -c p_rad_s,q_rad_s,r_rad_s --plot demo.rates.svg demo.filtered.csv
run 0 demo.kinematics.csv 406 kin --drop "$data/drops/demo/demo.ini" --ic demo.ic.ini --plot demo demo.filtered.csv
for f in demo.rates.svg demo.angles.svg demo.speeds.svg demo.trajectory.svg demo.ic.ini; do
  [ -s "$f" ] || fail "no $f"
done
grep -q '^t_s = 8$' demo.ic.ini || fail "demo.ic.ini holds no state at 8 s"
# the simulator from kin's initial conditions, its model's canopy table found in the data folder
run 0 demo.sim.csv 326 sim -m "$data/drops/demo/model.ini" --ic demo.ic.ini
run 0 demo.compare.csv 326 compare --plot demo.compare demo.kinematics.csv demo.sim.csv
for f in demo.compare.angles.svg demo.compare.speeds.svg demo.compare.trajectory.svg; do
  [ -s "$f" ] || fail "no $f"
done
run 0 demo.version - decode --version
grep -q "^decode (imudrop) " demo.version || fail "decode --version: $(cat demo.version)"
echo "install_check: installed into a temporary prefix, the source and build trees deleted;" \
  "the demo drop reduced: 408 frames, 406 kinematics rows, 4 pictures, the initial conditions;" \
  "sim flown from them with the demo's model: $(rows demo.sim.csv) rows, compared with 3 pictures"
