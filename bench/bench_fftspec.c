/* Benchmark of fftspec (docs/performance.md): its spectrum mode on one column
 * of 10^6 and of 10^7 samples (reading the CSV, writing f and the PSD) and
 * its filter mode on 10^6 (the column low-passed at 2.5 Hz, the stream
 * written back), each beside NumPy/SciPy doing the same job
 * (bench/scipy_periodogram.py: loadtxt, scipy.signal.periodogram, savetxt;
 * bench/scipy_lowpass.py: the lines read, rfft, irfft, the lines written).
 * The two run in pairs, in alternating order, BENCH_REPS times (default 3);
 * the ratio is the median of the pairs' ratios, with their spread.
 * Usage: bench_fftspec FFTSPEC SCRIPT_DIR [WORKDIR] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "bench.h"

static int write_stream(void *arg)
{
    const bench_job *j = arg;
    FILE *fp = fopen(j->path, "w");
    if (!fp)
        return 1;
    fprintf(fp, "#@ rate_hz 10\nt_s,x_V\n");
    unsigned long long lcg = 12345;
    for (long i = 0; i < j->n; i++) {
        lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
        double noise = (double)(lcg >> 11) / 9007199254740992.0 - 0.5;
        double t = (double)i / 10;
        fprintf(fp, "%.1f,%.9g\n", t,
                sin(2 * M_PI * 0.2 * t) + 0.3 * sin(2 * M_PI * 1.7 * t) + 0.1 * noise);
    }
    return fclose(fp) != 0;
}

/* ours against theirs, paired; 0, or 1 when ours failed */
static int pair(char *const ours[], char *const theirs[], const char *label, double n, int reps)
{
    bench_pairs p = bench_paired(ours, theirs, reps);
    bench_row("fftspec", label, n, "samples", p.a_s, p.a_rss);
    if (p.have_b) {
        bench_row("scipy", "the same job", n, "samples", p.b_s, p.b_rss);
        printf("#   fftspec is %.2f times as fast (median of %d pairs, %.2f-%.2f; CPU time: "
               "%.2f; target: 3 or more)\n",
               p.ratio, reps, p.lo, p.hi, p.cpu_ratio);
    } else {
        printf("#   no NumPy/SciPy reference (Debian: python3-numpy python3-scipy)\n");
    }
    return p.bad;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_fftspec FFTSPEC SCRIPT_DIR [WORKDIR]\n");
        return 2;
    }
    if (!getenv("BENCH_NO_HEADER"))
        bench_header();
    const char *dir = argc > 3 ? argv[3] : "/tmp";
    int reps = bench_reps(3), bad = 0;
    /* Debian's python3, where python3-numpy and python3-scipy install */
    char *python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
    char periodogram[1024], lowpass[1024];
    snprintf(periodogram, sizeof periodogram, "%s/scipy_periodogram.py", argv[2]);
    snprintf(lowpass, sizeof lowpass, "%s/scipy_lowpass.py", argv[2]);
    const long sizes[] = {1000000L, 10000000L};
    for (int z = 0; z < 2; z++) {
        char path[1024], label[96];
        snprintf(path, sizeof path, "%s/bench-fftspec-%ld.csv", dir, sizes[z]);
        bench_job j = {path, sizes[z]};
        if (bench_in_child(write_stream, &j) != 0)
            return 1;
        char *ours[] = {argv[1], "-q", "--quantities", "psd", "-c", "x_V", path, NULL};
        char *theirs[] = {python, periodogram, path, NULL};
        snprintf(label, sizeof label, "spectrum of %ld samples, CSV in and out", sizes[z]);
        bad |= pair(ours, theirs, label, (double)sizes[z], z ? 1 : reps);
        if (z == 0) {
            char *ours_f[] = {argv[1], "-q", "-m", "filter", "--lowpass", "x_V=2.5", path, NULL};
            char *theirs_f[] = {python, lowpass, path, NULL};
            snprintf(label, sizeof label, "filter: low-pass of %ld samples at 2.5 Hz", sizes[z]);
            bad |= pair(ours_f, theirs_f, label, (double)sizes[z], reps);
        }
        remove(path);
    }
    return bad;
}
