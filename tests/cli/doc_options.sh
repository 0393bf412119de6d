#!/bin/sh
# Every option of a tool is in its documentation page: each long option that
# TOOL --help lists (but --help, --version and --man, which every tool answers
# and docs/design.md says once) must appear in docs/TOOL.md as `--name` or
# `-x, --name`.
#   doc_options.sh TOOL
set -u
: "${IMD_SOURCE_DIR:?}" "${IMD_TOOLS_DIR:?}"
cd "$IMD_SOURCE_DIR" || exit 2
PATH=${IMD_TOOLS_OVERRIDE:+$IMD_TOOLS_OVERRIDE:}$IMD_TOOLS_DIR:$PATH
tool=$1 page=docs/$1.md
[ -f "$page" ] || { echo "$tool: no page $page"; exit 1; }
help=$("$tool" --help) || { echo "$tool --help failed"; exit 1; }
opts=$(printf '%s\n' "$help" | sed -n 's/^ \{2,6\}\(-[a-zA-Z], \)\{0,1\}\(--[a-z][a-z0-9-]*\).*/\2/p')
[ -n "$opts" ] || { echo "$tool: no options in --help"; exit 1; }
n=0 missing=0
for o in $opts; do
  case $o in --help|--version|--man) continue ;; esac
  n=$((n + 1))
  if ! grep -q -e "\`$o\b" -e "\`-[a-zA-Z], $o\b" "$page"; then
    echo "$page: no \`$o\`"
    missing=$((missing + 1))
  fi
done
echo "$tool: $((n - missing)) of $n options in $page"
[ "$missing" = 0 ]
