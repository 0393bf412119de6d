"""The reference of bench_fftspec: the same job as `fftspec --quantities psd`,
done with NumPy and SciPy (Debian's python3-numpy and python3-scipy; used by
the benchmark only).  Reads the stream's CSV, computes the one-sided PSD with
a uniform window and no detrending, and writes f_Hz,psd to standard output."""
import sys

import numpy as np
from scipy import signal

with open(sys.argv[1]) as f:  # the '#' lines, then the header row
    skip = 1
    while f.readline().startswith("#"):
        skip += 1
data = np.loadtxt(sys.argv[1], delimiter=",", skiprows=skip, usecols=(0, 1))
t, x = data[:, 0], data[:, 1]
fs = (len(t) - 1) / (t[-1] - t[0])
f, p = signal.periodogram(x, fs, window="boxcar", detrend=False, scaling="density")
np.savetxt(sys.stdout, np.column_stack((f, p)), fmt="%.17g", delimiter=",",
           header="f_Hz,psd_x_V_sq_per_Hz", comments="")
