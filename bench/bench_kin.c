/* Benchmark of kin (docs/performance.md): samples per second on a drop of
 * 408 samples and on a long record of 36,000 (an hour at 10 Hz), calibrated
 * streams made from a prescribed swinging, descending motion (lib/imd_motion).
 * Usage: bench_kin KIN DROP_INI [WORKDIR] */
#include <stdio.h>
#include <stdlib.h>

#include "bench.h"
#include "imd_motion.h"

typedef struct job {
    const char *path;
    long n;
} job;

static int write_stream(void *arg)
{
    const job *j = arg;
    imd_motion m = {0.02, 0.17, 0.2, 0.3, -0.03, 0.10, 0.21, 1.1, 0.05, 4.0, 0.6, 0.4, 6.0, 2.0};
    const double pos[3][3] = {{0}};
    FILE *fp = fopen(j->path, "w");
    if (!fp)
        return 1;
    fprintf(fp, "#@ rate_hz 10\nt_s,p_rad_s,q_rad_s,r_rad_s,ax_m_s2,ay_m_s2,az_m_s2,dp_mmH2O\n");
    for (long i = 0; i < j->n; i++) {
        double s[7], t = (double)i / 10;
        imd_motion_sensors(&m, t, pos, 9.8125, 1.11 * 1.022, 1.2466, s);
        fprintf(fp, "%.1f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t, s[0], s[1], s[2], s[3],
                s[4], s[5], s[6]);
    }
    return fclose(fp) != 0;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_kin KIN DROP_INI [WORKDIR]\n");
        return 2;
    }
    if (!getenv("BENCH_NO_HEADER"))
        bench_header();
    const char *dir = argc > 3 ? argv[3] : "/tmp";
    static const long sizes[2] = {408, 36000};
    int bad = 0;
    for (int z = 0; z < 2; z++) {
        char path[1024], label[96];
        snprintf(path, sizeof path, "%s/bench-kin.csv", dir);
        job j = {path, sizes[z]};
        if (bench_in_child(write_stream, &j) != 0)
            return 1;
        char *args[] = {argv[1], "-q", "--drop", argv[2], path, NULL};
        bench_run r = bench_exec(args, NULL, NULL);
        snprintf(label, sizeof label, "%s: %ld samples at 10 Hz", z ? "long record" : "one drop",
                 sizes[z]);
        bench_row("kin", label, (double)sizes[z], "samples", r.wall_s, r.rss_mb);
        bad |= r.status > 1;
        remove(path);
    }
    return bad;
}
