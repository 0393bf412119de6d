#include "imd_peaks.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void imd_peaks_free(imd_peaks *p)
{
    free(p->peak);
    memset(p, 0, sizeof *p);
}

/* The vertex of the parabola through three samples about the extreme one. */
static void vertex(const double *t, const double *x, size_t i, double *tv, double *xv)
{
    double t0 = t[i - 1], t1 = t[i], t2 = t[i + 1], x0 = x[i - 1], x1 = x[i], x2 = x[i + 1];
    double d01 = (x1 - x0) / (t1 - t0), d12 = (x2 - x1) / (t2 - t1);
    double a = (d12 - d01) / (t2 - t0); /* x = x1 + b (s - t1) + a (s - t1)^2 */
    double b = d01 + a * (t1 - t0);
    *tv = t1, *xv = x1;
    if (a == 0)
        return;
    double s = -b / (2 * a);
    if (s < t0 - t1 || s > t2 - t1) /* not this extreme's parabola: keep the sample */
        return;
    *tv = t1 + s;
    *xv = x1 + b * s + a * s * s;
}

static imd_status push(imd_peaks *p, size_t *cap, const double *t, const double *x, size_t i,
                       int sign, imd_err *err)
{
    if (p->n == *cap) {
        size_t c = *cap ? 2 * *cap : 64;
        imd_peak *q = realloc(p->peak, c * sizeof *q);
        if (!q)
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        p->peak = q, *cap = c;
    }
    imd_peak *k = &p->peak[p->n++];
    vertex(t, x, i, &k->t, &k->value);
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
    return push(out, cap, t, x, e->best, e->side, err);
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
    double sp = 0, sf = 0, sz = 0, sa = 0;
    for (size_t i = out->first; i + 2 < out->n; i++) {
        imd_peak *k = &out->peak[i];
        double a0 = fabs(k->value - about), a1 = fabs(out->peak[i + 2].value - about);
        double delta = log(a0 / a1); /* the logarithmic decrement over one period */
        k->period = out->peak[i + 2].t - k->t;
        k->frequency = 1 / k->period;
        k->damping = delta / sqrt(4 * M_PI * M_PI + delta * delta);
        sp += k->period, sf += k->frequency, sz += k->damping;
        out->pairs++;
    }
    if (out->pairs) {
        out->mean_period = sp / (double)out->pairs;
        out->mean_frequency = sf / (double)out->pairs;
        out->mean_damping = sz / (double)out->pairs;
    }
    for (size_t i = out->first; i < out->n; i++)
        sa += fabs(out->peak[i].value - about);
    if (out->n > out->first)
        out->mean_amplitude = sa / (double)(out->n - out->first);
    if (out->n)
        out->last_amplitude = fabs(out->peak[out->n - 1].value - about);
    return IMD_OK;
}
