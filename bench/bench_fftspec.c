/* Benchmark of fftspec (docs/performance.md): the spectrum of one column of
 * 2^20 and of 10^7 samples, reading the CSV and writing f and the PSD,
 * beside NumPy/SciPy doing the same (bench/scipy_periodogram.py: loadtxt,
 * scipy.signal.periodogram, savetxt).
 * Usage: bench_fftspec FFTSPEC SCRIPT [WORKDIR] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "bench.h"

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_fftspec FFTSPEC SCRIPT [WORKDIR]\n");
        return 2;
    }
    if (!getenv("BENCH_NO_HEADER"))
        bench_header();
    const char *dir = argc > 3 ? argv[3] : "/tmp";
    const long sizes[] = {1L << 20, 10000000L};
    int bad = 0;
    for (int z = 0; z < 2; z++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/bench-fftspec-%ld.csv", dir, sizes[z]);
        FILE *fp = fopen(path, "w");
        if (!fp)
            return 1;
        fprintf(fp, "#@ rate_hz 10\nt_s,x_V\n");
        unsigned long long lcg = 12345;
        for (long i = 0; i < sizes[z]; i++) {
            lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
            double noise = (double)(lcg >> 11) / 9007199254740992.0 - 0.5;
            double t = (double)i / 10;
            fprintf(fp, "%.1f,%.9g\n", t, sin(2 * M_PI * 0.2 * t) + 0.3 * sin(2 * M_PI * 1.7 * t) + 0.1 * noise);
        }
        long bytes = ftell(fp);
        fclose(fp);
        char *ours[] = {argv[1], "-q", "--quantities", "psd", "-c", "x_V", path, NULL};
        bench_run o = bench_exec(ours, NULL, NULL);
        bad |= o.status != 0;
        char label[64];
        snprintf(label, sizeof label, "spectrum of %ld samples, CSV in and out", sizes[z]);
        bench_row("fftspec", label, (double)sizes[z], "samples", o.wall_s, o.rss_mb);
        /* Debian's python3, where python3-numpy and python3-scipy install */
        char *python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
        char *theirs[] = {python, argv[2], path, NULL};
        bench_run t = bench_exec(theirs, NULL, NULL);
        if (t.status == 0) {
            bench_row("scipy", "the same: loadtxt, periodogram, savetxt", (double)sizes[z],
                      "samples", t.wall_s, t.rss_mb);
            printf("#   fftspec is %.2f times as fast (target: faster at every size)\n",
                   t.wall_s / o.wall_s);
        } else {
            printf("#   no NumPy/SciPy reference (Debian: python3-numpy python3-scipy)\n");
        }
        (void)bytes;
        remove(path);
    }
    return bad;
}
