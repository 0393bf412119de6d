#include "imd_curve.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "imd_stream.h"

typedef struct point {
    double in, out;
    long line; /* where it was read, for messages */
} point;

static int by_input(const void *a, const void *b)
{
    const point *x = a, *y = b;
    return x->in < y->in ? -1 : x->in > y->in;
}

static void branch_free(imd_branch *b)
{
    if (b->inverse)
        gsl_interp_free(b->inverse);
    free(b->in);
    free(b->out);
    free(b->out_sorted);
    free(b->in_by_out);
    free(b->coef);
    free(b->cell);
    memset(b, 0, sizeof *b);
}

/* Steffen's monotone cubic (A&A 239, 443, 1990): the slope at each inner
 * node is eq. 11's, (sign s[i-1] + sign s[i]) min(|s[i-1]|, |s[i]|, |p[i]|/2)
 * with p[i] eq. 8's; at the two ends the secant's ("the simplest
 * possibility", Sec. 2.2); then eqs 2-5 give each interval's cubic.  The
 * arithmetic is GSL's gsl_interp_steffen's, step for step, so that the values
 * are the same to the bit (test_curve checks every converter code against
 * GSL): calib's inversion stays what it was, only faster.  Two nodes: GSL's
 * straight line. */
static void steffen_coefficients(imd_branch *b)
{
    const double *x = b->out_sorted, *y = b->in_by_out;
    size_t n = b->n;
    double *c = b->coef;
    if (n < 3) {
        c[0] = 0, c[1] = 0, c[2] = 0, c[3] = y[0]; /* (linear: see branch_eval) */
        return;
    }
    /* the slopes go in c[4 i + 2] */
    c[2] = (y[1] - y[0]) / (x[1] - x[0]);
    for (size_t i = 1; i + 1 < n; i++) {
        double h = x[i + 1] - x[i], h0 = x[i] - x[i - 1];
        double si = (y[i + 1] - y[i]) / h, s0 = (y[i] - y[i - 1]) / h0;
        double pi = (s0 * h + si * h0) / (h0 + h);
        double least = fabs(si) < 0.5 * fabs(pi) ? fabs(si) : 0.5 * fabs(pi);
        least = fabs(s0) < least ? fabs(s0) : least;
        c[4 * i + 2] = ((s0 < 0 ? -1.0 : 1.0) + (si < 0 ? -1.0 : 1.0)) * least;
    }
    double last = (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]);
    for (size_t i = 0; i + 1 < n; i++) {
        double h = x[i + 1] - x[i], si = (y[i + 1] - y[i]) / h;
        double y0 = c[4 * i + 2], y1 = i + 2 < n ? c[4 * (i + 1) + 2] : last;
        c[4 * i + 0] = (y0 + y1 - 2 * si) / h / h;
        c[4 * i + 1] = (3 * si - 2 * y0 - y1) / h;
        c[4 * i + 3] = y[i];
    }
}

/* The interval of `out`: the last node not above it (the one GSL's bisection
 * finds).  The output range is cut into cells; a cell's entry is the last
 * node of an earlier cell (such a node lies below any output in the cell, the
 * cell index being monotone in the output), so that only the nodes within
 * the cell are left to compare. */
static inline size_t cell_of(const imd_branch *b, double out)
{
    double u = (out - b->out_lo) * b->cell_scale;
    long c = u > 0 ? (long)u : 0; /* (a signed conversion is one instruction) */
    return (size_t)c < b->ncell ? (size_t)c : b->ncell - 1;
}

static inline size_t branch_interval(const imd_branch *b, double out)
{
    size_t i = b->cell[cell_of(b, out)];
    while (i + 2 < b->n && out >= b->out_sorted[i + 1])
        i++;
    return i;
}

/* The branch's input at `out`, which lies in its range. */
static inline double branch_eval(const imd_branch *b, double out)
{
    size_t i = branch_interval(b, out);
    const double *x = b->out_sorted, *y = b->in_by_out;
    if (b->n < 3) /* GSL's linear interpolation */
        return y[i] + (out - x[i]) / (x[i + 1] - x[i]) * (y[i + 1] - y[i]);
    const double *c = b->coef + 4 * i;
    double d = out - x[i];
    return c[3] + d * (c[2] + d * (c[1] + d * c[0]));
}

void imd_curve_free(imd_curve *c)
{
    branch_free(&c->branch[0]);
    branch_free(&c->branch[1]);
}

static inline size_t cell_of(const imd_branch *b, double out);
static void steffen_coefficients(imd_branch *b);

/* Sort, merge the readings of one level taken twice, check monotony, and
 * build the interpolants. */
static imd_status branch_build(imd_branch *b, point *p, size_t n, double merge, int *slope,
                               const char *path, const char *which, int *merged, imd_err *err)
{
    if (n < 2) /* (and qsort may not be given a null array) */
        return imd_err_set(err, IMD_EINPUT, path, 0, "the %s branch has fewer than 2 points",
                           which);
    qsort(p, n, sizeof *p, by_input);
    size_t m = 0;
    for (size_t i = 0; i < n;) {
        size_t j = i + 1;
        double in = p[i].in, out = p[i].out;
        while (j < n && p[j].in - p[i].in < merge) {
            in += p[j].in;
            out += p[j].out;
            j++;
        }
        if (j - i > 1)
            (*merged)++;
        p[m] = (point){in / (double)(j - i), out / (double)(j - i), p[i].line};
        m++;
        i = j;
    }
    if (m < 2)
        return imd_err_set(err, IMD_EINPUT, path, 0, "the %s branch has fewer than 2 points",
                           which);
    int s = p[m - 1].out > p[0].out ? 1 : -1;
    for (size_t i = 1; i < m; i++)
        if ((p[i].out - p[i - 1].out) * s <= 0 || p[i].in == p[i - 1].in)
            return imd_err_set(err, IMD_EINPUT, path, p[i].line,
                               "the %s branch is not strictly monotone here", which);
    if (*slope && *slope != s)
        return imd_err_set(err, IMD_EINPUT, path, 0,
                           "the rising and falling branches slope opposite ways");
    *slope = s;
    b->n = m;
    b->in = malloc(m * sizeof *b->in);
    b->out = malloc(m * sizeof *b->out);
    b->out_sorted = malloc(m * sizeof *b->out);
    b->in_by_out = malloc(m * sizeof *b->in);
    const gsl_interp_type *type = m >= 3 ? gsl_interp_steffen : gsl_interp_linear;
    b->inverse = gsl_interp_alloc(type, m);
    if (!b->in || !b->out || !b->out_sorted || !b->in_by_out || !b->inverse)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    for (size_t i = 0; i < m; i++) {
        b->in[i] = p[i].in;
        b->out[i] = p[i].out;
        size_t k = s > 0 ? i : m - 1 - i;
        b->out_sorted[k] = p[i].out;
        b->in_by_out[k] = p[i].in;
    }
    if (gsl_interp_init(b->inverse, b->out_sorted, b->in_by_out, m) != GSL_SUCCESS)
        return imd_err_set(err, IMD_EINPUT, path, 0, "the %s branch cannot be interpolated",
                           which);
    b->in_lo = b->in[0];
    b->in_hi = b->in[m - 1];
    b->out_lo = b->out_sorted[0];
    b->out_hi = b->out_sorted[m - 1];
    /* the interval table: 8 cells a node, each with the last node not above its start */
    b->ncell = 8 * m;
    b->coef = malloc(4 * m * sizeof *b->coef);
    b->cell = malloc(b->ncell * sizeof *b->cell);
    if (!b->coef || !b->cell)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    b->cell_scale = (double)b->ncell / (b->out_hi - b->out_lo);
    for (size_t c = 0, i = 0; c < b->ncell; c++) {
        while (i + 2 < m && cell_of(b, b->out_sorted[i + 1]) < c)
            i++;
        b->cell[c] = i;
    }
    steffen_coefficients(b);
    return IMD_OK;
}

static int push_point(point **p, size_t *n, size_t *cap, point x)
{
    if (*n == *cap) {
        *cap = *cap ? 2 * *cap : 64;
        point *g = realloc(*p, *cap * sizeof *g);
        if (!g)
            return -1;
        *p = g;
    }
    (*p)[(*n)++] = x;
    return 0;
}

static int by_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* The median of the nonzero steps of the input (0 when there is none; -1
 * when out of memory).  qsort: a file of 100,000 rows took 10 s of CPU with
 * the insertion sort that was here. */
static double median_step(const point *p, size_t n)
{
    if (n < 2)
        return 0;
    double *d = malloc(n * sizeof *d);
    if (!d)
        return -1;
    size_t m = 0;
    for (size_t i = 1; i < n; i++)
        if (p[i].in != p[i - 1].in)
            d[m++] = fabs(p[i].in - p[i - 1].in);
    double med = 0;
    if (m) {
        qsort(d, m, sizeof *d, by_double);
        med = d[m / 2];
    }
    free(d);
    return med;
}

imd_status imd_curve_read(imd_curve *c, const char *path, imd_err *err)
{
    memset(c, 0, sizeof *c);
    snprintf(c->path, sizeof c->path, "%s", path);
    imd_in in;
    imd_status s = imd_in_open(&in, path, err);
    if (s)
        return s;
    point *rows = NULL, *br[2] = {NULL, NULL};
    size_t nrows = 0, caprows = 0, nb[2] = {0, 0}, capb[2] = {0, 0};
    int loop = in.ncols == 3 && strcmp(in.cols[0], "step") == 0;
    int branches = in.ncols == 3 && strncmp(in.cols[1], "output_rising_", 14) == 0 &&
                   strncmp(in.cols[2], "output_falling_", 15) == 0;
    if (!loop && !branches) {
        s = imd_err_set(err, IMD_EINPUT, path, in.row_line,
                        "header: want step,INPUT,OUTPUT or INPUT,output_rising_U,output_falling_U");
        goto done;
    }
    int row;
    while ((row = imd_in_row(&in, err)) > 0) {
        double v[3];
        int missing[3];
        for (int k = 0; k < 3; k++)
            if ((s = imd_in_double(&in, (size_t)k, &v[k], &missing[k], err)) != IMD_OK)
                goto done;
        if (loop) {
            if (missing[1] || missing[2])
                continue; /* an unreadable reading is left out */
            if (push_point(&rows, &nrows, &caprows, (point){v[1], v[2], in.row_line}))
                goto oom;
        } else {
            if (missing[0]) {
                s = imd_err_set(err, IMD_EINPUT, path, in.row_line, "the input is missing");
                goto done;
            }
            for (int d = 0; d < 2; d++) /* column 1 rising, column 2 falling */
                if (!missing[1 + d] && push_point(&br[1 - d], &nb[1 - d], &capb[1 - d],
                                                  (point){v[0], v[1 + d], in.row_line}))
                    goto oom;
        }
    }
    if (row < 0) {
        s = err->status;
        goto done;
    }
    double merge = 0;
    if (loop) {
        /* a point joins each branch whose direction leads into it or out of it */
        for (size_t i = 0; i < nrows; i++) {
            int into = i > 0 ? (rows[i].in > rows[i - 1].in) - (rows[i].in < rows[i - 1].in) : 0;
            int outof = i + 1 < nrows ? (rows[i + 1].in > rows[i].in) - (rows[i + 1].in < rows[i].in) : 0;
            for (int d = 0; d < 2; d++) {
                int want = d == IMD_RISING ? 1 : -1;
                if ((into == want || outof == want) &&
                    push_point(&br[d], &nb[d], &capb[d], rows[i]))
                    goto oom;
            }
        }
        merge = median_step(rows, nrows);
        if (merge < 0)
            goto oom;
        merge *= 0.1;
    }
    static const char *const names[2] = {"falling", "rising"};
    for (int d = 0; d < 2; d++)
        if ((s = branch_build(&c->branch[d], br[d], nb[d], merge, &c->slope, path, names[d],
                              &c->merged, err)) != IMD_OK)
            goto done;
    s = IMD_OK;
    goto done;
oom:
    s = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
done:
    free(rows);
    free(br[0]);
    free(br[1]);
    imd_in_close(&in);
    if (s)
        imd_curve_free(c);
    return s;
}

int imd_branch_input(const imd_branch *b, double out, double *in)
{
    if (!(out >= b->out_lo && out <= b->out_hi)) {
        *in = NAN;
        return 1;
    }
    *in = branch_eval(b, out);
    return 0;
}

int imd_branch_output(const imd_branch *b, double in, double *out)
{
    *out = NAN;
    if (!(in >= b->in_lo && in <= b->in_hi))
        return 1;
    /* bracket by the nodes (input(output) is monotone: so are its node values) */
    size_t lo = 0, hi = b->n - 1;
    int up = b->in_by_out[hi] > b->in_by_out[0];
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if ((b->in_by_out[mid] <= in) == up)
            lo = mid;
        else
            hi = mid;
    }
    double a = b->out_sorted[lo], z = b->out_sorted[hi];
    for (int k = 0; k < 200 && z - a > 1e-15 * (fabs(a) + fabs(z)); k++) {
        double mid = 0.5 * (a + z), x = branch_eval(b, mid);
        if ((x <= in) == up)
            a = mid;
        else
            z = mid;
    }
    *out = 0.5 * (a + z);
    return 0;
}

void imd_hysteresis_init(imd_hysteresis *h)
{
    h->direction = -1;
    h->have_previous = 0;
    h->previous = 0;
}

int imd_curve_input(const imd_curve *c, imd_hysteresis *h, double out, double *in)
{
    if (h->have_previous && out != h->previous)
        h->direction = (out - h->previous) * c->slope > 0 ? IMD_RISING : IMD_FALLING;
    h->previous = out;
    h->have_previous = 1;
    if (h->direction >= 0)
        return imd_branch_input(&c->branch[h->direction], out, in);
    double a, b;
    int ra = imd_branch_input(&c->branch[IMD_RISING], out, &a);
    int rb = imd_branch_input(&c->branch[IMD_FALLING], out, &b);
    *in = ra || rb ? NAN : 0.5 * (a + b);
    return ra || rb;
}

int imd_curve_output(const imd_curve *c, int *direction, double previous_in, double in,
                     double *out)
{
    if (in != previous_in)
        *direction = in > previous_in ? IMD_RISING : IMD_FALLING;
    if (*direction < 0) {
        double a, b;
        int ra = imd_branch_output(&c->branch[IMD_RISING], in, &a);
        int rb = imd_branch_output(&c->branch[IMD_FALLING], in, &b);
        *out = ra || rb ? NAN : 0.5 * (a + b);
        return ra || rb;
    }
    return imd_branch_output(&c->branch[*direction], in, out);
}

