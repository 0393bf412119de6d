#include "imd_compare.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>

const char *const imd_compare_column[IMD_CMP_NCOLS] = {
    "phi_deg", "theta_deg", "attitude_deg", "u_P_m_s", "v_P_m_s", "w_P_m_s", "alpha_cp_deg",
    "Z_P_m", "psi_deg", "V_cp_m_s", "beta_cp_deg", "X_P_m", "Y_P_m"};
const int imd_compare_wraps[IMD_CMP_NCOLS] = {[IMD_CMP_PSI] = 1, [IMD_CMP_BETA_CP] = 1};

void imd_track_free(imd_track *tr)
{
    free(tr->t);
    tr->t = NULL;
    for (int k = 0; k < IMD_CMP_NCOLS; k++) {
        free(tr->col[k]);
        tr->col[k] = NULL;
    }
    tr->n = 0;
}

static imd_status oom(imd_err *err)
{
    imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    return IMD_ENOMEM;
}

imd_status imd_track_from_table(imd_track *tr, const imd_table *t, imd_err *err)
{
    memset(tr, 0, sizeof *tr);
    tr->name = t->in.name;
    size_t n = t->nrows, missing;
    int ct = imd_in_col(&t->in, "t_s");
    if (ct < 0)
        return imd_err_set(err, IMD_EINPUT, t->in.name, 0, "no column 't_s'");
    if (n < 2)
        return imd_err_set(err, IMD_EINPUT, t->in.name, 0, "%zu rows: too few to compare", n);
    tr->n = n;
    if (!(tr->t = malloc(n * sizeof *tr->t)))
        return oom(err);
    imd_status s = imd_table_numbers(t, (size_t)ct, tr->t, &missing, err);
    for (size_t r = 0; !s && r < n; r++)
        if (isnan(tr->t[r]) || (r && !(tr->t[r] > tr->t[r - 1])))
            s = imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                            "t_s is missing or does not increase");
    for (int k = 0; !s && k < IMD_CMP_NCOLS; k++) {
        int c = imd_in_col(&t->in, imd_compare_column[k]);
        if (c < 0) {
            if (k < IMD_CMP_NREQUIRED)
                s = imd_err_set(err, IMD_EINPUT, t->in.name, 0,
                                "no column '%s': not a stream of kin's or sim's",
                                imd_compare_column[k]);
            continue;
        }
        if (!(tr->col[k] = malloc(n * sizeof **tr->col))) {
            s = oom(err);
            break;
        }
        s = imd_table_numbers(t, (size_t)c, tr->col[k], &missing, err);
        for (size_t r = 0; !s && missing && r < n; r++)
            if (isnan(tr->col[k][r]))
                s = imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                                "column '%s' is missing at t = %g s", imd_compare_column[k],
                                tr->t[r]);
    }
    if (s)
        imd_track_free(tr);
    return s;
}

void imd_comparison_free(imd_comparison *c)
{
    free(c->t);
    for (int k = 0; k < IMD_CMP_NCOLS; k++) {
        free(c->measured[k]);
        free(c->simulated[k]);
    }
    for (int s = 0; s < 2; s++)
        for (int k = 0; k < IMD_CMP_NOSC; k++)
            imd_peaks_free(&c->osc[s][k]);
    memset(c, 0, sizeof *c);
}

/* An angle in degrees made continuous across its +-180 deg wraps. */
static void unwrap(const double *x, size_t n, double *y)
{
    double turn = 0;
    for (size_t i = 0; i < n; i++) {
        if (i && x[i] - x[i - 1] > 180)
            turn -= 360;
        else if (i && x[i] - x[i - 1] < -180)
            turn += 360;
        y[i] = x[i] + turn;
    }
}

static double wrap180(double d)
{
    return d - 360 * ceil((d - 180) / 360);
}

/* The peaks of one signal of a track inside [t0, t1], about its mean there. */
static imd_status oscillation(const imd_track *tr, int k, double t0, double t1, double band,
                              imd_peaks *pk, imd_err *err)
{
    size_t a = 0, b = tr->n;
    while (a < tr->n && tr->t[a] < t0 - 1e-9)
        a++;
    while (b > a && tr->t[b - 1] > t1 + 1e-9)
        b--;
    double mean = 0;
    for (size_t i = a; i < b; i++)
        mean += tr->col[k][i];
    mean = b > a ? mean / (double)(b - a) : 0;
    return imd_peaks_find(tr->t + a, tr->col[k] + a, b - a, mean, band, pk, err);
}

/* The simulated column k at the measured times c->t. */
static imd_status resample(const imd_track *sim, int k, imd_comparison *c, const size_t *same,
                           imd_err *err)
{
    if (sim->n < 2)
        return imd_err_set(err, IMD_EINPUT, sim->name, 0, "too few rows to compare");
    double *y = malloc(sim->n * sizeof *y);
    if (!y)
        return oom(err);
    if (imd_compare_wraps[k])
        unwrap(sim->col[k], sim->n, y);
    else
        memcpy(y, sim->col[k], sim->n * sizeof *y);
    imd_status s = IMD_OK;
    gsl_interp *ip = NULL;
    gsl_interp_accel *acc = NULL;
    if (c->resampled) {
        ip = gsl_interp_alloc(sim->n >= 3 ? gsl_interp_steffen : gsl_interp_linear, sim->n);
        acc = gsl_interp_accel_alloc();
        if (!ip || !acc)
            s = oom(err);
        else if (gsl_interp_init(ip, sim->t, y, sim->n) != GSL_SUCCESS)
            s = imd_err_set(err, IMD_EINPUT, sim->name, 0, "its times do not increase");
    }
    for (size_t i = 0; !s && i < c->n; i++) {
        double v = c->resampled ? gsl_interp_eval(ip, sim->t, y, fmin(fmax(c->t[i], sim->t[0]),
                                                                      sim->t[sim->n - 1]), acc)
                                : y[same[i]];
        c->simulated[k][i] = imd_compare_wraps[k] ? wrap180(v) : v;
    }
    if (ip)
        gsl_interp_free(ip);
    if (acc)
        gsl_interp_accel_free(acc);
    free(y);
    return s;
}

imd_status imd_compare_run(const imd_track *meas, const imd_track *sim, double t0, double t1,
                           double band, imd_comparison *c, imd_err *err)
{
    memset(c, 0, sizeof *c);
    if (meas->n < 2 || sim->n < 2) /* imd_track_from_table gives no fewer */
        return imd_err_set(err, IMD_EINPUT, meas->n < 2 ? meas->name : sim->name, 0,
                           "too few rows to compare");
    double lo = fmax(t0, fmax(meas->t[0], sim->t[0]));
    double hi = fmin(t1, fmin(meas->t[meas->n - 1], sim->t[sim->n - 1]));
    const double eps = 1e-9;
    size_t a = 0, b = meas->n;
    while (a < meas->n && meas->t[a] < lo - eps)
        a++;
    while (b > a && meas->t[b - 1] > hi + eps)
        b--;
    if (!(hi > lo) || b - a < 2)
        return imd_err_set(err, IMD_EINPUT, sim->name, 0,
                           "no common time of two samples with %s in %g-%g s: it covers %g-%g "
                           "s, %s %g-%g s",
                           meas->name, fmax(t0, -1e300), fmin(t1, 1e300), sim->t[0],
                           sim->t[sim->n - 1], meas->name, meas->t[0], meas->t[meas->n - 1]);
    c->n = b - a;
    c->t = malloc(c->n * sizeof *c->t);
    size_t *same = malloc(c->n * sizeof *same);
    imd_status s = c->t && same ? IMD_OK : oom(err);
    if (!s) {
        memcpy(c->t, meas->t + a, c->n * sizeof *c->t);
        c->t0 = c->t[0], c->t1 = c->t[c->n - 1];
        /* the same instants in both streams (to a millionth of the step): no interpolation */
        for (size_t i = 0, j = 0; i < c->n && !c->resampled; i++) {
            size_t k = a + i;
            double h = k + 1 < meas->n ? meas->t[k + 1] - meas->t[k] : meas->t[k] - meas->t[k - 1];
            while (j < sim->n && sim->t[j] < c->t[i] - 1e-6 * h)
                j++;
            if (j < sim->n && fabs(sim->t[j] - c->t[i]) <= 1e-6 * h)
                same[i] = j;
            else
                c->resampled = 1;
        }
    }
    for (int k = 0; !s && k < IMD_CMP_NCOLS; k++) {
        c->rms[k] = NAN;
        if (!meas->col[k] || !sim->col[k])
            continue;
        c->measured[k] = malloc((c->n ? c->n : 1) * sizeof **c->measured);
        c->simulated[k] = malloc((c->n ? c->n : 1) * sizeof **c->simulated);
        if (!c->measured[k] || !c->simulated[k]) {
            s = oom(err);
            break;
        }
        memcpy(c->measured[k], meas->col[k] + a, c->n * sizeof **c->measured);
        if ((s = resample(sim, k, c, same, err)))
            break;
        double sum = 0;
        for (size_t i = 0; i < c->n; i++) { /* resample filled every row */
            double d = c->simulated[k][i] - c->measured[k][i];
            d = imd_compare_wraps[k] ? wrap180(d) : d;
            sum += d * d;
        }
        c->rms[k] = sqrt(sum / (double)c->n);
    }
    free(same);
    if (!s) {
        /* Table 4.1: the distance fallen by P since release, at the same instant; Z is P's
         * height below the release point in both streams (kin's I, which sim carries on) */
        double span = c->t1 - c->t0;
        c->t_release = meas->t[0];
        for (int w = 0; w < 2; w++) {
            const double *Z = w ? c->simulated[IMD_CMP_ZP] : c->measured[IMD_CMP_ZP];
            c->fallen[w] = Z[c->n - 1] - meas->col[IMD_CMP_ZP][0];
            c->window_fallen[w] = Z[c->n - 1] - Z[0];
            c->descent[w] = c->window_fallen[w] / span;
        }
        c->t_stop[0] = meas->t[meas->n - 1];
        c->t_stop[1] = sim->t[sim->n - 1];
        static const int osc_col[IMD_CMP_NOSC] = {IMD_CMP_PHI, IMD_CMP_THETA, IMD_CMP_ATTITUDE};
        for (int k = 0; !s && k < IMD_CMP_NOSC; k++)
            for (int w = 0; !s && w < 2; w++)
                s = oscillation(w ? sim : meas, osc_col[k], c->t0, c->t1, band, &c->osc[w][k],
                                err);
    }
    if (s)
        imd_comparison_free(c);
    return s;
}
