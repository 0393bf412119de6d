/* Benchmark of calib (docs/performance.md, docs/calib.md): readings per second
 *   - of the tool, CSV in and out, on codes streams of 1e5 and 1e6 frames, with
 *     each hysteresis rule (rows wait in a window of IMD_CALIB_WINDOW readings
 *     for the default one: its memory must not grow with the record);
 *   - of the curve work alone: Table C4.9, each rule's choice of branch (the
 *     turning points found from the record included) and the inversion of
 *     the six inertial channels of the post-trial set, on swinging signals
 *     and on a still one within the noise (where the noise hides the loops:
 *     the turning points' costliest input); the rate by the wall clock and by
 *     the process's CPU time (the machine may be shared).
 * Usage: bench_calib CALIB CALIB_DIR [WORKDIR] */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>

#include "bench.h"
#include "bench_still.h"
#include "imd_calib.h"

/* a 0.23 Hz swing of +-600 codes about mid-scale, channel c of frame k */
static int swing(long k, int c)
{
    return 2064 + (int)lround(600 * sin(2 * M_PI * 0.23 * (double)k / 10.0 + c));
}

static int write_stream(void *arg)
{
    const bench_job *job = arg;
    FILE *fp = fopen(job->path, "w");
    if (!fp)
        return 1;
    fprintf(fp, "#@ rate_hz 10\n#@ channels p q r ax ay az dp spare\n#@ mux 8 9 10 11 12 13 14 15\n"
                "t_s,p_code,q_code,r_code,ax_code,ay_code,az_code,dp_code,spare_code,flags\n");
    for (long k = 0; k < job->n; k++)
        fprintf(fp, "%g,%d,%d,%d,%d,%d,%d,%ld,2065,\n", (double)k / 10.0, swing(k, 0), swing(k, 1),
                swing(k, 2), swing(k, 3), swing(k, 4), swing(k, 5), 2100 + k % 500);
    return fclose(fp) != 0;
}

static const char *const names[] = {"p", "q", "r", "ax", "ay", "az"};
static const int mux[] = {8, 9, 10, 11, 12, 13};
static const char *const rules[2] = {"turns", "previous"};

/* The curve work on the six channels' codes (frames of six), by one rule;
 * for the still signal, the share of readings the turning points weigh by
 * their chance of each branch (the noise hiding the loop), counted over the
 * first 50000 frames, untimed. */
static int curve_work(imd_calib_set *set, const int *codes, long frames, int rule, int signal)
{
    imd_series series[6];
    const imd_sensor *s[6];
    imd_err err = {0};
    long weighed = 0, counted = 0;
    for (int pass = signal && !rule ? 0 : 1; pass < 2; pass++) {
        long n = pass ? frames : 50000;
        for (int c = 0; c < 6; c++) {
            s[c] = imd_calib_sensor(set, names[c]);
            imd_direction_rule how = rule ? IMD_DIRECTION_PREVIOUS : IMD_DIRECTION_TURNS;
            if (imd_series_init(&series[c], &s[c]->curve, how, IMD_CALIB_WINDOW,
                                set->mV_per_code[mux[c]] * 1e-3 * s[c]->curve_per_volt, &err)) {
                fprintf(stderr, "bench: %s\n", err.msg);
                while (c-- > 0)
                    imd_series_free(&series[c]);
                return 1;
            }
        }
        struct timespec c0, c1;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
        double t0 = bench_now(), sum = 0;
        long out_of_range = 0, popped[6] = {0};
        for (long k = 0; k <= n; k++)
            for (int c = 0; c < 6; c++) {
                if (k < n)
                    imd_series_push(&series[c], imd_calib_volts(set, mux[c], codes[k * 6 + c]) *
                                                    s[c]->curve_per_volt);
                else
                    imd_series_end(&series[c]);
                while (imd_series_ready(&series[c], k == n)) {
                    double in, r, f;
                    out_of_range += imd_series_pop(&series[c], &in);
                    sum += in * s[c]->per_curve_input;
                    if (pass)
                        continue;
                    double out = imd_calib_volts(set, mux[c], codes[popped[c]++ * 6 + c]) *
                                 s[c]->curve_per_volt;
                    if (!imd_branch_input(&s[c]->curve.branch[IMD_RISING], out, &r) &&
                        !imd_branch_input(&s[c]->curve.branch[IMD_FALLING], out, &f))
                        weighed += in != r && in != f && in != 0.5 * (r + f), counted++;
                }
            }
        double dt = bench_now() - t0;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
        double cpu = (double)(c1.tv_sec - c0.tv_sec) + 1e-9 * (double)(c1.tv_nsec - c0.tv_nsec);
        for (int c = 0; c < 6; c++)
            imd_series_free(&series[c]);
        if (!pass)
            continue;
        char label[96];
        snprintf(label, sizeof label, "curve work only: C4.9, %s, branches by %s, inversion",
                 signal ? "still" : "swing", rules[rule]);
        bench_row("calib", label, (double)frames * 6.0, "readings", dt, 0);
        printf("#   %s, %s: %.1f M readings/s of CPU time; checksum %.17g, %ld out of range "
               "(target: 20 M readings/s)\n", signal ? "still" : "swing", rules[rule],
               (double)frames * 6.0 / cpu / 1e6, sum, out_of_range);
        if (signal && !rule)
            printf("#   still: %.1f %% of the readings weighed by their chance of each branch\n",
                   counted ? 100.0 * (double)weighed / (double)counted : 0);
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_calib CALIB CALIB_DIR [WORKDIR]\n");
        return 2;
    }
    if (!getenv("BENCH_NO_HEADER"))
        bench_header();
    const char *dir = argc > 3 ? argv[3] : "/tmp";
    static const long rows[2] = {100000, 1000000};
    int bad = 0;
    for (int z = 0; z < 2; z++) {
        char stream[1024], label[96];
        snprintf(stream, sizeof stream, "%s/bench-calib.csv", dir);
        bench_job job = {stream, rows[z]};
        if (bench_in_child(write_stream, &job) != 0)
            return 1;
        for (int rule = 0; rule < 2; rule++) {
            char *args[] = {argv[1], "-q", "--calib-dir", argv[2], "--set", "post-trial",
                            "--direction", (char *)rules[rule], NULL};
            bench_run r = bench_exec(args, stream, NULL);
            snprintf(label, sizeof label, "codes stream, %ld frames, CSV in and out, %s", rows[z],
                     rules[rule]);
            bench_row("calib", label, (double)rows[z] * 8, "readings", r.wall_s, r.rss_mb);
            if (z == 1)
                printf("#   end to end on 10^6 frames, %s: %.2f M readings/s (target: 5 or more)\n",
                       rules[rule], (double)rows[z] * 8 / r.wall_s / 1e6);
            bad |= r.status != 0;
        }
        remove(stream);
    }

    gsl_set_error_handler_off();
    char path[1024];
    snprintf(path, sizeof path, "%s/post-trial.ini", argv[2]);
    imd_calib_set set;
    imd_err err = {0};
    if (imd_calib_read(&set, path, &err)) {
        fprintf(stderr, "bench: %s\n", err.msg);
        return 1;
    }
    enum { FRAMES = 2000000 };
    int *codes = malloc(sizeof(int) * FRAMES * 6);
    if (!codes)
        return 1;
    for (int signal = 0; signal < 2; signal++) {
        uint64_t state = BENCH_STILL_SEED;
        for (long k = 0; k < FRAMES; k++)
            for (int c = 0; c < 6; c++)
                codes[k * 6 + c] = signal ? bench_still_code(&state) : swing(k, c);
        for (int rule = 0; rule < 2; rule++)
            bad |= curve_work(&set, codes, FRAMES, rule, signal);
    }
    free(codes);
    imd_calib_free(&set);
    return bad;
}
