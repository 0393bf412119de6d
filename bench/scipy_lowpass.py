"""The reference of bench_fftspec's filter mode: the same job as
`fftspec -m filter --lowpass x_V=2.5`, done with NumPy and SciPy (Debian's
python3-numpy and python3-scipy; used by the benchmark only).  Reads the
stream, truncates the Fourier series of x_V at 2.5 Hz (scipy.fft's rfft and
irfft), and writes the stream back: the '#' lines and the header as read, the
time column as read, the filtered column as round-trip decimals."""
import sys

import numpy as np
from scipy import fft

with open(sys.argv[1]) as f:
    lines = f.read().split("\n")
if lines and lines[-1] == "":
    lines.pop()
skip = 0
while lines[skip].startswith("#"):
    skip += 1
header = lines[skip].split(",")
col = header.index("x_V")
rows = [line.split(",") for line in lines[skip + 1:]]
t = np.array([float(r[0]) for r in rows])
x = np.array([float(r[col]) for r in rows])
rate = (len(t) - 1) / (t[-1] - t[0])
X = fft.rfft(x)
X[fft.rfftfreq(len(x), 1 / rate) >= 2.5] = 0
y = fft.irfft(X, len(x))
out = sys.stdout
out.write("\n".join(lines[: skip + 1]) + "\n")
for r, v in zip(rows, y):
    r[col] = repr(float(v))
out.write("\n".join(",".join(r) for r in rows) + "\n")
