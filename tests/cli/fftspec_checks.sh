#!/bin/sh
# fftspec cases whose checks need a pipeline (numbers with tolerances: FFTW's
# rounding may differ across processors).  Run by run.sh:  fftspec_checks.sh CASE
set -u
tones=tests/data/tones.csv
rows() { grep -v '^#' | tail -n +2; } # the data rows of a stream
case $1 in
mean) # A_0 is the mean; an on-bin tone's A, B and F
  fftspec -c a_m $tones | rows | awk -F, '
    $1 == "0" { m = $2 } $1 == "0.625" { a = $2; b = $3; F = $4 }
    END { if ((m - 1)^2 < 1e-24 && (a - 2 * cos(0.5))^2 < 1e-24 && (b + 2 * sin(0.5))^2 < 1e-24 && (F - 2)^2 < 1e-24) print "ok" }' ;;
parseval) # the PSD integrates to the mean square (0.5^2 / 2)
  fftspec -c b_V $tones | rows | awk -F, '{ s += $5 * 0.15625 } END { if ((s - 0.125)^2 < 1e-24) print "ok" }' ;;
partitions) # 3 partitions of 32 samples every 16: the two tones in each
  fftspec -m partitions --partition 3.2:1.6 $tones | rows | awk -F, '
    { n++; if ($3 != 0.625 || ($4 - 2)^2 > 1e-24 || $5 != 3.125 || ($6 - 0.5)^2 > 1e-24) bad++; t = t " " $1 "-" $2 }
    END { if (n == 3 && !bad) print "ok" t }' ;;
lowpass) # the 3.125 Hz tone is gone below 2 Hz
  fftspec -m filter --lowpass b_V=2 $tones | rows | awk -F, '{ n++; if ($3^2 > 1e-24) bad++ } END { if (n == 64 && !bad) print "ok" }' ;;
passthrough) # columns that are not filtered pass as the same doubles, written as the format
  # writes numbers: tones.csv's 2.9190992599695802 (17 digits) as 2.91909925996958 (15 read back)
  fftspec -m filter --lowpass b_V=2 $tones | rows | cut -d, -f1,2 > "$IMD_WORK/a"
  rows < $tones | cut -d, -f1,2 > "$IMD_WORK/b"
  grep -qx '3,2.91909925996958' "$IMD_WORK/a" &&
    paste -d, "$IMD_WORK/a" "$IMD_WORK/b" | awk -F, '{ n++; if ($1 != $3 || $2 != $4) bad++ }
      END { if (n == 64 && !bad) print "same" }' ;;
flags_pass) # a text column (flags) passes as read on the rows the filter fills nothing in
  printf 't_s,p_rad_s,flags\n0,1,p:X\n0.1,2,\n0.2,3,q:R\n0.3,4,\n' > "$IMD_WORK/in"
  fftspec -q -m filter --lowpass p_rad_s=2 "$IMD_WORK/in" > "$IMD_WORK/out" || exit 1
  rows < "$IMD_WORK/out" | awk -F, '{ n++; f = f "[" $3 "]" } END { if (n == 4) print f }' ;;
outside) # a low-pass inside [2, 4.5] s leaves the samples outside the window as they were
  fftspec -m filter --t0 2 --t1 4.5 --lowpass b_V=2 $tones | rows > "$IMD_WORK/a"
  rows < $tones | paste -d, - "$IMD_WORK/a" | awk -F, '
    { t = $1; if (t < 2 || t > 4.5) { if ($3 != $7) bad++; out++ } else if ($3 == $7) same++ }
    END { if (!bad && out == 38 && same == 0) print "ok" }' ;;
wisdom) # FFTW's wisdom is written back
  fftspec -q --measure --wisdom "$IMD_WORK/w" -c a_m $tones > /dev/null && grep -c fftw "$IMD_WORK/w" > /dev/null && echo written ;;
bias) # the mean is brought to the preferred value
  fftspec -m filter --bias-to a_m=-9.8125 $tones | rows | awk -F, '{ s += $2; n++ } END { if ((s / n + 9.8125)^2 < 1e-24) print "ok" }' ;;
bias_add) # a given correction, the same on every sample
  fftspec -m filter --bias-add a_m=-1,b_V=0.25 $tones | rows > "$IMD_WORK/a"
  rows < $tones | paste -d, - "$IMD_WORK/a" | awk -F, '{ if (($2 - 1 - $6)^2 > 1e-24 || ($3 + 0.25 - $7)^2 > 1e-24) bad++ } END { if (NR == 64 && !bad) print "ok" }' ;;
history) # provenance copied, one history line, then the tool's metadata
  fftspec -m filter --bias-to a_m=0 $tones | grep '^#' | sed 's/0\.99999*[0-9]*/1/g' ;;
unsorted) # rows 5 and 6 swapped: t = 0.2 before 0.1
  awk 'NR == 5 { held = $0; next } NR == 6 { print; print held; next } { print }' $tones | fftspec ;;
no_time)
  sed 's/^t_s,/time_s,/' $tones | fftspec ;;
alias) # a signal at the Nyquist frequency
  awk -F, 'BEGIN { OFS = "," } /^[0-9]/ { $3 = (NR % 2 ? 1 : -1) } { print }' $tones | fftspec -c b_V ;;
plot)
  fftspec -q --plot "$IMD_WORK/fs.svg" $tones > /dev/null && cat "$IMD_WORK/fs.svg" ;;
bad_cell)
  sed 's/^0\.3,\([^,]*\),[^,]*,/0.3,\1,x,/' $tones | fftspec ;;
*) echo "fftspec_checks.sh: no case $1"; exit 2 ;;
esac
