/* peaks: the seed's frequency and damping post-processor, for a column of any
 * stream (docs/peaks.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "imd_peaks.h"
#include "imd_table.h"
#include "imd_tool.h"

static const imd_opt options[] = {
    {"column", 'c', "COL", "theta_deg", "the column whose peaks are sought"},
    {"about", 'a', "VALUE", "0", "the reference the peaks stand from, in the column's unit, or 'mean'"},
    {"band", 'b', "WIDTH", "0",
     "an excursion begins WIDTH beyond the reference (above the noise of a measured signal)"},
    {"t0", 0, "S", NULL, "start of the window (default: the first row)"},
    {"t1", 0, "S", NULL, "end of the window (default: the last row)"},
    {"quiet", 'q', NULL, NULL, "no summary on standard error"},
};

static const imd_tool_doc doc = {
    .name = "peaks",
    .version = IMD_VERSION,
    .purpose = "peaks - the frequency, damping and limit-cycle amplitude of an oscillation, as the "
               "seed's post-processor finds them",
    .synopsis = "[OPTION]... [STREAM]",
    .description =
        "Finds the peaks of one column of a stream (kin's or sim's: theta_deg by default) and, "
        "as the seed's post-processor does (Sec. 2.3.7, L829-849), counts from the second peak "
        "after the start: for each peak and the next of the same sign the period, the "
        "frequency in Hz and the damping ratio by the logarithmic decrement, "
        "zeta = delta / sqrt(4 pi^2 + delta^2) with delta = ln(a_i / a_i+1); their means; the "
        "mean amplitude of the peaks counted and the last peak's (the limit cycle's). A peak is "
        "the extreme of one excursion from the reference, refined by a parabola through its "
        "sample and the two beside it; with --band, an excursion begins only that far from the "
        "reference, so that noise on a measured signal makes no peaks.\n\n"
        "Writes one row a peak, the summary in '#@ peaks.*' metadata and on standard error.",
    .exit_status = "0 done\n"
                   "1 fewer than four peaks: no period or damping can be had (the peaks are "
                   "written, the means are not)\n" IMD_EXIT_STATUS_COMMON,
    .examples = "$ sim --model drops/models/baseline.ini | peaks -c theta_deg\n"
                "$ decode drops/demo/demo.lst | calib | kin --drop drops/demo/demo.ini > kin.csv\n"
                "$ peaks -c phi_deg --about mean --band 1 --t0 8 kin.csv",
    .see_also = "sim(1), kin(1), compare(1), docs/peaks.md",
    .operand = "stream",
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

/* "#@ peaks.COL.KEY value": the column's name carries the unit of its amplitudes */
static void meta_number(imd_out *out, const char *col, const char *key, double value)
{
    char v[32];
    imd_format_double(v, sizeof v, value);
    size_t n = strlen(col) + strlen(key) + 8;
    char *name = malloc(n);
    if (!name) {
        out->failed = 1; /* reported as a failed write */
        return;
    }
    snprintf(name, n, "peaks.%s.%s", col, key);
    imd_out_meta(out, name, "%s", v);
    free(name);
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_table table = {0};
    imd_out out = {0};
    imd_peaks pk = {0};
    double *t = NULL, *x = NULL, band = 0, about = 0, t0 = -INFINITY, t1 = INFINITY;
    const char *col = imd_arg_str(&doc, &args, "column"), *about_arg = imd_arg_str(&doc, &args, "about");
    int about_mean = strcmp(about_arg, "mean") == 0;
    if (imd_arg_double(&doc, &args, "band", 0, 1e300, &band, &err) ||
        (!about_mean && imd_arg_double(&doc, &args, "about", -1e300, 1e300, &about, &err)) ||
        imd_arg_double(&doc, &args, "t0", -1e300, 1e300, &t0, &err) ||
        imd_arg_double(&doc, &args, "t1", -1e300, 1e300, &t1, &err))
        goto fail;
    if (!(t1 > t0)) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--t1 must lie after --t0");
        goto fail;
    }
    /* the signal is a column of the output beside these: it cannot be one of them */
    if (imd_word_index("t_s period_s frequency_Hz damping_ratio", col, strlen(col)) >= 0) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0,
                    "option '--column': '%s' is %s, not a signal", col,
                    strcmp(col, "t_s") == 0 ? "the time" : "a column peaks writes");
        goto fail;
    }
    if (imd_table_read(&table, args.noperands ? args.operand[0] : NULL, &err))
        goto fail;
    int ct = imd_in_col(&table.in, "t_s"), cx = imd_in_col(&table.in, col);
    if (ct < 0 || cx < 0) {
        imd_err_set(&err, IMD_EINPUT, table.in.name, 0, "no column '%s'", ct < 0 ? "t_s" : col);
        goto fail;
    }
    size_t rows = table.nrows ? table.nrows : 1, missing, n = 0;
    t = malloc(rows * sizeof *t);
    x = malloc(rows * sizeof *x);
    if (!t || !x) {
        imd_err_set(&err, IMD_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    if (imd_table_numbers(&table, (size_t)ct, t, &missing, &err) ||
        imd_table_numbers(&table, (size_t)cx, x, &missing, &err))
        goto fail;
    double mean = 0;
    for (size_t r = 0; r < table.nrows; r++) {
        if (isnan(t[r]) || (r && !(t[r] > t[r - 1]))) {
            imd_err_set(&err, IMD_EINPUT, table.in.name, table.line[r],
                        "t_s is missing or does not increase");
            goto fail;
        }
        if (t[r] < t0 || t[r] > t1)
            continue;
        if (isnan(x[r])) {
            imd_err_set(&err, IMD_EINPUT, table.in.name, table.line[r],
                        "column '%s' is missing at t = %g s: peaks need every sample", col, t[r]);
            goto fail;
        }
        t[n] = t[r], x[n] = x[r], n++;
        mean += (x[r] - mean) / (double)n; /* a running mean: no sum overflows */
    }
    if (about_mean)
        about = mean;
    if (imd_peaks_find(t, x, n, about, band, &pk, &err))
        goto fail;

    if (imd_out_init(&out, stdout, NULL, &err))
        goto fail;
    imd_out_provenance(&out, &table.in);
    char summary[192];
    snprintf(summary, sizeof summary, "peaks of %s: %zu, %zu pairs", col, pk.n, pk.pairs);
    imd_out_history(&out, doc.name, doc.version, args.history, summary);
    imd_out_meta(&out, "peaks.column", "%s", col);
    meta_number(&out, col, "reference", about);
    meta_number(&out, col, "count", (double)pk.n);
    meta_number(&out, col, "pairs", (double)pk.pairs);
    if (pk.pairs) {
        meta_number(&out, col, "first_t_s", pk.peak[pk.first].t);
        meta_number(&out, col, "mean_frequency_Hz", pk.mean_frequency);
        meta_number(&out, col, "mean_period_s", pk.mean_period);
        meta_number(&out, col, "mean_damping_ratio", pk.mean_damping);
        meta_number(&out, col, "mean_amplitude", pk.mean_amplitude);
        meta_number(&out, col, "last_amplitude", pk.last_amplitude);
        meta_number(&out, col, "last_t_s", pk.peak[pk.n - 1].t);
    }
    const char *names[] = {"t_s", col, "period_s", "frequency_Hz", "damping_ratio"};
    imd_out_header(&out, names, 5);
    for (size_t i = 0; i < pk.n; i++) {
        const imd_peak *k = &pk.peak[i];
        imd_out_double(&out, k->t);
        imd_out_double(&out, k->value);
        imd_out_double(&out, k->period);
        imd_out_double(&out, k->frequency);
        imd_out_double(&out, k->damping);
        imd_out_end_row(&out);
    }
    if (imd_out_flush(&out, &err))
        goto fail;
    if (!imd_arg_given(&doc, &args, "quiet")) {
        if (pk.pairs)
            fprintf(stderr,
                    "peaks: %s: %zu peaks; from t = %g s: mean frequency %.4g Hz (period %.4g s), "
                    "damping %.3g, mean amplitude %.4g, last %.4g at t = %g s\n",
                    col, pk.n, pk.peak[pk.first].t, pk.mean_frequency, pk.mean_period,
                    pk.mean_damping, pk.mean_amplitude, pk.last_amplitude, pk.peak[pk.n - 1].t);
        else
            fprintf(stderr, "peaks: %s: %zu peaks: fewer than four, no period or damping\n", col,
                    pk.n);
    }
    status = pk.pairs ? IMD_EXIT_OK : IMD_EXIT_PARTIAL;
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    imd_peaks_free(&pk);
    imd_out_free(&out);
    free(t);
    free(x);
    imd_table_free(&table);
    imd_args_free(&args);
    return status;
}
