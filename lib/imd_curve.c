#include "imd_curve.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_statistics_double.h>

#include "imd_steffen.h"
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

/* Steffen's monotone cubic (imd_steffen: GSL's gsl_interp_steffen, step for
 * step, so that the values are the same to the bit; test_curve checks every
 * converter code against GSL): calib's inversion stays what it was, only
 * faster.  Two nodes: GSL's straight line. */
static void steffen_coefficients(imd_branch *b)
{
    if (b->n < 3) {
        double *c = b->coef;
        c[0] = 0, c[1] = 0, c[2] = 0, c[3] = b->in_by_out[0]; /* (linear: see branch_eval) */
        return;
    }
    imd_steffen_coef(b->out_sorted, b->in_by_out, b->n, b->coef);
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
    return imd_steffen_eval(b->coef + 4 * i, out - x[i]);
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

/* The median of the nonzero steps of the input (0 when there is none; -1
 * when out of memory), by GSL's selection: a file of 100,000 rows took 10 s
 * of CPU with the insertion sort that was here. */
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
    if (m)
        med = gsl_stats_select(d, 1, m, m / 2);
    free(d);
    return med;
}

imd_status imd_curve_read(imd_curve *c, const char *path, imd_err *err)
{
    IMD_ERR_NONNULL(err);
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

/* ---- a series: the branch of each reading ------------------------------------------------- */

/* The turning-point rule's constants (docs/calib.md argues them). */
enum {
    NOISE_AHEAD = 64,   /* readings the noise estimate sees beyond the one judged */
    NOISE_SPAN = IMD_SERIES_ORDERS + 2, /* values of m for a difference of order 8 */
    PLACE_BACK = 16,    /* how far back along m's plateau a turn may lie */
    PLACE_REACH = 3,    /* the candidates' reach either side of m's extreme */
    PLACE_MARGIN = 4,   /* readings either side of the candidates that judge them */
    SETTLE = PLACE_REACH + PLACE_MARGIN,
    HIDDEN_LEAST = 4,   /* readings a segment needs to be judged hidden by the noise */
    STILL_LEAST = 8,    /* readings it needs to be judged still (still_step(): two sides
                           and a line to tell from them) */
    PLACE_MAX = PLACE_BACK + 2 * PLACE_REACH + 2 * PLACE_MARGIN + 3,
    /* the chain over the hidden readings (chain_block()): its blocks, the
     * readings of its span before a block, the span, the level's half width,
     * and the hidden readings (and pairs of them) its moments need */
    CHAIN_BLOCK = 384,
    CHAIN_BEFORE = 128,
    CHAIN_SPAN = 640,
    CHAIN_LEVEL = 30,
    CHAIN_MOMENTS = 5,
    /* the least window: the span's readings from a block's first on, twice
     * over, so that they are judged and their segments closed (hidden or
     * not) whatever the window beyond it, but for a plateau of hundreds of
     * readings */
    WINDOW_LEAST = 2 * (CHAIN_SPAN - CHAIN_BEFORE)
};
static const double CHAIN_SIGMAS = 1.25, CHAIN_RHO_LEAST = 0.01, CHAIN_MISFIT = 0.15,
                    CHAIN_BEYOND = 3, CHAIN_LOG_MOST = 50;
/* A reading whose neighbours leave its branch in doubt (a chance within CHAIN_DOUBT of a
 * half) takes its own reading too where its loop is wider than CHAIN_OWN_SIGMAS times the
 * noise of m as the zigzag estimates it, no less than the quantisation (place_sigma(): from
 * m's differences, which a branch's changes inflate; the chain's own estimate, from its
 * moments, can fall short of the noise where its level follows the branch's runs): there
 * its own noise could choose the wrong branch only by an excursion of half the loop, 2.5 of
 * those sigma at a chance of a half (less where the neighbours lean the wrong way). */
static const double CHAIN_DOUBT = 0.4, CHAIN_OWN_SIGMAS = 5;
/* Where the chain does not hold, a swing shows in z's autocovariance over
 * lags of SWING_LAG_LEAST to SWING_LAG_MOST readings: a peak of SWING_RHO of
 * z's variance or more, its period the first lag within SWING_NEAR_PEAK of
 * it, after a negative one; not where z's variance is more than
 * SWING_NOISE_MOST squared half loops (swing_period()).  Its steps against
 * the branch are those beyond SWING_TOL converter steps (swing_branches()). */
enum { SWING_LAG_LEAST = 3, SWING_LAG_MOST = 12 };
static const double SWING_RHO = 0.4, SWING_NEAR_PEAK = 0.8, SWING_TOL = 0.6,
                    SWING_NOISE_MOST = 10;
/* A turn is m back from its running extreme by tau: 6 sigma of the noise, or
 * less, to 4 sigma, where 0.8 of the loop's width is less (a turn the input
 * makes within the noise still moves m by the loop's width: it must be seen);
 * never less than two converter steps, or 0.8 of the loop where that is
 * less, down to 1.25 steps (TAU_STEPS_LEAST: one step is a flicker of the
 * quantisation).  A step against the branch is one beyond half a step and 1
 * sigma. */
static const double TURN_SIGMAS = 6, TURN_SIGMAS_LEAST = 4, TURN_LOOP = 0.8, STEP_SIGMAS = 1,
                    TAU_STEPS_LEAST = 1.25;
/* The placement's smoothness follows the swing where the inputs' third
 * differences are more than SWING_NOISE times the noise's (place()). */
static const double SWING_NOISE = 2;
/* A still segment's loop is wider than STILL_CODES converter steps: a narrower one's
 * step is also what a slow input crossing a code or two takes. */
static const double STILL_CODES = 3;
/* Where no swing shows, the placement fits a quadratic through the
 * neighbourhood when its least cost is within FIT_NOISE times what the noise
 * alone leaves (place_fit()); it needs FIT_LEAST readings. */
static const double FIT_NOISE = 5;
enum { FIT_LEAST = 6 };

imd_status imd_series_init(imd_series *s, const imd_curve *c, imd_direction_rule rule,
                           size_t window, double step_out, imd_err *err)
{
    memset(s, 0, sizeof *s);
    s->curve = c;
    s->rule = rule;
    imd_hysteresis_init(&s->seed);
    size_t w = 1;
    if (rule == IMD_DIRECTION_TURNS)
        while (w < window || w < WINDOW_LEAST)
            w *= 2;
    s->window = w;
    s->ring = rule == IMD_DIRECTION_TURNS ? 2 * w : w;
    size_t nslots = s->ring;
    s->out = malloc(nslots * sizeof *s->out);
    s->r = malloc(nslots * sizeof *s->r);
    s->f = malloc(nslots * sizeof *s->f);
    s->rising = malloc(nslots * sizeof *s->rising);
    s->branch = malloc(nslots);
    s->blind = calloc(nslots, 1);
    /* (the seed's rule inverts on one branch as it goes: it keeps no memo) */
    int memo = rule == IMD_DIRECTION_TURNS;
    s->memo = memo ? malloc(IMD_SERIES_MEMO_SLOTS * sizeof *s->memo) : NULL;
    /* every slot empty: NAN's bits, and the inputs that inverting NAN gives */
    const double none = NAN;
    for (size_t m = 0; s->memo && m < IMD_SERIES_MEMO_SLOTS; m++) {
        memcpy(&s->memo[m].bits, &none, sizeof none);
        s->memo[m].r = s->memo[m].f = NAN;
    }
    if (!s->out || !s->r || !s->f || !s->rising || !s->branch || !s->blind ||
        (memo && !s->memo)) {
        imd_series_free(s);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    s->direction = -1;
    s->pending = -1;
    /* a converter step in input units, by the curve's mean slope */
    const imd_branch *b = &c->branch[IMD_RISING];
    s->step_in = fabs(step_out) * (b->in_hi - b->in_lo) / (b->out_hi - b->out_lo);
    for (int n = 0; n < IMD_SERIES_ORDERS; n++)
        s->spread[n] = s->step_in;
    return IMD_OK;
}

void imd_series_free(imd_series *s)
{
    free(s->out);
    free(s->r);
    free(s->f);
    free(s->rising);
    free(s->branch);
    free(s->blind);
    free(s->memo);
    memset(s, 0, sizeof *s);
}

static size_t slot(const imd_series *s, uint64_t k)
{
    return (size_t)(k & (s->ring - 1));
}

static double midpoint(const imd_series *s, uint64_t k)
{
    return 0.5 * (s->r[slot(s, k)] + s->f[slot(s, k)]);
}

/* Readings [from, to) take the branch `direction` (IMD_RISING, IMD_FALLING, -1: none).  (The
 * array and the mask in locals: a store through a char may alias *s, and would make the
 * loop reload both.) */
static void branch_fill(imd_series *s, uint64_t from, uint64_t to, int direction)
{
    signed char *branch = s->branch;
    const uint64_t mask = s->ring - 1;
    for (uint64_t i = from; i < to; i++)
        branch[i & mask] = (signed char)direction;
}

static void noise_sigma(imd_series *s)
{
    /* 1 / (0.67449 sqrt(C(2n, n))), n = 2..8: the median of |N(0, 1)| is 0.67449 */
    static const double per[IMD_SERIES_ORDERS] = {
        0.60526982114284, 0.33151993441705, 0.17720485878205, 0.093395161033297,
        0.048774032130844, 0.025307602591456, 0.013068789782553};
    double best = INFINITY;
    for (int o = 0; o < IMD_SERIES_ORDERS; o++)
        if (s->spread[o] * per[o] < best)
            best = s->spread[o] * per[o];
    s->sigma = best;
}

/* The trackers start from the exact medians over the first readings (those
 * of m that are there), so that the first turns are judged with a good
 * estimate already. */
static void noise_start(imd_series *s, uint64_t upto)
{
    double m[NOISE_AHEAD + 1], d[NOISE_AHEAD + 1];
    int n = 0;
    for (uint64_t k = 0; k < upto && n < NOISE_AHEAD + 1; k++) {
        double v = midpoint(s, k);
        if (!isnan(v))
            m[n++] = v;
    }
    for (int o = 0; o < IMD_SERIES_ORDERS; o++) {
        int order = o + 2, nd = n - order;
        if (nd < 5)
            continue;
        for (int i = 0; i < nd; i++) {
            /* the binomial difference of this order ending at reading i + order */
            double sum = 0, c = 1;
            for (int j = 0; j <= order; j++) {
                sum += (j % 2 ? -c : c) * m[i + order - j];
                c = c * (order - j) / (j + 1);
            }
            d[i] = fabs(sum);
        }
        double med = gsl_stats_select(d, 1, (size_t)nd, (size_t)nd / 2);
        s->spread[o] = med > 1e-3 * s->step_in ? med : 1e-3 * s->step_in;
    }
    noise_sigma(s);
}

/* The noise of m (input units, quantisation included): white noise has the
 * same spread in every order of differences once each is divided by the
 * root of its coefficients' sum of squares, C(2n, n); the input's own change
 * (and the branch jumps) spread the low orders, a fast input the high ones
 * less than it spreads them: the least of the orders' medians of |difference|
 * is the estimate.  Each median is tracked as the readings come (every
 * eighth value of m, a step of 5% up or down), so that memory stays flat. */
static void noise_update(imd_series *s, double m)
{
    s->mh[s->nm & 15] = m;
    if ((++s->nm & 7) || s->nm < NOISE_SPAN)
        return;
    /* the differences of order 2 to 8 ending at this value (the binomial
     * coefficients with alternating signs), v0 the newest */
    const double *h = s->mh;
    uint64_t e = s->nm - 1;
    double v0 = h[e & 15], v1 = h[(e - 1) & 15], v2 = h[(e - 2) & 15], v3 = h[(e - 3) & 15],
           v4 = h[(e - 4) & 15], v5 = h[(e - 5) & 15], v6 = h[(e - 6) & 15],
           v7 = h[(e - 7) & 15], v8 = h[(e - 8) & 15];
    double d[IMD_SERIES_ORDERS] = {
        v0 - 2 * v1 + v2,
        v0 - 3 * v1 + 3 * v2 - v3,
        v0 - 4 * v1 + 6 * v2 - 4 * v3 + v4,
        v0 - 5 * v1 + 10 * v2 - 10 * v3 + 5 * v4 - v5,
        v0 - 6 * v1 + 15 * v2 - 20 * v3 + 15 * v4 - 6 * v5 + v6,
        v0 - 7 * v1 + 21 * v2 - 35 * v3 + 35 * v4 - 21 * v5 + 7 * v6 - v7,
        v0 - 8 * v1 + 28 * v2 - 56 * v3 + 70 * v4 - 56 * v5 + 28 * v6 - 8 * v7 + v8};
    double least = 1e-3 * s->step_in;
    for (int o = 0; o < IMD_SERIES_ORDERS; o++) {
        double *sp = &s->spread[o];
        /* (both steps worked out, then one taken: the test is a coin toss by
         * design, and a branch on it mispredicts half the time) */
        double step[2] = {*sp / 1.05, *sp * 1.05};
        *sp = step[fabs(d[o]) > *sp];
        if (*sp < least)
            *sp = least;
    }
    noise_sigma(s);
}

/* Where a turn into `direction` near reading j (m's extreme) lies: the
 * reading p from which the new branch holds.  After the change of branch, m
 * sits near its extreme; before it, about a loop's width short of it: the
 * candidates are the readings of that plateau and a few beyond j.  Each
 * candidate gives the inputs read, x(p): the old branch before p, the new one
 * from p.  A wrong p leaves a step of the loop's width in x(p), which shows
 * in four third differences, where a turn's curvature shows in none; and it
 * may leave steps against the branch (the input falling on the rising
 * branch).  The cost of a candidate: the sum of squared third differences of
 * x(p) over the neighbourhood, plus 100 times the squared steps against the
 * branch beyond the noise.  With `none`, p = k + 1 (no turn) is a candidate.
 * Where no swing shows and a quadratic fits the neighbourhood within the
 * noise, the residual from it replaces the third differences (place_fit()):
 * it weighs every reading, where four third differences see a wrong p's step
 * through the few readings next to it, which an input nearly still within
 * noise of its own can mimic or hide.
 *
 * A third difference passes a swing of angular frequency w (radians a
 * reading) as (2 sin(w/2))^3: little for a slow swing, but for one that turns
 * every three readings (w near 1) as much as the swing itself, many times
 * the loop's width, and the step of a wrong p is lost in it.  Where the
 * swing shows in the third differences of m (their median over SWING_NOISE
 * times what the noise alone gives), the difference is
 * (1 - z^-1)(1 - 2 cos w z^-1 + z^-2), which passes no constant and no swing
 * at w, with w = pi over the readings between turns (a half period):
 * a = 1 + 2 cos w in place of 3, and the third difference itself as w goes
 * to 0. */
/* A step from `before` to `now` against the branch of sign sgn (+1 rising) beyond the
 * noise's tol, squared, 100 times (place() and swing_branches() alike); place_against:
 * reading q's. */
static inline double step_against(double sgn, double before, double now, double tol)
{
    double back = sgn * (before - now) - tol;
    return back > 0 ? 100 * back * back : 0;
}

static inline double place_against(const double *x, const double *sgn, int q, double tol)
{
    return step_against(sgn[q], x[q - 1], x[q], tol);
}

/* The difference (1 - z^-1)(1 - (a - 1) z^-1 + z^-2) ending at x0, of the inputs x0, x1, x2,
 * x3 (newest first): the third difference where a = 3, the swing's where a = 1 + 2 cos w
 * (place() and swing_branches() alike). */
static inline double swing_difference(double x0, double x1, double x2, double x3, double a)
{
    return x0 - a * (x1 - x2) - x3;
}

/* The cost terms that end at reading q of the neighbourhood: its step
 * against its branch, and the difference ending there (squared). */
static inline double place_term(const double *x, const double *sgn, int q, double tol, double a)
{
    double t = place_against(x, sgn, q, tol);
    if (q >= 3) {
        double d = swing_difference(x[q], x[q - 1], x[q - 2], x[q - 3], a);
        t += d * d;
    }
    return t;
}

/* The quantisation's noise: a converter step over root 12. */
static double quant_sigma(const imd_series *s)
{
    return s->step_in / sqrt(12.0);
}

/* The noise of m, no less than the quantisation's: what the placement's
 * tests take the noise alone to leave. */
static double place_sigma(const imd_series *s)
{
    double q = quant_sigma(s);
    return s->sigma > q ? s->sigma : q;
}

/* The difference's a (above): 3 but where the swing shows. */
static double place_a(const imd_series *s)
{
    /* the median of |N(0, 20 sigma^2)| */
    double sigma = place_sigma(s);
    if (s->gap <= 0 || s->spread[1] <= SWING_NOISE * 0.67449 * sqrt(20.0) * sigma)
        return 3;
    double w = s->gap > 1 ? M_PI / s->gap : M_PI;
    return 1 + 2 * cos(w);
}

/* Of two candidates' costs, the new one is better: less, or equal (a flat
 * stretch, where the data cannot tell) and nearer j. */
static int place_better(double cost, double best_cost, uint64_t p, uint64_t best, uint64_t j)
{
    uint64_t dp = p > j ? p - j : j - p, db = best > j ? best - j : j - best;
    return cost < best_cost * (1 - 1e-9) || (cost <= best_cost * (1 + 1e-9) && dp < db);
}

/* The sums of a least-squares quadratic through (t, d): its residual is
 * sxx less fit(b) (quad_residual). */
typedef struct quad_sums {
    double g[5], b[3], sxx; /* sums of t^0..t^4; of t^0..t^2 d; of d^2 */
} quad_sums;

static inline void quad_add(quad_sums *q, double t, double d)
{
    double t2 = t * t;
    q->g[0] += 1, q->g[1] += t, q->g[2] += t2, q->g[3] += t2 * t, q->g[4] += t2 * t2;
    q->b[0] += d, q->b[1] += t * d, q->b[2] += t2 * d;
    q->sxx += d * d;
}

/* The normal equations' matrix [g0 g1 g2; g1 g2 g3; g2 g3 g4], inverted:
 * its cofactors c (00 01 02 11 12 22) and determinant. */
static void quad_invert(const double *g, double c[6], double *det)
{
    c[0] = g[2] * g[4] - g[3] * g[3], c[1] = g[2] * g[3] - g[1] * g[4];
    c[2] = g[1] * g[3] - g[2] * g[2], c[3] = g[0] * g[4] - g[2] * g[2];
    c[4] = g[1] * g[2] - g[0] * g[3], c[5] = g[0] * g[2] - g[1] * g[1];
    *det = g[0] * c[0] + g[1] * c[1] + g[2] * c[2];
}

static inline double quad_residual(const double c[6], double det, const double *b, double sxx)
{
    return sxx - (c[0] * b[0] * b[0] + c[3] * b[1] * b[1] + c[5] * b[2] * b[2] +
                  2 * (c[1] * b[0] * b[1] + c[2] * b[0] * b[2] + c[4] * b[1] * b[2])) / det;
}

/* The placement by a quadratic (place()): a candidate's cost is the squared
 * residual of x(p) from the least-squares quadratic through the whole
 * neighbourhood, plus its steps against the branch.  The neighbourhood's
 * readings x[0..n) at readings at[], with p = lo; moving p on puts reading
 * u on the old branch (old[u], -nsgn), which changes the sums by that one
 * reading, so each candidate costs a few operations.  Returns the best p,
 * with its cost in *least, or none (*least INFINITY) when the readings no
 * candidate moves (before lo, from hi on) already leave more than `limit`
 * (the residual of their own quadratic, which the whole neighbourhood's can
 * only exceed, and their steps against the branch): the quadratic does not
 * fit there. */
static uint64_t place_fit(const double *x0, const double *old, const double *sgn0,
                          const uint64_t *at, int n, uint64_t lo, uint64_t hi, uint64_t j,
                          double tol, double nsgn, double limit, double *least)
{
    double x[PLACE_MAX], sgn[PLACE_MAX], t[PLACE_MAX];
    /* about the neighbourhood's middle and its first input (the sums' squares
     * stay small beside the residual) */
    double mid = 0.5 * (double)(at[0] + at[n - 1]), ref = x0[0], against = 0, c[6], det;
    quad_sums fixed = {{0}, {0}, 0}, all = fixed;
    *least = INFINITY;
    for (int q = 0; q < n; q++) {
        t[q] = (double)at[q] - mid;
        if (at[q] < lo || at[q] >= hi)
            quad_add(&fixed, t[q], x0[q] - ref);
    }
    /* a bound within rounding of the limit is left to the candidates, whose
     * sums run in another order */
    double bound = 0, over = limit * (1 + 1e-9);
    if (fixed.g[0] > 3) {
        quad_invert(fixed.g, c, &det);
        bound = quad_residual(c, det, fixed.b, fixed.sxx);
        if (bound > over)
            return hi;
    }
    /* their steps against the branch are in every candidate's cost too (the
     * noise's, on a still input); summed only past the residual's test, at
     * which a swing's tries stop */
    for (int q = 1; q < n; q++)
        if (at[q] < lo || at[q - 1] >= hi)
            bound += place_against(x0, sgn0, q, tol);
    if (bound > over)
        return hi;
    for (int q = 0; q < n; q++) {
        x[q] = x0[q], sgn[q] = sgn0[q];
        quad_add(&all, t[q], x[q] - ref);
        if (q > 0)
            against += place_against(x, sgn, q, tol);
    }
    quad_invert(all.g, c, &det);
    uint64_t best = j > hi ? hi : j;
    int u = 0;
    while (u < n && at[u] < lo)
        u++;
    for (uint64_t p = lo; p <= hi; p++) {
        double cost = quad_residual(c, det, all.b, all.sxx) + against;
        if (place_better(cost, *least, p, best, j)) {
            *least = cost < *least ? cost : *least;
            best = p;
        }
        if (u < n && at[u] == p) {
            double dd = old[u] - x[u], d0 = x[u] - ref;
            all.sxx += dd * (dd + 2 * d0);
            all.b[0] += dd, all.b[1] += t[u] * dd, all.b[2] += t[u] * t[u] * dd;
            for (int q = u > 0 ? u : 1; q <= u + 1 && q < n; q++)
                against -= place_against(x, sgn, q, tol);
            x[u] = old[u];
            sgn[u] = -nsgn;
            for (int q = u > 0 ? u : 1; q <= u + 1 && q < n; q++)
                against += place_against(x, sgn, q, tol);
            u++;
        }
    }
    return best;
}

static uint64_t place(const imd_series *s, int direction, uint64_t j, uint64_t k, int none)
{
    uint64_t first = s->turns ? s->seg_k + 1 : s->popped;
    if (first < s->popped)
        first = s->popped;
    if (j < first)
        j = first;
    uint64_t lo = j > first + PLACE_REACH ? j - PLACE_REACH : first;
    double top = midpoint(s, j);
    uint64_t b = j;
    /* (a loop the other way round, the rising branch above, puts m's
     * extreme before the change: no plateau to go back along) */
    int lag = s->r[slot(s, j)] >= s->f[slot(s, j)];
    while (lag && b > first && j - b < PLACE_BACK) {
        size_t i = slot(s, b - 1);
        double m = 0.5 * (s->r[i] + s->f[i]), half = 0.5 * fabs(s->r[i] - s->f[i]);
        if (!isnan(m) && (direction == IMD_FALLING ? m < top - half : m > top + half))
            break;
        b--;
    }
    if (b > first)
        b--;
    if (b < lo)
        lo = b;
    uint64_t hi = j + PLACE_REACH < k ? j + PLACE_REACH : k;
    if (none)
        hi = k + 1;
    /* the neighbourhood: the candidates and PLACE_MARGIN readings either
     * side; only the terms the candidates change are summed (the others add
     * the same to every candidate) */
    uint64_t a = lo > s->popped + PLACE_MARGIN ? lo - PLACE_MARGIN : s->popped;
    uint64_t z = hi + PLACE_MARGIN < k ? hi + PLACE_MARGIN : k;
    double tol = 0.5 * s->step_in + STEP_SIGMAS * s->sigma, da = place_a(s);
    /* the neighbourhood's readings (both branches there), each with its value
     * for p = lo (the new branch from lo on) and, from lo on, the old one */
    double x[PLACE_MAX], old[PLACE_MAX], sgn[PLACE_MAX];
    uint64_t at[PLACE_MAX] = {0};
    int n = 0, first_q = 0;
    const double *nu = direction == IMD_RISING ? s->r : s->f, *ol = direction == IMD_RISING ? s->f : s->r;
    double nsgn = direction == IMD_RISING ? 1 : -1;
    for (uint64_t i = a; i <= z && n < PLACE_MAX; i++) {
        size_t q = slot(s, i);
        if (isnan(s->r[q]) || isnan(s->f[q]))
            continue; /* a gap, or outside a branch */
        if (i >= lo) {
            x[n] = nu[q], sgn[n] = nsgn;
            if (!first_q)
                first_q = n > 0 ? n : 1;
        } else {
            int br = !s->turns ? !direction : s->branch[q];
            x[n] = br == IMD_RISING ? s->r[q] : s->f[q];
            sgn[n] = br == IMD_RISING ? 1 : -1;
        }
        old[n] = ol[q];
        at[n++] = i;
    }
    if (da == 3 && n >= FIT_LEAST) {
        /* the quadratic where it fits the neighbourhood within the noise
         * (n - 3 degrees of freedom) */
        double least, sigma = place_sigma(s), limit = FIT_NOISE * (double)(n - 3) * sigma * sigma;
        uint64_t p = place_fit(x, old, sgn, at, n, lo, hi, j, tol, nsgn, limit, &least);
        if (least <= limit)
            return p;
    }
    double cost = 0, term[PLACE_MAX];
    for (int q = first_q ? first_q : n; q < n; q++)
        cost += term[q] = place_term(x, sgn, q, tol, da);
    uint64_t best = j > hi ? hi : j;
    double best_cost = INFINITY;
    int u = 0;
    while (u < n && at[u] < lo)
        u++;
    for (uint64_t p = lo; p <= hi; p++) {
        if (place_better(cost, best_cost, p, best, j)) {
            best_cost = cost < best_cost ? cost : best_cost;
            best = p;
        }
        /* the next candidate: reading p moves to the old branch, which
         * changes the terms of the four readings from it on */
        if (u < n && at[u] == p) {
            int end = u + 4 < n ? u + 4 : n;
            x[u] = old[u];
            sgn[u] = -nsgn;
            for (int q = u > 0 ? u : 1; q < end; q++) {
                double t = place_term(x, sgn, q, tol, da);
                cost += t - term[q];
                term[q] = t;
            }
            u++;
        }
    }
    return best;
}

/* The threshold of a turn for the noise and a loop's width w: TURN_SIGMAS_LEAST sigma or
 * TURN_LOOP w, the more, but no more than TURN_SIGMAS sigma (before the least in converter
 * steps, which judge() adds). */
static double noise_tau(const imd_series *s, double w)
{
    double tau = TURN_SIGMAS_LEAST * s->sigma > TURN_LOOP * w ? TURN_SIGMAS_LEAST * s->sigma
                                                              : TURN_LOOP * w;
    return TURN_SIGMAS * s->sigma < tau ? TURN_SIGMAS * s->sigma : tau;
}

/* A segment whose input stood still while its branch changed (docs/calib.md,
 * step 7): m steps by about the loop's width and otherwise stays.  On a loop
 * that lags, a change of branch moves m onward, which the zigzag reads as the
 * input's motion: its turn comes only when m steps back, and the readings
 * between are on the wrong branch.  Each of them shows its branch (the step
 * is beyond the noise); the chain reads them (chain_block()).  The step is
 * where m's mean before and after differ the most for their counts (the
 * statistic of a change in the mean, |difference| sqrt(n_before n_after)):
 * still, when that difference is more than the loop less the noise (the
 * change may show half in each of two readings: one reading's step would
 * miss it) and the two means leave less squared residual than a line
 * through the segment does (a swing's ramp, which a step's two means also
 * split, is a line's).  [a, z) is within what the ring keeps (a no earlier
 * than the oldest reading not taken) and holds at least STILL_LEAST readings
 * with a value: segment_verdict() sees to both.  Beyond the step, the input's
 * motion is bounded only by the segment's range (within tau and the loop
 * together): a step with a drift beside it is still here, and the chain,
 * whose level follows a drift, reads it. */
static int still_step(const imd_series *s, uint64_t a, uint64_t z, double loop)
{
    /* the sums of the values' index (n so far: it counts values only), m and their products */
    double sq = 0, sqq = 0, sm = 0, smm = 0, sqm = 0, lo = INFINITY, hi = -INFINITY;
    int n = 0;
    for (uint64_t i = a; i < z; i++) {
        double m = midpoint(s, i);
        if (isnan(m))
            continue;
        sq += n, sqq += (double)n * n, sm += m, smm += m * m, sqm += n * m;
        lo = m < lo ? m : lo, hi = m > hi ? m : hi;
        n++;
    }
    if (!(hi - lo > loop - s->sigma))
        return 0; /* (no two means differ by more than m's range) */
    /* (the statistic squared: the same split) */
    double before = 0, best = 0, rise = 0, sum_before = 0;
    int split = 0, q = 0;
    for (uint64_t i = a; i < z && q < n - 1; i++) {
        double m = midpoint(s, i);
        if (isnan(m))
            continue;
        before += m, q++;
        double d = (sm - before) / (n - q) - before / q;
        double stat = d * d * ((double)q * (n - q));
        if (stat > best)
            best = stat, rise = d, split = q, sum_before = before;
    }
    if (!split || !(fabs(rise) > loop - s->sigma))
        return 0;
    double after = sm - sum_before;
    double two_means = smm - sum_before * sum_before / split - after * after / (n - split);
    double sxx = sqq - sq * sq / n, sxy = sqm - sq * sm / n;
    double line = smm - sm * sm / n - sxy * sxy / sxx;
    return two_means < line;
}

/* The noise hides the loop in a segment when the threshold of a turn is more
 * than the loop's width (a change of branch cannot be told from the noise)
 * and m moved less than both together over the whole segment (the input made
 * no swing of its own there): the input's own noise may be switching the
 * branch from reading to reading, and the turns found there are the noise's.
 * A reading's branch there is a coin toss for any rule: one branch held
 * through the segment would be biased by half the loop's width; the seed's
 * rule, changing branch with every reversal of the output, is as often wrong
 * as right, by the whole width (rms: the width over root 2).  Its readings
 * take the mean of both branches, as the seed's rule does before it knows a
 * direction: half the width off on every reading, and biased neither way
 * (or, where their neighbours tell it, the chain's weights: chain_block()).
 * A still segment (still_step()) is marked the same way: its readings show
 * their branch, but the zigzag's turns there do not.  A segment of fewer than
 * HIDDEN_LEAST readings is too short to judge; straight after a marked one,
 * within the same bounds, it is the noise's flicker (SEGMENT_BRIEF): its turn
 * is not placed either, but its readings are not marked. */
/* (SEGMENT_SWUNG: nothing to mark, its turns its own or too few readings to
 * tell; SEGMENT_UNJUDGED: not judged yet) */
enum { SEGMENT_UNJUDGED = -1, SEGMENT_SWUNG, SEGMENT_STILL, SEGMENT_HIDDEN, SEGMENT_BRIEF };

/* The verdict on the segment [a, z).  With `settling` (the turn that ends it
 * not yet placed), a segment that is not hidden or brief is called swung
 * without the still test, and a range of m no hidden segment has stops the
 * count. */
static int segment_verdict(const imd_series *s, uint64_t a, uint64_t z, int settling)
{
    double lo = INFINITY, hi = -INFINITY, loop = 0;
    /* (hidden needs the loop under tau, which is at most TURN_SIGMAS sigma) */
    double most = settling ? 2 * TURN_SIGMAS * s->sigma : INFINITY;
    long n = 0;
    if (a < s->popped)
        a = s->popped;
    for (uint64_t i = a; i < z; i++) {
        size_t q = slot(s, i);
        double m = 0.5 * (s->r[q] + s->f[q]);
        if (isnan(m))
            continue;
        lo = m < lo ? m : lo;
        hi = m > hi ? m : hi;
        if (hi - lo >= most)
            return SEGMENT_SWUNG;
        loop += fabs(s->r[q] - s->f[q]);
        n++;
    }
    int brief = n < HIDDEN_LEAST;
    if (n == 0 || (brief && !(settling && s->seg_blind)))
        return SEGMENT_SWUNG; /* (too few readings to judge, and not straight after a marked one) */
    loop /= (double)n;
    double tau = noise_tau(s, loop);
    if (!(hi - lo < tau + loop))
        return SEGMENT_SWUNG; /* (the input swung there: the turns are its own) */
    if (tau > loop)
        return brief ? SEGMENT_BRIEF : SEGMENT_HIDDEN;
    return !brief && !settling && n >= STILL_LEAST && loop > STILL_CODES * s->step_in &&
                   still_step(s, a, z, loop)
               ? SEGMENT_STILL
               : SEGMENT_SWUNG;
}

/* Mark [a, z) blind where `verdict` says (judged now where it is SEGMENT_UNJUDGED); 1 if it
 * did. */
static int judge_segment(imd_series *s, uint64_t a, uint64_t z, int verdict)
{
    if (verdict == SEGMENT_UNJUDGED)
        verdict = segment_verdict(s, a, z, 0);
    if (verdict != SEGMENT_STILL && verdict != SEGMENT_HIDDEN)
        return 0;
    unsigned char *blind = s->blind;
    const uint64_t mask = s->ring - 1;
    for (uint64_t i = a > s->popped ? a : s->popped; i < z; i++)
        blind[i & mask] = 1;
    return 1;
}

/* From reading p on (to k) the readings take `direction`; from `from` to p
 * the other one.  p becomes the start of the open segment; the one it ends
 * is judged, or takes `verdict` where it is not SEGMENT_UNJUDGED. */
static void label(imd_series *s, int direction, uint64_t from, uint64_t p, uint64_t k,
                  int verdict)
{
    branch_fill(s, from, p, !direction);
    branch_fill(s, p, k + 1, direction);
    if (s->turns) {
        s->seg_blind = judge_segment(s, s->seg_k, p, verdict);
        /* (a running mean over the last five or so) */
        double g = (double)(p - s->seg_k);
        s->gap = s->gap > 0 ? 0.8 * s->gap + 0.2 * g : g;
    }
    s->seg_k = p;
    s->turns++;
}

/* Place the pending turn. */
static void settle(imd_series *s)
{
    if (s->pending < 0)
        return;
    uint64_t k = s->judged - 1, j = s->pending_j;
    /* a turn that ends a segment the noise hides is the noise's: it is left
     * at m's extreme, unplaced (docs/calib.md, step 5) */
    int verdict = s->turns ? segment_verdict(s, s->seg_k, j, 1) : SEGMENT_SWUNG;
    if (verdict == SEGMENT_SWUNG)
        verdict = SEGMENT_UNJUDGED; /* (judged again once placed: to where its turn is) */
    int unplaced = verdict != SEGMENT_UNJUDGED;
    uint64_t p = unplaced ? j : place(s, s->pending, j, k, 0);
    s->unplaced += (uint64_t)unplaced;
    /* before the first turn every reading led into it; after, the candidates
     * were the old branch's (before j) or provisionally the new one's */
    uint64_t from = !s->turns ? s->popped : p < j ? p : j;
    if (from < s->popped)
        from = s->popped;
    label(s, s->pending, from, p, k, verdict);
    s->pending = -1;
}

/* m turned at reading j, seen at reading k: a turn into `direction`. */
static void turn(imd_series *s, int direction, uint64_t j, uint64_t k)
{
    /* a first turn, not yet placed, followed at once by the opposite one was
     * no turn: it was the jump of a change of branch near the record's start,
     * which moved m onward; the readings before lead into this turn */
    if (s->turns == 0 && s->pending >= 0 && j <= s->pending_j + 2)
        s->pending = -1;
    settle(s);
    /* the readings from j on take the new direction until the turn is placed */
    branch_fill(s, j > s->popped ? j : s->popped, k + 1, direction);
    s->pending = direction;
    s->pending_j = j;
    s->direction = direction;
    /* the new segment's extreme so far */
    s->ext = direction == IMD_RISING ? -INFINITY : INFINITY;
    s->ext_k = j;
    for (uint64_t i = j; i <= k; i++) {
        double m = midpoint(s, i);
        if (!isnan(m) && (direction == IMD_RISING ? m > s->ext : m < s->ext)) {
            s->ext = m;
            s->ext_k = i;
        }
    }
}

/* The zigzag on m for reading k, the next one not yet judged. */
static void judge(imd_series *s)
{
    uint64_t k = s->judged++;
    s->branch[slot(s, k)] = (signed char)s->direction;
    s->blind[slot(s, k)] = 0;
    if (s->pending >= 0 && k >= s->pending_j + SETTLE)
        settle(s);
    double m = midpoint(s, k);
    if (isnan(m))
        return; /* no reading, or outside a branch: no evidence of direction */
    double wk = fabs(s->r[slot(s, k)] - s->f[slot(s, k)]);
    double loop = TURN_LOOP * wk, tau = noise_tau(s, wk);
    /* the least: two converter steps, or where the loop is narrower than 2.5
     * steps (the accelerometers) 0.8 of it, but never under 1.25 steps (one
     * step is a flicker of the quantisation) */
    double least = 2 * s->step_in;
    least = loop < least ? loop : least;
    least = TAU_STEPS_LEAST * s->step_in > least ? TAU_STEPS_LEAST * s->step_in : least;
    tau = least > tau ? least : tau;
    switch (s->direction) {
    case -1:
        if (!s->have_m) {
            s->lo = s->hi = m;
            s->lo_k = s->hi_k = k;
            s->have_m = 1;
        }
        if (m > s->hi)
            s->hi = m, s->hi_k = k;
        if (m < s->lo)
            s->lo = m, s->lo_k = k;
        if (m - s->lo >= tau)
            turn(s, IMD_RISING, s->lo_k, k);
        else if (s->hi - m >= tau)
            turn(s, IMD_FALLING, s->hi_k, k);
        break;
    case IMD_RISING:
        if (m > s->ext)
            s->ext = m, s->ext_k = k;
        else if (s->ext - m >= tau)
            turn(s, IMD_FALLING, s->ext_k, k);
        break;
    default:
        if (m < s->ext)
            s->ext = m, s->ext_k = k;
        else if (m - s->ext >= tau)
            turn(s, IMD_RISING, s->ext_k, k);
        break;
    }
}

void imd_series_push(imd_series *s, double out)
{
    uint64_t k = s->pushed++;
    size_t i = slot(s, k);
    s->out[i] = out;
    if (s->rule == IMD_DIRECTION_PREVIOUS) {
        /* the seed's rule, as it always was: readings without output are skipped */
        s->r[i] = NAN;
        if (!isnan(out))
            imd_curve_input(s->curve, &s->seed, out, &s->r[i]);
        return;
    }
    const imd_branch *rising = &s->curve->branch[IMD_RISING];
    const imd_branch *falling = &s->curve->branch[IMD_FALLING];
    /* both branches' inputs, from the memo where this output was inverted
     * before (the outputs are a converter's codes, a few thousand values);
     * the slot by Fibonacci hashing: the bits times 2^64 over the golden
     * ratio, the product's top bits */
    uint64_t bits;
    memcpy(&bits, &out, sizeof bits);
    imd_memo *mo = &s->memo[(bits * 0x9E3779B97F4A7C15u) >> (64 - IMD_SERIES_MEMO_BITS)];
    double r, f;
    if (mo->bits == bits) {
        r = mo->r, f = mo->f;
    } else {
        imd_branch_input(rising, out, &r);
        imd_branch_input(falling, out, &f);
        mo->bits = bits, mo->r = r, mo->f = f;
    }
    s->r[i] = r, s->f[i] = f;
    double m = 0.5 * (r + f);
    if (!isnan(m))
        noise_update(s, m);
    /* the zigzag judges a reading once the noise estimate has seen past it */
    if (k == NOISE_AHEAD)
        noise_start(s, k + 1);
    if (k >= NOISE_AHEAD)
        judge(s);
}

void imd_series_end(imd_series *s)
{
    if (s->rule != IMD_DIRECTION_TURNS || s->pushed == 0)
        return;
    if (s->pushed <= NOISE_AHEAD)
        noise_start(s, s->pushed);
    while (s->judged < s->pushed)
        judge(s);
    settle(s);
    /* the last turn cannot be confirmed by what follows it: place() decides
     * between a turn near the last extreme and none */
    if (s->direction < 0)
        return;
    uint64_t k = s->pushed - 1, p = place(s, !s->direction, s->ext_k, k, 1);
    if (p <= k)
        label(s, !s->direction, p, p, k, SEGMENT_UNJUDGED);
    judge_segment(s, s->seg_k, k + 1, SEGMENT_UNJUDGED);
}

/* Where the noise hides the loop no reading shows its branch, but its
 * neighbours may, together (docs/calib.md, step 6): the input's direction
 * holds a branch for a run of readings, so that m = x + s w/2 + noise (x the
 * input, s = +-1 the branch, w the loop's width) sits a half width above or
 * below the input's level for the whole run.  The branch is read as a
 * two-state Markov chain, changing with a chance rho from one reading to the
 * next.  Its moments over the hidden readings give both of its unknowns:
 * with z = m less m's moving average (the level: 2 CHAIN_LEVEL + 1
 * readings),
 *   cov(z[i], z[i+1]) = (w/2)^2 a,  var z = (w/2)^2 + sigma^2,  a = 1 - 2 rho.
 * Each reading's chance of the rising branch follows from the chain's
 * forward and backward passes over its neighbours, its own reading left
 * out: its own noise must not choose its branch, or the channel is smoothed
 * (and kinfit reads the sensors' noise from calib's output).  The input is
 * the branches weighed by that chance.  Near rho = 0.5 the chance is a half
 * (the mean of both); above it the branch alternates, as a still input's
 * own white noise makes it (two reversals in three readings).
 *
 * Where a exceeds 1, which no chain can, by more than CHAIN_BEYOND times
 * the moments' own error, the input moves about the level and the zigzag's
 * turns are its: the readings keep the branches it found.  Where z's lag-1
 * less lag-2 covariance over (w/2)^2 exceeds a (1 - a), which no Markov
 * chain can, by more than CHAIN_MISFIT (a swing of a few readings' period,
 * whose turns the zigzag took for the noise's), the model does not hold: the
 * readings take the swing's branches where z's autocovariance shows the
 * swing (swing_branches()), and keep the mean of both branches elsewhere.  The chain
 * runs over spans of CHAIN_SPAN readings about blocks of CHAIN_BLOCK,
 * within what the ring keeps. */

/* A pass's two weights, rising and falling, kept within range (only their
 * ratio counts): both scaled by 2^-500 when either passes 2^500, by 2^500
 * when both fall below 2^-500.  A step mixes into each at least
 * CHAIN_RHO_LEAST (about 2^-7) of the other and multiplies the rising one by
 * a reading's likelihood ratio, within e^+-CHAIN_LOG_MOST (about 2^+-72):
 * the larger weight stays within about 2^+-500, the smaller within 2^-80 of
 * it, and a prediction times a backward weight (a reading's chance, joined)
 * within a double's normal range. */
static inline void chain_rescale(double *rise, double *fall)
{
    if (*rise > 0x1p500 || *fall > 0x1p500)
        *rise *= 0x1p-500, *fall *= 0x1p-500;
    if (*rise < 0x1p-500 && *fall < 0x1p-500)
        *rise *= 0x1p500, *fall *= 0x1p500;
}

/* The branches of a swing of a few readings' period (docs/calib.md, step 8),
 * where the chain's model fails: its period T is z's autocorrelation's peak,
 * and the branch of every reading of the span [lo, lo + n) with a value is
 * the sequence whose inputs read are smoothest by the swing's difference
 * (1 - z^-1)(1 - 2 cos w z^-1 + z^-2), w = 2 pi / T, which passes no
 * constant and no swing at w (place()), with its steps against the branch
 * beyond SWING_TOL converter steps, squared, 100 times: the least cost over
 * all sequences, by dynamic programming over the last three readings'
 * branches (eight states).  The readings from k to end take it. */
static void swing_branches(imd_series *s, uint64_t lo, int n, uint64_t k, uint64_t end,
                           int period)
{
    double x[CHAIN_SPAN][2], cost[8], next[8];
    int at[CHAIN_SPAN], nv = 0;
    unsigned char from[CHAIN_SPAN][8];
    for (int q = 0; q < n; q++) {
        size_t i = slot(s, lo + (uint64_t)q);
        if (isnan(s->r[i]) || isnan(s->f[i]))
            continue; /* (a gap: its neighbours are taken as adjacent, as in place()) */
        x[nv][IMD_FALLING] = s->f[i], x[nv][IMD_RISING] = s->r[i];
        at[nv++] = q;
    }
    if (nv < 4)
        return;
    double a = 1 + 2 * cos(2 * M_PI / period), tol = SWING_TOL * s->step_in;
    /* a state is the branches of readings q - 2, q - 1 and q, the oldest in
     * bit 2; the first three readings' states cost their steps against */
    for (int st = 0; st < 8; st++) {
        int b0 = st >> 2 & 1, b1 = st >> 1 & 1, b2 = st & 1;
        cost[st] = step_against(b1 == IMD_RISING ? 1 : -1, x[0][b0], x[1][b1], tol) +
                   step_against(b2 == IMD_RISING ? 1 : -1, x[1][b1], x[2][b2], tol);
    }
    for (int q = 3; q < nv; q++) {
        for (int st = 0; st < 8; st++)
            next[st] = INFINITY;
        memset(from[q], 0, sizeof from[q]); /* (a state no candidate reaches is never read) */
        for (int st = 0; st < 8; st++) {
            int b0 = st >> 2 & 1, b1 = st >> 1 & 1, b2 = st & 1;
            for (int b3 = 0; b3 < 2; b3++) {
                double d = swing_difference(x[q][b3], x[q - 1][b2], x[q - 2][b1], x[q - 3][b0], a);
                double c = cost[st] + d * d +
                           step_against(b3 == IMD_RISING ? 1 : -1, x[q - 1][b2], x[q][b3], tol);
                int to = (st << 1 & 7) | b3;
                if (c < next[to])
                    next[to] = c, from[q][to] = (unsigned char)st;
            }
        }
        memcpy(cost, next, sizeof cost);
    }
    int st = 0;
    for (int t = 1; t < 8; t++)
        if (cost[t] < cost[st])
            st = t;
    for (int q = nv - 1; q >= 0; q--) {
        uint64_t i = lo + (uint64_t)at[q];
        /* (the first three readings' branches are in the first state) */
        int b = q >= 2 ? st & 1 : q == 1 ? st >> 1 & 1 : st >> 2 & 1;
        if (i >= k && i < end)
            s->rising[slot(s, i)] = b == IMD_RISING ? 1 : 0;
        if (q >= 3)
            st = from[q][st];
    }
}

/* The period of a swing in z (lags of the span's hidden readings, their
 * covariances c1 and c2 and variance z2 given, w2 the squared half loop), or 0
 * where z shows none: the first lag, after one where the autocovariance is
 * negative (the swing's half period: a slow input's only decays), where it
 * comes within SWING_NEAR_PEAK of its peak over SWING_LAG_LEAST to
 * SWING_LAG_MOST (the period, not a multiple of it), that peak SWING_RHO of
 * z2 or more. */
static int swing_period(const double *z, const unsigned char *use, int n, double c1, double c2,
                        double z2, double w2)
{
    /* (a swing of more than 4 readings' period moves z on from one reading to
     * the next; where z's variance is more than SWING_NOISE_MOST squared half
     * loops, the noise some three half loops, no branch shows, swing or none) */
    if (!(c1 > 0 && z2 < SWING_NOISE_MOST * w2))
        return 0;
    double cov[SWING_LAG_MOST + 1] = {0, c1, c2}, peak = 0;
    for (int lag = SWING_LAG_LEAST; lag <= SWING_LAG_MOST; lag++) {
        int nc = 0;
        for (int q = lag; q < n; q++)
            if (use[q] && use[q - lag])
                cov[lag] += z[q] * z[q - lag], nc++;
        cov[lag] = nc >= CHAIN_MOMENTS ? cov[lag] / nc : 0;
        peak = cov[lag] > peak ? cov[lag] : peak;
    }
    if (!(peak >= SWING_RHO * z2))
        return 0;
    int trough = 0;
    for (int lag = 1; lag <= SWING_LAG_MOST; lag++) {
        if (cov[lag] < 0)
            trough = 1;
        else if (trough && lag >= SWING_LAG_LEAST && cov[lag] >= SWING_NEAR_PEAK * peak)
            return lag;
    }
    return 0;
}

/* The chances of the rising branch for the readings from k on (CHAIN_BLOCK,
 * fewer at the record's end), into s->rising; a half where the model fails,
 * or the swing's branches, 0 or 1, where z shows one (swing_branches()). */
static void chain_block(imd_series *s, uint64_t k)
{
    /* the span [lo, hi): within the ring, and judged (hidden or not) */
    uint64_t lo = k > CHAIN_BEFORE ? k - CHAIN_BEFORE : 0;
    if (s->pushed > s->ring && lo < s->pushed - s->ring)
        lo = s->pushed - s->ring;
    uint64_t hi = lo + CHAIN_SPAN < s->judged ? lo + CHAIN_SPAN : s->judged;
    uint64_t end = k + CHAIN_BLOCK < hi ? k + CHAIN_BLOCK : hi; /* (k < hi: k is judged) */
    s->hidden_end = end;
    for (uint64_t i = k; i < end; i++)
        s->rising[slot(s, i)] = 0.5;
    int n = (int)(hi - lo);
    double mid[CHAIN_SPAN], half[CHAIN_SPAN], z[CHAIN_SPAN], lambda[CHAIN_SPAN];
    /* (cppcheck cannot see n > 0) */
    unsigned char valued[CHAIN_SPAN] = {0}, use[CHAIN_SPAN] = {0};
    /* each reading's m, its half loop, and whether it is hidden (and has m): use */
    for (int q = 0; q < n; q++) {
        size_t i = slot(s, lo + (uint64_t)q);
        double r = s->r[i], f = s->f[i];
        valued[q] = !isnan(r) && !isnan(f);
        use[q] = valued[q] && s->blind[i];
        mid[q] = valued[q] ? 0.5 * (r + f) : 0;
        half[q] = 0.5 * fabs(r - f);
    }
    /* z: m less its moving average about it (0 where m has no value); with
     * each z, the moments over the hidden readings up to it */
    double sum = 0, w2 = 0, z2 = 0, c1 = 0, c2 = 0;
    int cnt = 0, nh = 0, n1 = 0, n2 = 0;
    for (int q = 0; q < n + CHAIN_LEVEL; q++) {
        int in = q, out = q - 2 * CHAIN_LEVEL - 1, c = q - CHAIN_LEVEL;
        if (in < n && valued[in])
            sum += mid[in], cnt++;
        if (out >= 0 && valued[out])
            sum -= mid[out], cnt--;
        if (c < 0)
            continue;
        z[c] = valued[c] ? mid[c] - sum / cnt : 0;
        if (!use[c])
            continue;
        w2 += half[c] * half[c], z2 += z[c] * z[c], nh++;
        if (c >= 1 && use[c - 1])
            c1 += z[c] * z[c - 1], n1++;
        if (c >= 2 && use[c - 2])
            c2 += z[c] * z[c - 2], n2++;
    }
    if (nh < CHAIN_MOMENTS || n1 < CHAIN_MOMENTS || n2 < CHAIN_MOMENTS || !(w2 > 0))
        return; /* (too few to read, or the loop closed there) */
    w2 /= nh, z2 /= nh, c1 /= n1, c2 /= n2;
    double a = c1 / w2, rho = 0.5 * (1 - a);
    if (a > 1 + CHAIN_BEYOND * z2 / w2 / sqrt((double)nh)) {
        /* more correlation than any chain makes, beyond the moments' own
         * error (var z over (w/2)^2 over root n): the input's own motion
         * about the level, whose turns the zigzag found: its branches stand */
        for (uint64_t i = k; i < end; i++) {
            signed char b = s->branch[slot(s, i)];
            s->rising[slot(s, i)] = b == IMD_RISING ? 1 : b == IMD_FALLING ? 0 : 0.5;
        }
        return;
    }
    if ((c1 - c2) / w2 > a * (1 - a) + CHAIN_MISFIT) {
        /* a swing: its branches (swing_branches()); anything else keeps the mean */
        int period = swing_period(z, use, n, c1, c2, z2, w2);
        if (period)
            swing_branches(s, lo, n, k, end, period);
        return;
    }
    rho = fmin(fmax(rho, CHAIN_RHO_LEAST), 1 - CHAIN_RHO_LEAST);
    double least = quant_sigma(s), var = z2 - w2;
    double sigma = CHAIN_SIGMAS * (var > least * least ? sqrt(var) : least);
    if (!(sigma > 0))
        return; /* (no noise and no converter step: nothing to weigh by) */
    /* each reading's likelihood ratio, rising to falling, on its own: its
     * side -1 where the rising branch's output is the lower at a given input
     * (m below the input on it), its half loop 0 where m has no value */
    for (int q = 0; q < n; q++) {
        size_t i = slot(s, lo + (uint64_t)q);
        double side = s->r[i] > s->f[i] ? -1 : 1, hw = valued[q] ? half[q] : 0;
        double llr = 2 * side * z[q] * hw / (sigma * sigma);
        llr = llr < -CHAIN_LOG_MOST ? -CHAIN_LOG_MOST : llr > CHAIN_LOG_MOST ? CHAIN_LOG_MOST : llr;
        lambda[q] = exp(llr); /* (1: no m) */
    }
    /* forward: the chance of rising from the readings before q, carried as
     * unnormalised weights of each branch so that no division is on the
     * recursion's path: the prediction for q (pred_*) and, with q's own
     * reading, the weights after it (w_*) */
    double w_rise = 0.5, w_fall = 0.5, pred_rise[CHAIN_SPAN], pred_fall[CHAIN_SPAN];
    for (int q = 0; q < n; q++) {
        pred_rise[q] = w_rise * (1 - rho) + w_fall * rho;
        pred_fall[q] = w_rise * rho + w_fall * (1 - rho);
        w_rise = pred_rise[q] * lambda[q], w_fall = pred_fall[q];
        chain_rescale(&w_rise, &w_fall);
    }
    /* backward: from the readings after q (back_*), joined with the forward
     * one (q's own reading in neither, but joined to a doubtful chance on a
     * wide loop: CHAIN_DOUBT) */
    double back_rise = 0.5, back_fall = 0.5;
    double own_least = CHAIN_OWN_SIGMAS * place_sigma(s); /* (no less than the quantisation) */
    for (int q = n - 1; q >= 0; q--) {
        uint64_t i = lo + (uint64_t)q;
        if (i >= k && i < end) {
            double rise = pred_rise[q] * back_rise, fall = pred_fall[q] * back_fall;
            double chance = rise / (rise + fall);
            if (fabs(chance - 0.5) < CHAIN_DOUBT && valued[q] && 2 * half[q] > own_least) {
                /* its own reading joined, by the odds: the weights themselves may be near
                 * a double's range, and times lambda pass it */
                double odds = chance * lambda[q];
                chance = odds / (odds + (1 - chance));
            }
            s->rising[slot(s, i)] = chance;
        }
        double with_rise = lambda[q] * back_rise, with_fall = back_fall; /* q's reading too */
        back_rise = with_rise * (1 - rho) + with_fall * rho;
        back_fall = with_rise * rho + with_fall * (1 - rho);
        chain_rescale(&back_rise, &back_fall);
    }
}

double imd_series_hidden(imd_series *s, uint64_t k)
{
    if (k >= s->hidden_end)
        chain_block(s, k);
    size_t i = slot(s, k);
    double pr = s->rising[i];
    return pr * s->r[i] + (1 - pr) * s->f[i];
}
