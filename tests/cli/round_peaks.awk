# The peaks of tests/data/tones.csv, rounded to 12 decimals: FFTW's last bits
# may differ across processors.
/^#|^column/ { print; next }
{ printf "%s %s %.12f %.12f %s\n", $1, $2, $3, $4, $5 }
