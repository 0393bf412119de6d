#include "imd_table.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_statistics_double.h>

static int grow(void **p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap)
        return 0;
    size_t c = *cap ? *cap : 1024;
    while (c < need)
        c *= 2;
    void *g = realloc(*p, c * elem);
    if (!g)
        return -1;
    *p = g;
    *cap = c;
    return 0;
}

imd_status imd_table_read(imd_table *t, const char *path, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    memset(t, 0, sizeof *t);
    imd_status s = imd_in_open(&t->in, path, err);
    if (s)
        return s;
    size_t nc = t->in.ncols;
    /* the columns whose names carry a unit hold numbers (docs/formats.md: only a column
     * without one, flags, is text): each cell is read here, used by the tool or not, so
     * that no tool passes on or ignores a cell the format refuses; the number is kept,
     * for the tool and the pass-through, and its text not (nothing reads it again) */
    t->text = malloc(nc ? nc : 1);
    t->slot = malloc((nc ? nc : 1) * sizeof *t->slot);
    if (!t->text || !t->slot)
        goto oom;
    for (size_t c = 0; c < nc; c++) {
        t->text[c] = (unsigned char)imd_col_is_text(t->in.cols[c]);
        t->slot[c] = t->text[c] ? t->ntext++ : t->nnum++;
    }
    int row;
    while ((row = imd_in_row(&t->in, err)) > 0) {
        if (grow((void **)&t->cell, &t->cap_cells, (t->nrows + 1) * t->ntext, sizeof *t->cell) ||
            grow((void **)&t->num, &t->cap_nums, (t->nrows + 1) * t->nnum, sizeof *t->num) ||
            grow((void **)&t->line, &t->cap_lines, t->nrows + 1, sizeof *t->line))
            goto oom;
        for (size_t c = 0; c < nc; c++) {
            int missing;
            if (!t->text[c]) { /* a number, kept as one */
                double *x = &t->num[t->nrows * t->nnum + t->slot[c]];
                if (imd_in_double(&t->in, c, x, &missing, err)) {
                    row = -1;
                    goto refused;
                }
                continue;
            }
            size_t len = strlen(t->in.fields[c]) + 1;
            if (grow((void **)&t->arena, &t->arena_cap, t->arena_len + len, 1))
                goto oom;
            memcpy(t->arena + t->arena_len, t->in.fields[c], len);
            t->cell[t->nrows * t->ntext + t->slot[c]] = t->arena_len;
            t->arena_len += len;
        }
        t->line[t->nrows++] = t->in.row_line;
    }
refused:
    if (row < 0) {
        s = err->status;
        imd_table_free(t);
        return s;
    }
    return IMD_OK;
oom:
    imd_table_free(t);
    return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
}

void imd_table_free(imd_table *t)
{
    imd_in_close(&t->in);
    free(t->arena);
    free(t->cell);
    free(t->num);
    free(t->line);
    free(t->text);
    free(t->slot);
    memset(t, 0, sizeof *t);
}

void imd_table_drop_cells(imd_table *t)
{
    free(t->arena);
    free(t->cell);
    free(t->num);
    t->arena = NULL;
    t->cell = NULL;
    t->num = NULL;
    t->arena_len = t->arena_cap = t->cap_cells = t->cap_nums = 0;
}

const char *imd_table_cell(const imd_table *t, size_t row, size_t col)
{
    if (!t->text[col])
        return NULL;
    return t->arena + t->cell[row * t->ntext + t->slot[col]];
}

double imd_table_number(const imd_table *t, size_t row, size_t col)
{
    if (t->text[col])
        return NAN;
    return t->num[row * t->nnum + t->slot[col]];
}

imd_status imd_table_numbers(const imd_table *t, size_t col, double *out, size_t *missing,
                             imd_err *err)
{
    *missing = 0;
    if (!t->text[col]) { /* read by imd_table_read */
        for (size_t r = 0; r < t->nrows; r++) {
            out[r] = imd_table_number(t, r, col);
            if (isnan(out[r]))
                ++*missing;
        }
        return IMD_OK;
    }
    for (size_t r = 0; r < t->nrows; r++) {
        int miss;
        imd_status s = imd_cell_double(imd_table_cell(t, r, col), t->in.name, t->line[r],
                                       t->in.cols[col], &out[r], &miss, err);
        if (s)
            return s;
        *missing += (size_t)miss;
    }
    return IMD_OK;
}

/* Times that are not uniform (row `drift` is the first off the line from the first
 * time to the last by more than tol): the row where the step breaks, against the
 * record's step (the median step, which a few missing or extra rows do not move),
 * and how.  Where no single step breaks (a slow drift, a row a little off), row
 * `drift`, `off` s from the line. */
static imd_status off_step(const imd_table *t, const double *times, size_t drift, double off,
                           double tol, imd_err *err)
{
    size_t n = t->nrows - 1;
    double *d = malloc(n * sizeof *d);
    if (!d)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    for (size_t r = 0; r < n; r++)
        d[r] = times[r + 1] - times[r];
    double hi = gsl_stats_select(d, 1, n, n / 2);
    double med = n % 2 ? hi : gsl_stats_select(d, 1, n, n / 2 - 1) / 2 + hi / 2;
    free(d);
    /* each step holds the rounding of two times: twice the tolerance of one */
    size_t r = 1;
    while (r < t->nrows && fabs(times[r] - times[r - 1] - med) <= 2 * tol)
        r++;
    /* the steps to 7 digits, enough for a tolerance of a millionth: the differences of
     * decimal times hold the times' rounding (0.30000000000000004 - 0.2) */
    char a[32], b[32], c[32], m[32];
    snprintf(m, sizeof m, "%.7g", med);
    if (r == t->nrows) {
        imd_format_double(a, sizeof a, times[drift]);
        return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[drift],
                           "t_s %s is off the uniform step of %s s by %.3g s (more than a "
                           "millionth of a step)",
                           a, m, fabs(off));
    }
    double gap = times[r] - times[r - 1], k = round(gap / med);
    imd_format_double(a, sizeof a, times[r]);
    imd_format_double(b, sizeof b, times[r - 1]);
    snprintf(c, sizeof c, "%.7g", gap);
    if (k >= 2 && k <= 1e9 && fabs(gap - k * med) <= 2 * tol) {
        char rows[48] = "a row is";
        if (k > 2)
            snprintf(rows, sizeof rows, "%.0f rows are", k - 1);
        return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                           "t_s %s is off the uniform step of %s s: %s missing between t_s %s and %s",
                           a, m, rows, b, a);
    }
    return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                       "t_s %s is off the uniform step of %s s: a step of %s s after t_s %s", a,
                       m, c, b);
}

imd_status imd_table_times(const imd_table *t, double *times, double *rate, imd_err *err)
{
    int c = imd_in_col(&t->in, "t_s");
    if (c < 0)
        return imd_err_set(err, IMD_EINPUT, t->in.name, 0, "no column 't_s'");
    if (t->nrows < 2)
        return imd_err_set(err, IMD_EINPUT, t->in.name, 0, "%zu data rows: too few to analyse",
                           t->nrows);
    size_t missing;
    imd_status s = imd_table_numbers(t, (size_t)c, times, &missing, err);
    if (s)
        return s;
    char a[32], b[32];
    for (size_t r = 0; r < t->nrows; r++) { /* order first: its message is the clearer */
        if (isnan(times[r]))
            return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r], "t_s is missing");
        if (r && !(times[r] > times[r - 1])) {
            imd_format_double(a, sizeof a, times[r]);
            imd_format_double(b, sizeof b, times[r - 1]);
            return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                               "t_s %s does not follow %s: times must increase", a, b);
        }
    }
    double step = (times[t->nrows - 1] - times[0]) / (double)(t->nrows - 1);
    /* a millionth of a step, and the rounding of decimal times far from 0 (1e9 + 0.1 k) */
    double tol = 1e-6 * step + 4 * DBL_EPSILON * fmax(fabs(times[0]), fabs(times[t->nrows - 1]));
    for (size_t r = 0; r < t->nrows; r++) {
        double off = times[r] - (times[0] + (double)r * step);
        if (fabs(off) > tol)
            return off_step(t, times, r, off, tol, err);
    }
    *rate = 1 / step;
    if (!isfinite(*rate) || step < DBL_MIN) { /* a denormal step: no rate, no frequencies */
        imd_format_double(b, sizeof b, step);
        return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[1],
                           "t_s steps by %s s: too small a step for a rate", b);
    }
    /* decode's figure, a plain decimal (or the stream is refused, with its line) */
    double r;
    long line;
    if (imd_in_meta_double(&t->in, "rate_hz", &r, &line, err))
        return err->status;
    if (line && r > 0 && fabs(r - *rate) <= 1e-6 * r)
        *rate = r; /* the exact figure, where the times agree with it */
    return IMD_OK;
}
