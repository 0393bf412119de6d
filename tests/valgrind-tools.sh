#!/bin/sh
# Make valgrind wrappers of the built tools in DIR, for the CLI tests:
#   tests/valgrind-tools.sh BUILD_TOOLS_DIR DIR
# then  IMD_TOOLS_OVERRIDE=DIR ctest -L cli  runs every CLI case under memcheck.
# A memory error or a definite leak exits 99, which no case expects. --vgdb=no: valgrind
# keeps no gdbserver files (under the file-size limit of the *_file_too_large cases it would
# complain of writing them, on the standard error those cases read).
set -eu
tools=$1 dir=$2
mkdir -p "$dir"
for exe in "$tools"/*; do # every tool built there (IMD_TOOLS)
  [ -f "$exe" ] && [ -x "$exe" ] || continue
  tool=${exe##*/}
  cat > "$dir/$tool" <<WRAP
#!/bin/sh
exec valgrind -q --vgdb=no --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite --show-leak-kinds=definite "$tools/$tool" "\$@"
WRAP
  chmod +x "$dir/$tool"
done
