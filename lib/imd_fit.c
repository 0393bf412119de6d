#include "imd_fit.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "imd_axes.h"

const char *const imd_fit_group[IMD_FIT_NGROUPS] = {"pitot", "drift_X", "drift_Y", "vcp"};

void imd_fit_defaults(imd_fit_config *f, const imd_kin_config *c)
{
    memset(f, 0, sizeof *f);
    f->free[IMD_KIN_AX] = f->free[IMD_KIN_AY] = 1; /* the seed's (Sec. 3.8.7) */
    f->drift_t0 = c->t_ic; /* the drop's rigid-body time */
    f->drift_t1 = INFINITY;
    f->pitot_t0 = -INFINITY; /* the substituted rows are left out whatever the window */
    f->pitot_t1 = INFINITY;
    /* each group's weight about the inverse of its residuals' rms at the fit:
     * the Pitot's some 0.03 m/s (its noise, the integrated a_z's), the drift's
     * some 0.3 m/s (the swing of P, which the model leaves); on synthetic drops
     * 10 cut the error of a_x and a_y by a fifth against 1 (docs/kinfit.md) */
    f->weight[IMD_FIT_PITOT] = 10;
    f->weight[IMD_FIT_DRIFT_X] = f->weight[IMD_FIT_DRIFT_Y] = f->weight[IMD_FIT_VCP] = 1;
    f->min_rows = 20;
    f->mc = 20;
    f->max_iter = 50;
}

/* ---- runs of the kinematics ------------------------------------------------------------- */

static void track_free(imd_fit_track *k)
{
    free(k->block);
    free(k->group);
    memset(k, 0, sizeof *k);
}

static int track_alloc(imd_fit_track *k, size_t cap)
{
    memset(k, 0, sizeof *k);
    k->block = malloc(9 * cap * sizeof *k->block);
    k->group = malloc(cap);
    if (!k->block || !k->group) {
        track_free(k);
        return -1;
    }
    k->cap = cap;
    double **col[] = {&k->t, &k->uP, &k->vP, &k->wP, &k->wN, &k->VX, &k->VY, &k->Vcp, &k->Z};
    for (size_t i = 0; i < 9; i++)
        *col[i] = k->block + i * cap;
    return 0;
}

typedef struct sink_ctx {
    imd_fit_track *k;
    const imd_fit_config *f;
    int overflow;
} sink_ctx;

static int in(double t, double t0, double t1)
{
    return t >= t0 - 1e-9 && t <= t1 + 1e-9;
}

static int keep_row(const imd_kin_state *s, void *user)
{
    sink_ctx *x = user;
    imd_fit_track *k = x->k;
    const imd_fit_config *f = x->f;
    if (k->n == k->cap) {
        x->overflow = 1;
        return 0;
    }
    size_t i = k->n++;
    k->t[i] = s->t, k->uP[i] = s->uP, k->vP[i] = s->vP, k->wP[i] = s->wP, k->wN[i] = s->wN;
    double L[3][3];
    imd_axes_lio(s->phi, s->theta, s->psi, L);
    k->VX[i] = L[0][0] * s->uP + L[0][1] * s->vP + L[0][2] * s->wP;
    k->VY[i] = L[1][0] * s->uP + L[1][1] * s->vP + L[1][2] * s->wP;
    k->Vcp[i] = s->Vcp, k->Z[i] = s->Z;
    /* w_P is w_N where it was substituted: those rows tell nothing */
    int pitot = !s->substituted && isfinite(s->wN) && in(s->t, f->pitot_t0, f->pitot_t1);
    int drift = in(s->t, f->drift_t0, f->drift_t1);
    k->group[i] = (unsigned char)(pitot << IMD_FIT_PITOT | drift << IMD_FIT_DRIFT_X |
                                  drift << IMD_FIT_DRIFT_Y | drift << IMD_FIT_VCP);
    return 0;
}

typedef struct fit_ctx {
    imd_kin_config cfg; /* a copy: its biases are the ones being tried */
    imd_kin_signals *sig;
    const imd_fit_config *f;
    imd_fit_result *res;
    size_t rows;        /* of the first run: every run must give as many */
    size_t n;           /* residuals */
    imd_fit_track scratch;
    imd_err *err;
    imd_status failed;
    double h[IMD_FIT_MAXPAR];  /* the Jacobian's finite-difference steps */
    double last_x[IMD_FIT_MAXPAR];
    int have_last;
    gsl_vector *last_f, *fd_f;
} fit_ctx;

/* The stream's line of the sample nearest time t (0: not known), for a message. */
static long line_at(const imd_kin_signals *sig, double t)
{
    if (!sig->line || !(t >= sig->t[0]))
        return 0;
    double i = round((t - sig->t[0]) * sig->per_dt);
    return sig->line[i < (double)(sig->n - 1) ? (size_t)i : sig->n - 1];
}

/* Run the kinematics with the free corrections x into k. */
static imd_status run(fit_ctx *x, const double *par, imd_fit_track *k)
{
    const imd_fit_result *r = x->res;
    for (int j = 0; j < r->npar; j++)
        x->cfg.bias[r->ch[j]] = par[j];
    k->n = 0;
    sink_ctx s = {k, x->f, 0};
    imd_kin_result kr;
    x->res->runs++;
    imd_status st = imd_kin_run(&x->cfg, x->sig, keep_row, &s, &kr, x->err);
    if (st)
        return st;
    if (kr.stopped_theta)
        return imd_err_set(x->err, IMD_EINPUT, x->sig->name[0] ? x->sig->name : NULL,
                           line_at(x->sig, kr.t_end),
                           "the kinematics stopped at theta = %.2f deg (t = %g s) with the "
                           "corrections tried: no fit",
                           kr.theta_stop * 180 / M_PI, kr.t_end);
    if (s.overflow || (x->rows && k->n != x->rows))
        return imd_err_set(x->err, IMD_EINPUT, NULL, 0,
                           "a run of the kinematics gave %zu rows, the first %zu", k->n, x->rows);
    return IMD_OK;
}

/* The unweighted residuals (m/s) of group g from a run, in row order; returns their count. */
static size_t group_residuals(const imd_fit_track *k, int g, double *out)
{
    const double *y = g == IMD_FIT_DRIFT_X ? k->VX : g == IMD_FIT_DRIFT_Y ? k->VY : k->Vcp;
    size_t m = 0;
    double mean = 0;
    for (size_t i = 0; i < k->n; i++) {
        if (!(k->group[i] >> g & 1))
            continue;
        if (g == IMD_FIT_PITOT) {
            out[m++] = k->wP[i] - k->wN[i];
        } else {
            out[m++] = y[i];
            mean += y[i];
        }
    }
    if (g != IMD_FIT_PITOT && m) {
        /* a steady wind and a steady descent: constant over the window, whatever they are */
        mean /= (double)m;
        for (size_t i = 0; i < m; i++)
            out[i] -= mean;
    }
    return m;
}

/* The weighted residuals of the groups in use, one after the other (f of
 * stride 1, as GSL allocates them). */
static void residuals(const fit_ctx *x, const imd_fit_track *k, gsl_vector *f)
{
    size_t at = 0;
    for (int g = 0; g < IMD_FIT_NGROUPS; g++) {
        if (!(x->f->weight[g] > 0))
            continue;
        double *e = gsl_vector_ptr(f, at);
        size_t m = group_residuals(k, g, e);
        for (size_t i = 0; i < m; i++)
            e[i] *= x->f->weight[g];
        at += m;
    }
}

static int f_cb(const gsl_vector *xv, void *params, gsl_vector *f)
{
    fit_ctx *x = params;
    double par[IMD_FIT_MAXPAR] = {0};
    for (int j = 0; j < x->res->npar; j++)
        par[j] = gsl_vector_get(xv, (size_t)j);
    if ((x->failed = run(x, par, &x->res->track_fit)) != IMD_OK)
        return GSL_EBADFUNC;
    residuals(x, &x->res->track_fit, f);
    memcpy(x->last_x, par, sizeof par);
    gsl_vector_memcpy(x->last_f, f);
    x->have_last = 1;
    return GSL_SUCCESS;
}

/* The Jacobian by finite differences, each step a run: forward for the
 * accelerometers' corrections, whose effect is linear but for small
 * couplings; central for the gyros', whose effect through the attitude is
 * not (a forward difference would leave the Gauss-Newton step a floor of
 * half the step times the curvature).  The residuals at x, which the solver
 * has always just evaluated, are reused. */
static int df_cb(const gsl_vector *xv, void *params, gsl_matrix *J)
{
    fit_ctx *x = params;
    int p = x->res->npar;
    double par[IMD_FIT_MAXPAR] = {0};
    for (int j = 0; j < p; j++)
        par[j] = gsl_vector_get(xv, (size_t)j);
    if (!x->have_last || memcmp(par, x->last_x, sizeof(double) * (size_t)p) != 0)
        if (f_cb(xv, x, x->last_f) != GSL_SUCCESS)
            return GSL_EBADFUNC;
    for (int j = 0; j < p; j++) {
        int central = x->res->ch[j] < IMD_KIN_AX;
        double keep = par[j];
        par[j] = keep + x->h[j];
        if ((x->failed = run(x, par, &x->scratch)) != IMD_OK)
            return GSL_EBADFUNC;
        residuals(x, &x->scratch, x->fd_f);
        gsl_vector_view col = gsl_matrix_column(J, (size_t)j);
        gsl_vector_memcpy(&col.vector, x->fd_f);
        if (central) {
            par[j] = keep - x->h[j];
            if ((x->failed = run(x, par, &x->scratch)) != IMD_OK)
                return GSL_EBADFUNC;
            residuals(x, &x->scratch, x->fd_f);
            gsl_vector_sub(&col.vector, x->fd_f);
            gsl_vector_scale(&col.vector, 0.5 / x->h[j]);
        } else {
            gsl_vector_sub(&col.vector, x->last_f);
            gsl_vector_scale(&col.vector, 1 / x->h[j]);
        }
        par[j] = keep;
    }
    return GSL_SUCCESS;
}

/* ---- the statistics --------------------------------------------------------------------- */

static double rms_of(const double *r, size_t m)
{
    double s = 0;
    for (size_t i = 0; i < m; i++)
        s += r[i] * r[i];
    return m ? sqrt(s / (double)m) : NAN;
}

/* (J'J)^-1 into Minv; IMD_EINPUT if J'J is singular. */
static imd_status normal_inverse(const fit_ctx *x, const gsl_matrix *J, gsl_matrix *Minv)
{
    gsl_blas_dgemm(CblasTrans, CblasNoTrans, 1, J, J, 0, Minv);
    if (gsl_linalg_cholesky_decomp1(Minv) != GSL_SUCCESS ||
        gsl_linalg_cholesky_invert(Minv) != GSL_SUCCESS)
        return imd_err_set(x->err, IMD_EINPUT, NULL, 0,
                           "J'J is not positive definite: singular Jacobian, no fit");
    return IMD_OK;
}

/* Whether the residuals can see every free correction and tell them apart:
 * the standard error each would have from the residuals alone (white, with
 * the correlations: s^2 (J'J)^-1) must stay below the size of the largest
 * corrections the seed found, 1 m/s^2 for an accelerometer (-1.16 m/s^2,
 * Sec. 3.8.8) and 0.1 rad/s for a gyro (0.07 rad/s, App. C5.2.1); beyond it,
 * the data do not determine the correction (a singular Jacobian, or nearly).
 * IMD_EINPUT naming the correction, and the one it cannot be told from. */
static imd_status identifiable(const fit_ctx *x, const gsl_matrix *J, const gsl_vector *f)
{
    const imd_fit_result *r = x->res;
    size_t p = (size_t)r->npar, n = J->size1;
    double m[IMD_FIT_MAXPAR * IMD_FIT_MAXPAR];
    gsl_matrix_view M = gsl_matrix_view_array(m, p, p);
    double s = gsl_blas_dnrm2(f) / sqrt((double)(n - p));
    int singular = normal_inverse(x, J, &M.matrix) != IMD_OK;
    for (size_t j = 0; j < p; j++) {
        gsl_vector_const_view c = gsl_matrix_const_column(J, j);
        double limit = r->ch[j] < IMD_KIN_AX ? 0.1 : 1, norm = gsl_blas_dnrm2(&c.vector);
        const char *name = imd_kin_channel[r->ch[j]];
        if (!(norm > 0) || s / norm > limit)
            return imd_err_set(x->err, IMD_EINPUT, NULL, 0,
                               "the residuals do not see the correction of %s (standard error "
                               "%.3g alone): singular Jacobian, no fit",
                               name, norm > 0 ? s / norm : INFINITY);
        if (!singular && s * sqrt(m[j * p + j]) <= limit)
            continue;
        size_t k = j; /* the correction it is most alike: the columns' cosine */
        double best = -1;
        for (size_t i = 0; i < p; i++) {
            gsl_vector_const_view ci = gsl_matrix_const_column(J, i);
            double dot;
            gsl_blas_ddot(&c.vector, &ci.vector, &dot);
            dot = fabs(dot) / (norm * gsl_blas_dnrm2(&ci.vector));
            if (i != j && dot > best)
                best = dot, k = i;
        }
        if (singular)
            return imd_err_set(x->err, IMD_EINPUT, NULL, 0,
                               "the residuals cannot tell the correction of %s from the others' "
                               "(J'J is singular; most alike: %s): no fit",
                               name, imd_kin_channel[r->ch[k]]);
        return imd_err_set(x->err, IMD_EINPUT, NULL, 0,
                           "the residuals cannot tell the correction of %s from the others' "
                           "(standard error %.3g; most alike: %s, cosine %.3f): nearly singular "
                           "Jacobian, no fit",
                           name, s * sqrt(m[j * p + j]), imd_kin_channel[r->ch[k]], best);
    }
    return IMD_OK;
}

/* A channel's white-noise level over [t0, t1]: its fourth differences have 70
 * times the variance of white noise, while a swing of 0.2 Hz sampled at 10 Hz
 * keeps only (2 pi 0.02)^4 = 2.5e-5 of its amplitude in them.  What stays is
 * the sensor's noise, its quantisation and, in the gyros, the hysteresis
 * rule's one-sample errors at reversals. */
static double noise_level(const imd_kin_signals *sig, int k, double t0, double t1)
{
    const double *x = sig->x[k];
    double s = 0;
    size_t m = 0;
    for (size_t i = 2; i + 2 < sig->n; i++) {
        if (!in(sig->t[i], t0, t1))
            continue;
        double d = x[i - 2] - 4 * x[i - 1] + 6 * x[i] - 4 * x[i + 1] + x[i + 2];
        s += d * d;
        m++;
    }
    return m ? sqrt(s / (70.0 * (double)m)) : 0;
}

/* The fit's share of the covariance: Morelli and Klein's correction of the
 * least-squares covariance for coloured residuals,
 * (J'J)^-1 [sum_ij J_i' R(i-j) J_j] (J'J)^-1, R the residuals' autocovariance
 * estimated within each group (J. Guidance, Control and Dynamics 20(1),
 * 1997, 74-80; SIDPAC's m_colores).  It takes in what the residuals show: the
 * swing the model leaves, the Pitot's noise.  And the white-residual
 * s^2 (J'J)^-1, for comparison. */
static void fit_covariance(const fit_ctx *x, const gsl_matrix *J, const gsl_matrix *Minv,
                           const gsl_vector *f, gsl_matrix *C, imd_fit_result *r, double *R)
{
    size_t p = (size_t)r->npar, n = J->size1;
    double S[IMD_FIT_MAXPAR * IMD_FIT_MAXPAR] = {0}, T[IMD_FIT_MAXPAR * IMD_FIT_MAXPAR];
    gsl_matrix_view Sv = gsl_matrix_view_array(S, p, p), Tv = gsl_matrix_view_array(T, p, p);
    double ss = 0;
    long dof = (long)n - r->npar; /* and one for each group's mean */
    for (size_t i = 0; i < n; i++)
        ss += gsl_vector_get(f, i) * gsl_vector_get(f, i);
    size_t at = 0;
    for (int g = 0; g < IMD_FIT_NGROUPS; g++) {
        if (!(x->f->weight[g] > 0))
            continue;
        dof -= g != IMD_FIT_PITOT;
        size_t m = (size_t)r->n[g];
        const double *e = gsl_vector_const_ptr(f, at);
        for (size_t k = 0; k < m; k++) {
            double s = 0;
            for (size_t i = 0; i + k < m; i++)
                s += e[i] * e[i + k];
            R[k] = s / (double)m;
        }
        for (size_t i = 0; i < m; i++)
            for (size_t j = 0; j < m; j++) {
                double w = R[i > j ? i - j : j - i];
                for (size_t a = 0; a < p; a++)
                    for (size_t b = 0; b < p; b++)
                        S[a * p + b] +=
                            gsl_matrix_get(J, at + i, a) * w * gsl_matrix_get(J, at + j, b);
            }
        at += m;
    }
    gsl_blas_dgemm(CblasNoTrans, CblasNoTrans, 1, Minv, &Sv.matrix, 0, &Tv.matrix);
    gsl_blas_dgemm(CblasNoTrans, CblasNoTrans, 1, &Tv.matrix, Minv, 0, C);
    double s2 = dof > 0 ? ss / (double)dof : NAN;
    for (size_t a = 0; a < p; a++) {
        r->se_white[a] = sqrt(s2 * gsl_matrix_get(Minv, a, a));
        r->se_fit[a] = sqrt(gsl_matrix_get(C, a, a));
    }
}

/* The sensors' share, which the residuals cannot show whole: an error of the
 * attitude reads as an accelerometer bias of g times the tilt, and the
 * accelerometers' noise integrates to a random walk that the window's mean
 * and a bias partly absorb.  So it is propagated, by Monte Carlo: each
 * realisation adds white noise at each channel's level (noise_level, over
 * the rigid-body window) to every sample, and the film's uncertainty to the
 * initial phi and theta, runs the kinematics at the fitted corrections and
 * takes the linearised change of the fit, -(J'J)^-1 J' dr.  The realisations'
 * mean square is the covariance (their mean is zero by construction).  The
 * generator (GSL's mt19937) starts from one seed, so that the output is the
 * same on every run. */
static imd_status sensor_covariance(fit_ctx *x, const gsl_matrix *J, const gsl_matrix *Minv,
                                    const gsl_vector *f, gsl_matrix *C)
{
    imd_fit_result *r = x->res;
    imd_kin_signals *sig = x->sig, noisy = {0};
    size_t p = (size_t)r->npar, n = sig->n;
    double *buf = malloc(IMD_KIN_NCH * n * sizeof *buf), *xs[IMD_KIN_NCH] = {0};
    double g[IMD_FIT_MAXPAR], d[IMD_FIT_MAXPAR];
    gsl_vector_view gv = gsl_vector_view_array(g, p), dv = gsl_vector_view_array(d, p);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    imd_status st = IMD_OK;
    gsl_matrix_set_zero(C);
    if (!buf || !rng) {
        st = imd_err_set(x->err, IMD_ENOMEM, NULL, 0, "out of memory");
        goto done;
    }
    gsl_rng_set(rng, 14);
    for (int k = 0; k < IMD_KIN_NCH; k++)
        if (k != IMD_KIN_DP || sig->have_dp)
            xs[k] = buf + (size_t)k * n;
    double phi0 = x->cfg.phi0, theta0 = x->cfg.theta0;
    for (int m = 0; m < x->f->mc; m++) {
        for (int k = 0; k < IMD_KIN_NCH; k++)
            for (size_t i = 0; xs[k] && i < n; i++)
                xs[k][i] = sig->x[k][i] + gsl_ran_gaussian(rng, r->noise[k]);
        x->cfg.phi0 = phi0 + gsl_ran_gaussian(rng, x->f->attitude_sd);
        x->cfg.theta0 = theta0 + gsl_ran_gaussian(rng, x->f->attitude_sd);
        if ((st = imd_kin_signals_init(&noisy, n, sig->t, xs, x->err)) != IMD_OK)
            break;
        /* (the record's name and lines, lent for a message) */
        memcpy(noisy.name, sig->name, sizeof noisy.name);
        noisy.line = sig->line;
        x->sig = &noisy;
        st = run(x, r->value, &x->scratch);
        x->sig = sig;
        noisy.line = NULL;
        imd_kin_signals_free(&noisy);
        if (st && x->err) {
            /* a realisation, not the record, failed: say which */
            char cause[IMD_ERR_MSG], file[sizeof x->err->file];
            memcpy(cause, x->err->msg, sizeof cause);
            memcpy(file, x->err->file, sizeof file);
            imd_err_set(x->err, st, file[0] ? file : NULL, x->err->line,
                        "in realisation %d of %d of the sensors' noise and the initial attitude "
                        "(the standard errors): %s", m + 1, x->f->mc, cause);
        }
        if (st)
            break;
        residuals(x, &x->scratch, x->fd_f);
        gsl_vector_sub(x->fd_f, f);
        gsl_blas_dgemv(CblasTrans, 1, J, x->fd_f, 0, &gv.vector);
        gsl_blas_dgemv(CblasNoTrans, -1, Minv, &gv.vector, 0, &dv.vector);
        gsl_blas_dger(1.0 / x->f->mc, &dv.vector, &dv.vector, C);
    }
    x->cfg.phi0 = phi0, x->cfg.theta0 = theta0;
done:
    gsl_rng_free(rng);
    free(buf);
    return st;
}

/* Both shares, the standard errors and the correlations. */
static imd_status covariance(fit_ctx *x, const gsl_matrix *J, const gsl_vector *f,
                             imd_fit_result *r)
{
    size_t p = (size_t)r->npar;
    double m[IMD_FIT_MAXPAR * IMD_FIT_MAXPAR], c[IMD_FIT_MAXPAR * IMD_FIT_MAXPAR],
        cs[IMD_FIT_MAXPAR * IMD_FIT_MAXPAR];
    gsl_matrix_view M = gsl_matrix_view_array(m, p, p), C = gsl_matrix_view_array(c, p, p),
                    Cs = gsl_matrix_view_array(cs, p, p);
    double *R = malloc(J->size1 * sizeof *R);
    if (!R)
        return imd_err_set(x->err, IMD_ENOMEM, NULL, 0, "out of memory");
    imd_status st = normal_inverse(x, J, &M.matrix);
    if (!st) {
        fit_covariance(x, J, &M.matrix, f, &C.matrix, r, R);
        st = sensor_covariance(x, J, &M.matrix, f, &Cs.matrix);
    }
    free(R);
    if (st)
        return st;
    for (size_t a = 0; a < p; a++)
        r->se_sensors[a] = sqrt(cs[a * p + a]);
    gsl_matrix_add(&C.matrix, &Cs.matrix);
    for (size_t a = 0; a < p; a++)
        r->se[a] = sqrt(c[a * p + a]);
    for (size_t a = 0; a < p; a++)
        for (size_t b = 0; b < p; b++)
            r->corr[a][b] = c[a * p + b] / (r->se[a] * r->se[b]);
    return IMD_OK;
}

static void group_stats(const fit_ctx *x, const imd_fit_track *k, double *rms, double *cost,
                        double *buf)
{
    double ss = 0;
    size_t n = 0;
    for (int g = 0; g < IMD_FIT_NGROUPS; g++) {
        size_t m = group_residuals(k, g, buf);
        rms[g] = rms_of(buf, m);
        if (x->f->weight[g] > 0 && m) {
            ss += rms[g] * rms[g] * (double)m * x->f->weight[g] * x->f->weight[g];
            n += m;
        }
    }
    *cost = n ? sqrt(ss / (double)n) : NAN;
}

/* The Gauss-Newton step from where the solver stands, -(J'J)^-1 J'f, in
 * tolerances: a hundredth of each correction's finite-difference step
 * (1e-5 m/s^2, 1e-6 rad/s: a thousandth of the seed's precision, far below
 * any standard error, above the floor the forward differences leave, about
 * 1e-6 m/s^2 on the demo drop).  It estimates how far the solver still is
 * from the minimum, at no cost in runs.  INFINITY when J'J is singular. */
static double remaining(const fit_ctx *x, gsl_multifit_nlinear_workspace *w)
{
    size_t p = (size_t)x->res->npar;
    double A[IMD_FIT_MAXPAR * IMD_FIT_MAXPAR], b[IMD_FIT_MAXPAR], d = 0;
    gsl_matrix_view Av = gsl_matrix_view_array(A, p, p);
    gsl_vector_view bv = gsl_vector_view_array(b, p);
    const gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    gsl_blas_dgemm(CblasTrans, CblasNoTrans, 1, J, J, 0, &Av.matrix);
    gsl_blas_dgemv(CblasTrans, -1, J, gsl_multifit_nlinear_residual(w), 0, &bv.vector);
    if (gsl_linalg_cholesky_decomp1(&Av.matrix) != GSL_SUCCESS ||
        gsl_linalg_cholesky_svx(&Av.matrix, &bv.vector) != GSL_SUCCESS)
        return INFINITY;
    for (size_t j = 0; j < p; j++)
        d = fmax(d, fabs(b[j]) / (1e-2 * x->h[j]));
    return d;
}

/* Trust-region iterations until the remaining Gauss-Newton step is within
 * the tolerances.  When no step reduces the residuals any more and the
 * remaining step is within ten tolerances, the fit stands at the
 * integration's noise floor: converged too. */
static int iterate(fit_ctx *x, gsl_multifit_nlinear_workspace *w)
{
    for (int it = 0; it < x->f->max_iter; it++) {
        double d = remaining(x, w);
        if (d <= 1)
            return GSL_SUCCESS;
        int rc = gsl_multifit_nlinear_iterate(w);
        if (rc == GSL_ENOPROG && remaining(x, w) <= 10)
            return GSL_SUCCESS;
        if (rc != GSL_SUCCESS)
            return rc;
    }
    return remaining(x, w) <= 1 ? GSL_SUCCESS : GSL_EMAXITER;
}

/* ---- the fit ---------------------------------------------------------------------------- */

void imd_fit_free(imd_fit_result *res)
{
    track_free(&res->track_start);
    track_free(&res->track_fit);
}

imd_status imd_fit_run(const imd_kin_config *cfg, imd_kin_signals *sig, const imd_fit_config *f,
                       imd_fit_result *res, imd_err *err)
{
    memset(res, 0, sizeof *res);
    fit_ctx x = {.cfg = *cfg, .sig = sig, .f = f, .res = res, .err = err};
    gsl_multifit_nlinear_workspace *w = NULL;
    double *buf = NULL;
    imd_status st = IMD_OK;
    for (int k = IMD_KIN_P; k <= IMD_KIN_AZ; k++)
        if (f->free[k]) {
            res->ch[res->npar] = k;
            res->start[res->npar] = cfg->bias[k];
            /* steps small enough for the rates' effect to stay linear, large
             * enough to stand far above the integration's tolerances */
            x.h[res->npar++] = k < IMD_KIN_AX ? 1e-4 : 1e-3;
        }
    if (!res->npar)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "no correction is free");
    double t_end = sig->t[sig->n - 1] - 0.2; /* kin's last output (Sec. 3.8.5) */
    if (!(t_end >= sig->t[0]))
        return imd_err_set(err, IMD_EINPUT, NULL, 0, "the record is too short for kin");
    size_t cap = (size_t)((t_end - sig->t[0]) / cfg->step + 1e-9) + 2;
    if (track_alloc(&res->track_start, cap) || track_alloc(&res->track_fit, cap) ||
        track_alloc(&x.scratch, cap) || !(buf = malloc(cap * sizeof *buf)))
        goto oom;
    if ((st = run(&x, res->start, &res->track_start)) != IMD_OK)
        goto done;
    const imd_fit_track *k0 = &res->track_start;
    x.rows = k0->n;
    res->t_first = k0->t[0], res->t_last = k0->t[k0->n - 1];
    for (size_t i = 0; i < k0->n; i++)
        for (int g = 0; g < IMD_FIT_NGROUPS; g++)
            res->n[g] += k0->group[i] >> g & 1;
    for (int g = 0; g < IMD_FIT_NGROUPS; g++) {
        if (!(f->weight[g] > 0))
            continue;
        if (res->n[g] < f->min_rows) {
            if (g == IMD_FIT_PITOT && !sig->have_dp)
                st = imd_err_set(err, IMD_EINPUT, NULL, 0,
                                 "too few valid Pitot samples: the stream has no %s (no fit)",
                                 imd_kin_channel[IMD_KIN_DP]);
            else if (g == IMD_FIT_PITOT)
                st = imd_err_set(err, IMD_EINPUT, NULL, 0,
                                 "too few valid Pitot samples: %ld rows with dp > 0 after the "
                                 "substitution window, %ld needed (no fit)",
                                 res->n[g], f->min_rows);
            else
                st = imd_err_set(err, IMD_EINPUT, NULL, 0,
                                 "the rigid-body window %g-%g s holds %ld rows, %ld needed (no "
                                 "fit)",
                                 fmax(f->drift_t0, res->t_first), fmin(f->drift_t1, res->t_last),
                                 res->n[g], f->min_rows);
            goto done;
        }
        x.n += (size_t)res->n[g];
    }
    if (x.n <= (size_t)res->npar) {
        st = imd_err_set(err, IMD_EINPUT, NULL, 0, "%zu residuals for %d corrections: no fit",
                         x.n, res->npar);
        goto done;
    }
    group_stats(&x, k0, res->rms_start, &res->cost_start, buf);
    res->fallen_start = k0->Z[k0->n - 1] - k0->Z[0];

    x.last_f = gsl_vector_alloc(x.n);
    x.fd_f = gsl_vector_alloc(x.n);
    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, x.n, (size_t)res->npar);
    if (!x.last_f || !x.fd_f || !w)
        goto oom;
    gsl_multifit_nlinear_fdf fdf = {.f = f_cb, .df = df_cb, .fvv = NULL, .n = x.n,
                                    .p = (size_t)res->npar, .params = &x};
    gsl_vector_view x0 = gsl_vector_view_array(res->start, (size_t)res->npar);
    int rc = gsl_multifit_nlinear_init(&x0.vector, &fdf, w);
    if (x.failed) {
        st = x.failed;
        goto done;
    }
    /* a correction the residuals cannot see stops the fit before it wanders */
    if (rc == GSL_SUCCESS &&
        (st = identifiable(&x, gsl_multifit_nlinear_jac(w), gsl_multifit_nlinear_residual(w))) !=
            IMD_OK)
        goto done;
    if (rc == GSL_SUCCESS)
        rc = iterate(&x, w);
    res->iterations = (long)gsl_multifit_nlinear_niter(w);
    if (x.failed) {
        st = x.failed;
        goto done;
    }
    if (rc == GSL_EMAXITER) {
        st = imd_err_set(err, IMD_EINPUT, NULL, 0,
                         "the fit did not converge in %d iteration%s (%ld runs of the "
                         "kinematics): no result",
                         f->max_iter, f->max_iter == 1 ? "" : "s", res->runs);
        goto done;
    }
    if (rc != GSL_SUCCESS) {
        st = imd_err_set(err, IMD_EINPUT, NULL, 0,
                         "the fit made no progress after %ld iteration%s (GSL: %s): no result",
                         res->iterations, res->iterations == 1 ? "" : "s", gsl_strerror(rc));
        goto done;
    }
    const gsl_vector *xf = gsl_multifit_nlinear_position(w);
    for (int j = 0; j < res->npar; j++)
        res->value[j] = gsl_vector_get(xf, (size_t)j);
    const gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    const gsl_vector *fr = gsl_multifit_nlinear_residual(w);
    for (int k = 0; k < IMD_KIN_NCH; k++)
        res->noise[k] = noise_level(sig, k, f->drift_t0, f->drift_t1);
    if ((st = identifiable(&x, J, fr)) != IMD_OK ||
        (st = covariance(&x, J, fr, res)) != IMD_OK)
        goto done;
    /* the fitted run itself, for the output (unless the last one was it) */
    if (!x.have_last ||
        memcmp(res->value, x.last_x, sizeof(double) * (size_t)res->npar) != 0) {
        if ((st = run(&x, res->value, &res->track_fit)) != IMD_OK)
            goto done;
    }
    const imd_fit_track *k1 = &res->track_fit;
    group_stats(&x, k1, res->rms_fit, &res->cost_fit, buf);
    res->fallen_fit = k1->Z[k1->n - 1] - k1->Z[0];
    goto done;
oom:
    st = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
done:
    if (w)
        gsl_multifit_nlinear_free(w);
    gsl_vector_free(x.last_f);
    gsl_vector_free(x.fd_f);
    track_free(&x.scratch);
    free(buf);
    return st;
}
