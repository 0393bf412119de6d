#include "imd_peaks.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void imd_peaks_free(imd_peaks *p)
{
    free(p->peak);
    memset(p, 0, sizeof *p);
}

/* Where the extreme sample i stands: the middle of a plateau of equal samples, or
 * the vertex of the parabola through it and its neighbours (in time measured
 * in their span, so that no step is too small or too large for it). */
static void vertex(const double *t, const double *x, size_t n, size_t i, double *tv, double *xv)
{
    *tv = t[i], *xv = x[i];
    if (x[i - 1] == x[i] || x[i + 1] == x[i]) {
        size_t a = i, b = i;
        while (a > 0 && x[a - 1] == x[i])
            a--;
        while (b + 1 < n && x[b + 1] == x[i])
            b++;
        *tv = t[a] + (t[b] - t[a]) / 2;
        return;
    }
    double h = t[i + 1] - t[i - 1], s0 = (t[i - 1] - t[i]) / h, s2 = (t[i + 1] - t[i]) / h;
    double d0 = x[i - 1] - x[i], d2 = x[i + 1] - x[i];
    /* x = x_i + b s + a s^2 through (s0, d0), (0, 0), (s2, d2) */
    double a = (d2 / s2 - d0 / s0) / (s2 - s0), b = d0 / s0 - a * s0;
    if (!(a != 0) || !isfinite(a) || !isfinite(b))
        return;
    double s = -b / (2 * a), v = x[i] + s * (b + a * s);
    if (s < s0 || s > s2 || !isfinite(v)) /* not this extreme's parabola: keep the sample */
        return;
    *tv = t[i] + s * h;
    *xv = v;
}

static imd_status push(imd_peaks *p, size_t *cap, const double *t, const double *x, size_t n,
                       size_t i, int sign, imd_err *err)
{
    if (p->n == *cap) {
        size_t c = *cap ? 2 * *cap : 64;
        imd_peak *q = realloc(p->peak, c * sizeof *q);
        if (!q)
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        p->peak = q, *cap = c;
    }
    imd_peak *k = &p->peak[p->n++];
    vertex(t, x, n, i, &k->t, &k->value);
    k->sign = sign;
    k->period = k->frequency = k->damping = NAN;
    return IMD_OK;
}

/* One excursion to side `side` (+1 or -1) of the reference. */
typedef struct excursion {
    int side;
    size_t best;      /* its extreme sample */
    int cut_start;    /* it was under way at the record's first sample */
    double run_min;   /* side * (x - about): the least so far, and before the extreme */
    double before;
} excursion;

/* An excursion the record cut at either end gives a peak only where the signal
 * is seen to come back from its extreme by more than the band on that side. */
static imd_status close_excursion(imd_peaks *out, size_t *cap, const excursion *e,
                                  const double *t, const double *x, size_t n, double about,
                                  double band, double after, imd_err *err)
{
    double top = e->side * (x[e->best] - about);
    if (e->best == 0 || e->best + 1 >= n)
        return IMD_OK;
    if ((e->cut_start && !(top - e->before > band)) || !(top - after > band))
        return IMD_OK;
    return push(out, cap, t, x, n, e->best, e->side, err);
}

imd_status imd_peaks_find(const double *t, const double *x, size_t n, double about, double band,
                          imd_peaks *out, imd_err *err)
{
    memset(out, 0, sizeof *out);
    out->mean_period = out->mean_frequency = out->mean_damping = NAN;
    out->mean_amplitude = out->last_amplitude = NAN;
    size_t cap = 0;
    excursion e = {0};
    imd_status s = IMD_OK;
    for (size_t i = 0; i < n && !s; i++) {
        double d = x[i] - about;
        int now = d > band ? 1 : d < -band ? -1 : e.side;
        if (now != e.side) {
            if (e.side) /* it ended by crossing over: the far side is seen */
                s = close_excursion(out, &cap, &e, t, x, n, about, band, -INFINITY, err);
            e = (excursion){now, i, i == 0, now * d, now * d};
            continue;
        }
        if (!e.side)
            continue;
        if (e.side * d > e.side * (x[e.best] - about)) {
            e.best = i;
            e.before = e.run_min;
        }
        e.run_min = fmin(e.run_min, e.side * d);
    }
    if (!s && e.side) { /* still under way at the end */
        double after = INFINITY;
        for (size_t i = e.best + 1; i < n; i++)
            after = fmin(after, e.side * (x[i] - about));
        s = close_excursion(out, &cap, &e, t, x, n, about, band, after, err);
    }
    if (s) {
        imd_peaks_free(out);
        return s;
    }
    /* the seed counts from the second peak after the start (Sec. 2.3.7) */
    out->first = 1;
    /* running means: no sum of huge values overflows */
    double mp = 0, mf = 0, mz = 0, ma = 0;
    for (size_t i = out->first; i + 2 < out->n; i++) {
        imd_peak *k = &out->peak[i];
        double a0 = fabs(k->value - about), a1 = fabs(out->peak[i + 2].value - about);
        double delta = log(a0 / a1); /* the logarithmic decrement over one period */
        k->period = out->peak[i + 2].t - k->t;
        k->frequency = 1 / k->period;
        k->damping = delta / sqrt(4 * M_PI * M_PI + delta * delta);
        double c = (double)++out->pairs;
        mp += (k->period - mp) / c, mf += (k->frequency - mf) / c, mz += (k->damping - mz) / c;
    }
    if (out->pairs)
        out->mean_period = mp, out->mean_frequency = mf, out->mean_damping = mz;
    for (size_t i = out->first; i < out->n; i++)
        ma += (fabs(out->peak[i].value - about) - ma) / (double)(i - out->first + 1);
    if (out->n > out->first)
        out->mean_amplitude = ma;
    if (out->n)
        out->last_amplitude = fabs(out->peak[out->n - 1].value - about);
    return IMD_OK;
}
