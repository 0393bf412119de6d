#include "imd_table.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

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
    int row;
    while ((row = imd_in_row(&t->in, err)) > 0) {
        if (grow((void **)&t->cell, &t->cap_cells, (t->nrows + 1) * nc, sizeof *t->cell) ||
            grow((void **)&t->line, &t->cap_lines, t->nrows + 1, sizeof *t->line))
            goto oom;
        for (size_t c = 0; c < nc; c++) {
            size_t len = strlen(t->in.fields[c]) + 1;
            if (grow((void **)&t->arena, &t->arena_cap, t->arena_len + len, 1))
                goto oom;
            memcpy(t->arena + t->arena_len, t->in.fields[c], len);
            t->cell[t->nrows * nc + c] = t->arena_len;
            t->arena_len += len;
        }
        t->line[t->nrows++] = t->in.row_line;
    }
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
    free(t->line);
    memset(t, 0, sizeof *t);
}

void imd_table_drop_cells(imd_table *t)
{
    free(t->arena);
    free(t->cell);
    t->arena = NULL;
    t->cell = NULL;
    t->arena_len = t->arena_cap = t->cap_cells = 0;
}

const char *imd_table_cell(const imd_table *t, size_t row, size_t col)
{
    return t->arena + t->cell[row * t->in.ncols + col];
}

imd_status imd_table_numbers(const imd_table *t, size_t col, double *out, size_t *missing,
                             imd_err *err)
{
    *missing = 0;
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
    for (size_t r = 0; r < t->nrows; r++)
        if (fabs(times[r] - (times[0] + (double)r * step)) > tol) {
            imd_format_double(a, sizeof a, times[r]);
            imd_format_double(b, sizeof b, step);
            return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                               "t_s %s is off the uniform step of %s s", a, b);
        }
    *rate = 1 / step;
    if (!isfinite(*rate) || step < DBL_MIN) { /* a denormal step: no rate, no frequencies */
        imd_format_double(b, sizeof b, step);
        return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[1],
                           "t_s steps by %s s: too small a step for a rate", b);
    }
    const char *meta = imd_in_meta(&t->in, "rate_hz");
    if (meta) {
        double r = strtod(meta, NULL);
        if (r > 0 && fabs(r - *rate) <= 1e-6 * r)
            *rate = r; /* the exact figure, where the times agree with it */
    }
    return IMD_OK;
}
