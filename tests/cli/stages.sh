# Shared by the end-to-end scripts (e2e_checks.sh, loop_checks.sh): sourced, from the source
# tree's root. Every stage's exit status and row count are looked at before any bound: a stage
# that fails, or writes nothing, fails the case (a "within bounds" over no rows proves nothing).
rows() { grep -v '^#' | tail -n +2; }
nrows() { rows < "$1" | wc -l | tr -d ' '; }
# stage WANT_STATUS OUTPUT COMMAND...: runs COMMAND > OUTPUT; any other status ends the case
stage() {
  want=$1 out=$2
  shift 2
  "$@" > "$out" 2> "$out.err"
  got=$?
  [ "$got" = "$want" ] || { echo "$1: exit status $got, want $want:"; cat "$out.err"; exit 1; }
}
# the same number of data rows in FILE as N (the stage's own name for the message)
same_rows() { # NAME FILE N
  n=$(nrows "$2")
  [ "$n" -gt 0 ] && [ "$n" = "$3" ] || { echo "$1: $n data rows, want $3"; exit 1; }
}
