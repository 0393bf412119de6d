/* Benchmark of kin (docs/performance.md): samples per second on a drop of
 * 408 samples and on a long record of 36,000 (an hour at 10 Hz), calibrated
 * streams made from a prescribed swinging, descending motion (lib/imd_motion);
 * and, given KINFIT, the bias fit of one drop (kinfit's defaults: a_x and a_y,
 * the Monte Carlo of the sensors' noise) on the demo drop's motion in still
 * air, which starts where DROP_INI says (upright), with the demo's p and a_z
 * biases, which DROP_INI corrects, a_x and a_y biased, and the demo's noise
 * (drops/demo/synth.ini; the integrator takes more steps on noisy inputs).
 * Usage: bench_kin KIN DROP_INI [WORKDIR [KINFIT]] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "bench.h"
#include "imd_motion.h"

typedef struct job {
    const char *path;
    long n;
    imd_motion m;
    double bias[7], noise[7]; /* added to p q r ax ay az dp; white, seeded */
} job;

static int write_stream(void *arg)
{
    const job *j = arg;
    const double pos[3][3] = {{0}};
    FILE *fp = fopen(j->path, "w");
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!fp || !rng)
        return 1;
    fprintf(fp, "#@ rate_hz 10\nt_s,p_rad_s,q_rad_s,r_rad_s,ax_m_s2,ay_m_s2,az_m_s2,dp_mmH2O\n");
    for (long i = 0; i < j->n; i++) {
        double s[7], t = (double)i / 10;
        imd_motion_sensors(&j->m, t, pos, 9.8125, 1.11 * 1.022, 1.2466, s);
        for (int k = 0; k < 7; k++)
            s[k] += j->bias[k] + (j->noise[k] > 0 ? gsl_ran_gaussian(rng, j->noise[k]) : 0);
        fprintf(fp, "%.1f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t, s[0], s[1], s[2], s[3],
                s[4], s[5], s[6]);
    }
    gsl_rng_free(rng);
    return fclose(fp) != 0;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_kin KIN DROP_INI [WORKDIR [KINFIT]]\n");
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
        job j = {path, sizes[z],
                 {0.02, 0.17, 0.2, 0.3, -0.03, 0.10, 0.21, 1.1, 0.05, 4.0, 0.6, 0.4, 6.0, 2.0}, {0}, {0}};
        if (bench_in_child(write_stream, &j) != 0)
            return 1;
        char *args[] = {argv[1], "-q", "--drop", argv[2], path, NULL};
        bench_run r = bench_exec(args, NULL, NULL);
        snprintf(label, sizeof label, "%s: %ld samples at 10 Hz", z ? "long record" : "one drop",
                 sizes[z]);
        bench_row("kin", label, (double)sizes[z], "samples", r.wall_s, r.rss_mb);
        bad |= r.status > 1;
        if (z == 0 && argc > 4) {
            const double d = M_PI / 180; /* drops/demo/synth.ini's swing and spin */
            job f = {path, sizes[z], {0, 8 * d, 0.2, 0, 0, 5 * d, 0.19, 0, 3 * d, 4.0, 0, 0, 6.5, 1.5},
                     {0.002, 0, 0, 0.4, -0.3, 0.05, 0},
                     {0.001, 0.001, 0.001, 0.01, 0.01, 0.01, 0.02}};
            char *fit[] = {argv[4], "-q", "--drop", argv[2], path, NULL};
            if (bench_in_child(write_stream, &f) != 0)
                return 1;
            r = bench_exec(fit, NULL, NULL);
            char fl[96];
            snprintf(fl, sizeof fl, "one drop: a_x, a_y fitted (CPU %.3f s)", r.cpu_s);
            bench_row("kinfit", fl, (double)sizes[z], "samples", r.wall_s, r.rss_mb);
            bad |= r.status > 1;
        }
        remove(path);
    }
    return bad;
}
