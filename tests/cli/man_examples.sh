#!/bin/sh
# Run the EXAMPLES of a tool's man page (TOOL --man), each "$ COMMAND" line in a
# scratch folder where the source tree's drops/, calib/ and tests/ are at hand,
# with bash's pipefail so that every stage of a pipeline must succeed: status 0.
#   man_examples.sh TOOL
set -u
: "${IMD_SOURCE_DIR:?}" "${IMD_TOOLS_DIR:?}"
PATH=${IMD_TOOLS_OVERRIDE:+$IMD_TOOLS_OVERRIDE:}$IMD_TOOLS_DIR:$PATH
export PATH
tool=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for d in drops calib tests; do ln -s "$IMD_SOURCE_DIR/$d" "$work/$d"; done
"$tool" --man > "$work/man" || { echo "$tool --man failed"; exit 1; }
# the lines of the EXAMPLES section, roff escapes undone
sed -n '/^\.SH EXAMPLES/,/^\.SH /p' "$work/man" | sed '1d;$d' | grep -v '^\.[nf][fi]$' |
  sed 's/\\-/-/g; s/\\&//g; s/\\e/\\/g' | grep '^\$ ' | cut -c3- > "$work/commands"
ran=0 failed=0
while IFS= read -r cmd; do
  ran=$((ran + 1))
  (cd "$work" && bash -o pipefail -c "$cmd") > "$work/out" 2>&1 < /dev/null
  status=$?
  if [ "$status" != 0 ]; then
    failed=$((failed + 1))
    echo "$tool(1) example fails (status $status): \$ $cmd"
    tail -n 5 "$work/out"
  fi
done < "$work/commands"
echo "$tool(1): $((ran - failed)) examples passed, $failed failed"
[ "$ran" -gt 0 ] && [ "$failed" = 0 ]
