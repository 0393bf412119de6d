#!/bin/sh
# One golden CLI case.
#   run.sh NAME STATUS [options] -- COMMAND [ARG]...
# Runs COMMAND in the source tree with the built tools first on PATH and checks:
#   its exit status is STATUS;
#   --stdout FILE   standard output equals tests/golden/FILE (IMD_UPDATE_GOLDEN=1 rewrites it);
#   --stdin FILE    feeds FILE on standard input;
#   --stderr TEXT   standard error contains TEXT;
#   --stderr-re RE  standard error has a line matching the extended regular expression RE
#                   (a line number of a shipped file that may move: 'd\.ini:[0-9]+: cause');
#   --stdout-has TEXT  standard output contains TEXT;
#   --one-line      standard error is exactly one line (the rule for every failure);
#   --quiet         standard error is empty.
# The command may use "$IMD_WORK", a scratch folder of its own.
set -u
name=$1 want=$2
shift 2
golden= stdin=/dev/null stderr_has= stderr_re= stdout_has= one_line= quiet=
while [ "$1" != "--" ]; do
  case $1 in
    --stdout) golden=$2; shift 2 ;;
    --stdin) stdin=$2; shift 2 ;;
    --stderr) stderr_has=$2; shift 2 ;;
    --stderr-re) stderr_re=$2; shift 2 ;;
    --stdout-has) stdout_has=$2; shift 2 ;;
    --one-line) one_line=1; shift ;;
    --quiet) quiet=1; shift ;;
    *) echo "run.sh: unknown option $1"; exit 2 ;;
  esac
done
shift
: "${IMD_SOURCE_DIR:?}" "${IMD_TOOLS_DIR:?}"
cd "$IMD_SOURCE_DIR" || exit 2
# IMD_TOOLS_OVERRIDE (CI's valgrind run) puts wrappers of the tools first
PATH=${IMD_TOOLS_OVERRIDE:+$IMD_TOOLS_OVERRIDE:}$IMD_TOOLS_DIR:$PATH
export PATH
out=$(mktemp) err=$(mktemp)
IMD_WORK=$(mktemp -d) # scratch space for the command, removed after
export IMD_WORK
trap 'rm -rf "$out" "$err" "$IMD_WORK"' EXIT
"$@" <"$stdin" >"$out" 2>"$err"
got=$?
fail=0
if [ "$got" != "$want" ]; then
  echo "$name: exit status $got, want $want"; fail=1
fi
if [ -n "$golden" ]; then
  if [ "${IMD_UPDATE_GOLDEN:-}" = 1 ]; then
    cp "$out" "tests/golden/$golden"
  elif ! diff -u "tests/golden/$golden" "$out" >&2; then
    echo "$name: standard output differs from tests/golden/$golden"; fail=1
  fi
fi
if [ -n "$stderr_has" ] && ! grep -qF -- "$stderr_has" "$err"; then
  echo "$name: standard error lacks '$stderr_has'"; fail=1
fi
if [ -n "$stderr_re" ] && ! grep -qE -- "$stderr_re" "$err"; then
  echo "$name: standard error matches no '$stderr_re'"; fail=1
fi
if [ -n "$stdout_has" ] && ! grep -qF -- "$stdout_has" "$out"; then
  echo "$name: standard output lacks '$stdout_has'"; fail=1
fi
if [ -n "$quiet" ] && [ -s "$err" ]; then
  echo "$name: standard error is not empty"; fail=1
fi
if [ -n "$one_line" ] && [ "$(wc -l <"$err")" != 1 ]; then
  echo "$name: standard error is not one line"; fail=1
fi
if [ $fail = 1 ]; then
  echo "--- standard error:"; cat "$err"
fi
exit $fail
