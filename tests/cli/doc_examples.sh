#!/bin/sh
# Run the examples of a documentation page as tests (as jq does): in every
# ```console block, a line "$ COMMAND" is run in the source tree (standard
# error merged into standard output) and what follows it, up to the next "$ "
# line or the end of the block, is its expected output, to the byte.
#   doc_examples.sh docs/decode.md
set -u
: "${IMD_SOURCE_DIR:?}" "${IMD_TOOLS_DIR:?}"
cd "$IMD_SOURCE_DIR" || exit 2
# IMD_TOOLS_OVERRIDE (CI's valgrind run) puts wrappers of the tools first
PATH=${IMD_TOOLS_OVERRIDE:+$IMD_TOOLS_OVERRIDE:}$IMD_TOOLS_DIR:$PATH
export PATH
page=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# split the page into work/N.cmd and work/N.want
awk -v dir="$work" '
  /^```console$/ { inblock = 1; next }
  /^```$/ && inblock { inblock = 0; next }
  inblock && /^\$ / { n++; cmd = dir "/" n ".cmd"; want = dir "/" n ".want";
                      print substr($0, 3) > cmd; close(cmd); printf "" > want; next }
  inblock && n { print >> want }
' "$page"

ran=0 failed=0
for cmd in "$work"/*.cmd; do
  [ -e "$cmd" ] || break
  n=${cmd%.cmd}
  sh -c "$(cat "$cmd")" >"$n.got" 2>&1 </dev/null
  ran=$((ran + 1))
  if ! cmp -s "$n.want" "$n.got"; then
    failed=$((failed + 1))
    echo "$page: example fails: \$ $(cat "$cmd")"
    diff -u "$n.want" "$n.got"
  fi
done
echo "$page: $((ran - failed)) passed, $failed failed"
[ "$ran" -gt 0 ] && [ "$failed" = 0 ]
