/* Benchmark of sim (docs/performance.md): one 40 s flight of the seed's baseline
 * with a row every 0.1 s, in this process (the integration and the rows) and as
 * the tool (with its start and its output), and a sweep of 1000 flights over
 * K33 as a parameter study like the seed's Figs 2.4-2.40 would run.
 * Usage: bench_sim SIM MODEL_INI */
#include <stdio.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>

#include "bench.h"
#include "imd_sim.h"

static int count_row(const imd_kin_state *s, const double *y, void *user)
{
    (void)s, (void)y;
    (*(long *)user)++;
    return 0;
}

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_sim SIM MODEL_INI\n");
        return 2;
    }
    if (!getenv("BENCH_NO_HEADER"))
        bench_header();
    gsl_set_error_handler_off();
    imd_model m;
    imd_err err = {0};
    if (imd_model_read(&m, argv[2], &err) != IMD_OK || !m.have_ic) {
        fprintf(stderr, "bench_sim: %s: %s\n", argv[2], m.have_ic ? err.msg : "no initial conditions");
        return 1;
    }
    enum { REPS = 41, SWEEP = 1000 };
    double wall[REPS];
    long rows = 0;
    imd_sim_result res;
    for (int i = 0; i < REPS; i++) {
        double t0 = bench_now();
        rows = 0;
        if (imd_sim_run(&m, &m.ic, count_row, &rows, &res, &err) != IMD_OK || res.stopped)
            return 1;
        wall[i] = bench_now() - t0;
    }
    qsort(wall, REPS, sizeof *wall, compare_doubles);
    char label[96];
    snprintf(label, sizeof label, "baseline, %g s, in process (median of %d)", m.t_end, REPS);
    bench_row("sim", label, (double)rows, "rows", wall[REPS / 2], 0);

    char *args[] = {argv[1], "-q", "--model", argv[2], NULL};
    for (int i = 0; i < REPS; i++)
        wall[i] = bench_exec(args, NULL, NULL).wall_s;
    qsort(wall, REPS, sizeof *wall, compare_doubles);
    bench_run r = bench_exec(args, NULL, NULL);
    snprintf(label, sizeof label, "baseline, %g s, the tool (median of %d)", m.t_end, REPS);
    bench_row("sim", label, (double)rows, "rows", wall[REPS / 2], r.rss_mb);

    double t0 = bench_now(), K33 = m.K33;
    long flights = 0;
    for (int i = 0; i < SWEEP; i++) {
        m.K33 = K33 * (0.5 + (double)i / SWEEP); /* 0.5 to 1.5 times the baseline */
        imd_model_derive(&m);
        rows = 0;
        if (imd_sim_run(&m, &m.ic, count_row, &rows, &res, &err) != IMD_OK)
            return 1;
        flights++;
    }
    snprintf(label, sizeof label, "sweep of K33 over 0.5-1.5 times: %ld flights", flights);
    bench_row("sim", label, (double)flights, "flights", bench_now() - t0, 0);
    imd_model_free(&m);
    return r.status != 0;
}
