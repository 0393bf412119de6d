#!/bin/sh
# The canopy coefficient tables (calib/canopy/, calib/README.md), every file of DIR:
#   canopy_checks.sh [DIR]        (default calib/canopy; run by run.sh in the source tree)
# Checks the form (comment lines, metadata, the header alpha_deg,C_N,C_T[,C_M]), the grid (19 rows,
# alpha exactly 0, 5, ..., 90), the cells (plain decimal numbers, C_N(0) = 0, C_T > 0), and what
# the comment lines claim: the seed lines named, and every "# filled:" and "# repaired:" cell equal
# to the file's, a fill "= linear between A and B deg" equal to that interpolation of the file's own
# cells (to 4 decimals), a fill "= FILE.csv at A deg" equal to that file's cell.  A cell of more
# than 3 decimals is a fill (the seed prints 3) and must be listed.
# Prints "ok: N tables" when all hold; otherwise "canopy_checks.sh: FILE:LINE: cause" on standard
# error for every fault, and exit status 1.
set -u
dir=${1:-calib/canopy}
n=0 bad=0
for f in "$dir"/*.csv; do
  if [ ! -e "$f" ]; then
    echo "canopy_checks.sh: $dir: no tables" >&2
    exit 1
  fi
  n=$((n + 1))
  awk -v file="$f" -v dir="$dir" '
function fault(line, cause) { printf "canopy_checks.sh: %s:%d: %s\n", file, line, cause; bad = 1 }
function number(s) { return s ~ /^-?[0-9]+(\.[0-9]+)?$/ }
function decimals(s) { return index(s, ".") ? length(s) - index(s, ".") : 0 }
function cites(s) { return s ~ /L[0-9][0-9][0-9]/ }
# a cell of another table: FILE at alpha A, column COL ("" when it has none)
function other(name, a, col,    path, l, h, c, i, k, got, hdr) {
  path = dir "/" name; got = ""; hdr = 0
  while ((getline l < path) > 0) {
    if (l ~ /^#/) continue
    c = split(l, h, ",")
    if (!hdr) { hdr = 1; k = 0; for (i = 1; i <= c; i++) if (h[i] == col) k = i; continue }
    if (h[1] == a && k) got = h[k]
  }
  close(path)
  return got
}
# "# KIND: alpha A: COL VALUE ..." (filled, repaired) or "# KIND: alpha A: ..." (label, uncertain);
# s is the line after "# KIND: "
function claim(kind, s,    f, key) {
  split(s, f, " ")
  if (f[1] != "alpha" || f[2] !~ /^[0-9]+:$/) { fault(FNR, kind " line does not begin with \"alpha A:\""); return }
  if (!cites(s)) fault(FNR, kind " line names no seed line (Lnnn)")
  nclaim++; ca[nclaim] = f[2] + 0; cl[nclaim] = FNR; cc[nclaim] = ""; ck[nclaim] = ""
  if (kind != "filled" && kind != "repaired") return
  sub(/,$/, "", f[4])
  if (f[3] !~ /^C_[NTM]$/ || !number(f[4])) { fault(FNR, kind " line does not name \"COLUMN VALUE\" after alpha"); nclaim--; return }
  cc[nclaim] = f[3]; cv[nclaim] = f[4]
  if (kind == "filled" && f[5] == "=" && f[6] == "linear") {
    if (f[7] != "between" || f[9] != "and" || f[8] !~ /^[0-9]+$/ || f[10] !~ /^[0-9]+$/)
      fault(FNR, "fill does not read \"= linear between A and B deg\"")
    else { ck[nclaim] = "linear"; clo[nclaim] = f[8] + 0; chi[nclaim] = f[10] + 0 }
  } else if (kind == "filled" && f[5] == "=" && f[6] ~ /\.csv$/) {
    if (f[7] != "at" || f[8] !~ /^[0-9]+$/) fault(FNR, "fill does not read \"= FILE.csv at A deg\"")
    else { ck[nclaim] = "file"; cf[nclaim] = f[6]; clo[nclaim] = f[8] + 0 }
  }
  key = (f[2] + 0) " " f[3]
  if (key in seen) fault(FNR, "alpha " key " is listed twice (line " seen[key] ")")
  seen[key] = FNR
}
BEGIN { bad = 0; rows = 0; hdr = 0; ncom = 0; nclaim = 0; seedline = 0; offgrid = 0 }
/\r/ { fault(FNR, "CR in the line: LF line ends only"); sub(/\r+$/, "") }
!hdr && /^#@ / {
  k = $2; mv = $0; sub(/^#@ [^ ]+ ?/, "", mv)
  if (k in meta) fault(FNR, "metadata " k " given twice")
  meta[k] = mv; metaline[k] = FNR; next
}
!hdr && /^#/ {
  ncom++
  if (FNR != ncom) fault(FNR, "a comment line after the metadata")
  if ($0 ~ /seed/ && cites($0)) seedline = 1
  if ($2 == "filled:" || $2 == "repaired:" || $2 == "label:" || $2 == "uncertain:") {
    kind = $2; sub(/:$/, "", kind); s = $0; sub(/^# [a-z]+: /, "", s); claim(kind, s)
  }
  next
}
!hdr {
  hdr = 1; hline = FNR
  if ($0 != "alpha_deg,C_N,C_T" && $0 != "alpha_deg,C_N,C_T,C_M")
    fault(FNR, "header \"" $0 "\" is not alpha_deg,C_N,C_T or alpha_deg,C_N,C_T,C_M")
  ncols = split($0, name, ",")
  for (i = 1; i <= ncols; i++) col[name[i]] = i
  next
}
/^#/ || /^$/ { fault(FNR, "a comment or blank line among the rows"); next }
{
  rows++
  c = split($0, cell, ",")
  if (c != ncols) { fault(FNR, "row has " c " cells, the header has " ncols); next }
  want = 5 * (rows - 1)
  if (cell[1] != want "" && !offgrid++) fault(FNR, "alpha_deg " cell[1] " where " want " is due (the grid is 0, 5, ..., 90)")
  for (i = 1; i <= c; i++) {
    if (!number(cell[i])) { fault(FNR, "column " name[i] ": \"" cell[i] "\" is not a plain decimal number"); continue }
    tab[cell[1] + 0, name[i]] = cell[i]
    if (i > 1 && decimals(cell[i]) > 3) fine[cell[1] + 0, name[i]] = FNR
  }
  if (cell[1] == "0" && number(cell[2]) && cell[2] + 0 != 0) fault(FNR, "C_N(0) is " cell[2] ", not 0")
  if (number(cell[3]) && cell[3] + 0 <= 0) fault(FNR, "C_T " cell[3] " is not positive")
}
END {
  if (!hdr) { fault(FNR, "no header row"); exit 1 }
  if (rows != 19) fault(FNR, rows " data rows, not the 19 of 0, 5, ..., 90 deg")
  if (ncom < 1) fault(1, "no comment lines: the source is not named")
  if (!seedline) fault(1, "no comment line names the seed and its lines (Lnnn)")
  base = file; sub(/.*\//, "", base); sub(/\.csv$/, "", base)
  split("name source label status area", need, " ")
  for (i = 1; i <= 5; i++) if (!(("canopy." need[i]) in meta)) fault(hline, "no #@ canopy." need[i])
  if (("canopy.name" in meta) && meta["canopy.name"] != base)
    fault(metaline["canopy.name"], "canopy.name " meta["canopy.name"] " is not the file name " base)
  if (("canopy.source" in meta) && !(meta["canopy.source"] ~ /seed/ && cites(meta["canopy.source"])))
    fault(metaline["canopy.source"], "canopy.source names no seed lines")
  if (("canopy.status" in meta) && meta["canopy.status"] !~ /^(labelled|inferred|unverified)$/)
    fault(metaline["canopy.status"], "canopy.status is not labelled, inferred or unverified")
  hascm = ("C_M" in col); hasref = ("canopy.cm_reference" in meta)
  if (hascm != hasref) fault(hline, hascm ? "a C_M column without #@ canopy.cm_reference" : "#@ canopy.cm_reference without a C_M column")
  if (hascm && !("canopy.cm_sign" in meta)) fault(hline, "a C_M column without #@ canopy.cm_sign")
  for (k = 1; k <= nclaim; k++) {
    a = ca[k]; cn = cc[k]
    if (a % 5 != 0 || a > 90) { fault(cl[k], "alpha " a " is not on the grid"); continue }
    if (cn == "") continue
    if (!(cn in col)) { fault(cl[k], "the table has no column " cn); continue }
    if (!((a, cn) in tab)) continue
    if (tab[a, cn] + 0 != cv[k] + 0) fault(cl[k], "says " cn " " cv[k] " at alpha " a ", the row has " tab[a, cn])
    delete fine[a, cn]
    if (ck[k] == "linear") {
      lo = clo[k]; hi = chi[k]
      if (!(lo < a && a < hi) || !((lo, cn) in tab) || !((hi, cn) in tab)) { fault(cl[k], "no interpolation from " lo " and " hi " deg to " a); continue }
      y = tab[lo, cn] + (a - lo) / (hi - lo) * (tab[hi, cn] - tab[lo, cn])
      if (sprintf("%.4f", y) != sprintf("%.4f", cv[k])) fault(cl[k], "linear between " lo " and " hi " deg is " sprintf("%.4f", y) ", not " cv[k])
    } else if (ck[k] == "file") {
      o = other(cf[k], clo[k], cn)
      if (o == "" || o + 0 != cv[k] + 0) fault(cl[k], cf[k] " has " (o == "" ? "no cell" : o) " at " clo[k] " deg " cn ", not " cv[k])
    }
  }
  for (key in fine) { split(key, kk, SUBSEP); fault(fine[key], "alpha " kk[1] " " kk[2] " " tab[kk[1], kk[2]] " has more than 3 decimals and no \"# filled:\" line") }
  exit bad
}' "$f" >&2 || bad=1
done
[ $bad = 0 ] && echo "ok: $n tables"
exit $bad
