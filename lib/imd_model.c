#include "imd_model.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_math.h>

#include "imd_ini.h"
#include "imd_opt.h"
#include "imd_stream.h"

/* ---- the canopy coefficient table ----------------------------------------------------------- */

void imd_canopy_free(imd_canopy_table *t)
{
    char **text[] = {&t->name, &t->path};
    double **column[] = {&t->alpha, &t->cn, &t->ct, &t->cm};
    for (size_t i = 0; i < 2; i++) {
        free(*text[i]);
        *text[i] = NULL;
    }
    for (size_t i = 0; i < 4; i++) {
        free(*column[i]);
        *column[i] = NULL;
    }
    t->n = 0;
}

static char *dup_text(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

static int grow(double **a, size_t cap)
{
    double *b = realloc(*a, cap * sizeof *b);
    if (!b)
        return -1;
    *a = b;
    return 0;
}

imd_status imd_canopy_read(imd_canopy_table *t, const char *path, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    memset(t, 0, sizeof *t);
    imd_in in;
    imd_status s = imd_in_open(&in, path, err);
    if (s)
        return s;
    int col[4] = {imd_in_col(&in, "alpha_deg"), imd_in_col(&in, "C_N"), imd_in_col(&in, "C_T"),
                  imd_in_col(&in, "C_M")};
    static const char *const need[] = {"alpha_deg", "C_N", "C_T"};
    for (int i = 0; i < 3; i++)
        if (col[i] < 0) {
            s = imd_err_set(err, IMD_EINPUT, in.name, 0, "no column '%s': not a canopy table",
                            need[i]);
            goto done;
        }
    const char *ref = imd_in_meta(&in, "canopy.cm_reference");
    if (col[3] >= 0 && (!ref || strcmp(ref, "apex") != 0)) {
        s = imd_err_set(err, IMD_EINPUT, in.name, 0,
                        "a C_M column needs '#@ canopy.cm_reference apex' (the only reference "
                        "the seed's tables use)");
        goto done;
    }
    const char *name = imd_in_meta(&in, "canopy.name");
    t->name = dup_text(name ? name : in.name);
    t->path = dup_text(in.name);
    if (!t->name || !t->path)
        goto oom;
    size_t cap = 0;
    int r;
    while ((r = imd_in_row(&in, err)) > 0) {
        if (t->n == cap) {
            cap = cap ? 2 * cap : 32;
            if (grow(&t->alpha, cap) || grow(&t->cn, cap) || grow(&t->ct, cap) ||
                (col[3] >= 0 && grow(&t->cm, cap)))
                goto oom;
        }
        double *dst[4] = {&t->alpha[t->n], &t->cn[t->n], &t->ct[t->n],
                          col[3] >= 0 ? &t->cm[t->n] : NULL};
        for (int i = 0; i < 4; i++) {
            int missing;
            if (!dst[i])
                continue;
            if ((s = imd_in_double(&in, (size_t)col[i], dst[i], &missing, err)))
                goto done;
            if (missing) {
                s = imd_err_set(err, IMD_EINPUT, in.name, in.row_line,
                                "column '%s' is empty: a table has no gaps", in.cols[col[i]]);
                goto done;
            }
        }
        if (t->ct[t->n] < 0) {
            s = imd_err_set(err, IMD_EINPUT, in.name, in.row_line,
                            "C_T %g below 0: a canopy's tangential force is a drag", t->ct[t->n]);
            goto done;
        }
        t->alpha[t->n] *= M_PI / 180;
        if (t->n && !(t->alpha[t->n] > t->alpha[t->n - 1])) {
            s = imd_err_set(err, IMD_EINPUT, in.name, in.row_line,
                            "alpha_deg %g does not follow %g: it must increase",
                            t->alpha[t->n] * 180 / M_PI, t->alpha[t->n - 1] * 180 / M_PI);
            goto done;
        }
        t->n++;
    }
    if (r < 0) {
        s = err->status;
        goto done;
    }
    /* the model reads the table at the resultant angle of attack, 0-90 deg (Sec. 2.4.4.1) */
    if (t->n < 2 || t->alpha[0] != 0 || fabs(t->alpha[t->n - 1] - M_PI / 2) > 1e-12) {
        s = imd_err_set(err, IMD_EINPUT, in.name, 0,
                        "the table must cover alpha from 0 to 90 deg (%zu rows)", t->n);
        goto done;
    }
    t->alpha[t->n - 1] = M_PI / 2;
    goto done;
oom:
    s = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
done:
    imd_in_close(&in);
    if (s)
        imd_canopy_free(t);
    return s;
}

void imd_canopy_eval(const imd_canopy_table *t, double alpha, double *cn, double *ct, double *cm)
{
    /* linear between rows; the grid is short, so a bisection is as quick as any */
    size_t lo = 0, hi = t->n - 1;
    alpha = fmax(0, fmin(t->alpha[hi], alpha));
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (t->alpha[mid] <= alpha)
            lo = mid;
        else
            hi = mid;
    }
    double f = (alpha - t->alpha[lo]) / (t->alpha[hi] - t->alpha[lo]);
    *cn = t->cn[lo] + f * (t->cn[hi] - t->cn[lo]);
    *ct = t->ct[lo] + f * (t->ct[hi] - t->ct[lo]);
    *cm = t->cm ? t->cm[lo] + f * (t->cm[hi] - t->cm[lo]) : 0;
}

/* ---- configuration files: one table of keys ------------------------------------------------- */

enum kind { NUM, DEG, VEC3, WORD, TEXT, ZERO };
enum { ANY = 0, POS = 1, NONNEG = 2, REQ = 4, TOL = 8 };

typedef struct key {
    const char *section, *name;
    enum kind kind;
    int group;       /* 0: the model, 1: the initial conditions */
    size_t off;
    unsigned flags;
    double bound;    /* |value| at most this (in the file's unit) */
    const char *words;
} key;

#define M(f) 0, offsetof(imd_model, f)
#define I(f) 1, offsetof(imd_sim_ic, f)
static const key model_keys[] = {
    {"model", "name", TEXT, M(name), 0, 0, NULL},
    {"canopy", "diameter_m", NUM, M(D_p), REQ | POS, 1e3, NULL},
    {"canopy", "height_m", NUM, M(h_c), REQ | POS, 1e3, NULL},
    {"canopy", "mass_kg", NUM, M(m_c), REQ | POS, 1e6, NULL},
    {"canopy", "centre_z_m", NUM, M(z_C), REQ, 1e3, NULL},
    {"canopy", "base_z_m", NUM, M(z_base), REQ, 1e3, NULL},
    {"canopy", "cp_z_m", NUM, M(z_cp), 0, 1e3, NULL},
    {"canopy", "table", TEXT, M(table_path), REQ, 0, NULL},
    {"lines", "length_m", NUM, M(l_L), REQ | POS, 1e3, NULL},
    {"lines", "mass_kg", NUM, M(m_L), REQ | NONNEG, 1e6, NULL},
    {"lines", "centre_z_m", NUM, M(z_L), REQ, 1e3, NULL},
    {"lines", "inertia_zz", WORD, M(lines_izz_printed), 0, 0, "frustum printed"},
    {"store", "diameter_m", NUM, M(d_s), REQ | POS, 1e3, NULL},
    {"store", "length_m", NUM, M(l_s), REQ | POS, 1e3, NULL},
    {"store", "mass_kg", NUM, M(m_s), REQ | POS, 1e6, NULL},
    {"store", "centre_z_m", NUM, M(z_S), REQ, 1e3, NULL},
    {"store", "nose_z_m", NUM, M(z_nose), REQ, 1e3, NULL},
    {"store", "C_T", NUM, M(C_Ts), REQ | NONNEG, 1e3, NULL},
    {"store", "C_N", NUM, M(C_Ns), REQ | NONNEG, 1e3, NULL},
    {"points", "imu_z_m", NUM, M(z_imu), REQ, 1e3, NULL},
    {"added_mass", "K11", NUM, M(K11), REQ | NONNEG, 1e3, NULL},
    {"added_mass", "K33", NUM, M(K33), REQ | NONNEG, 1e3, NULL},
    {"added_mass", "K55", NUM, M(K55), REQ | NONNEG, 1e3, NULL},
    {"added_mass", "K15", ZERO, M(K11), 0, 0, NULL}, /* only 0: stored nowhere */
    {"aerodynamics", "damping_lp", NUM, M(lp), REQ, 1e3, NULL},
    {"aerodynamics", "moment", WORD, M(moment), 0, 0, "couple measured both"},
    {"aerodynamics", "alpha", WORD, M(alpha_def), 0, 0, "atan2 printed"},
    {"environment", "g_m_s2", NUM, M(g), REQ | POS, 1e3, NULL},
    {"environment", "rho_kg_m3", NUM, M(rho), REQ | POS, 1e4, NULL},
    {"environment", "wind_m_s", VEC3, M(wind), 0, 1e3, NULL},
    {"run", "end_s", NUM, M(t_end), REQ, 1e6, NULL},
    {"run", "step_s", NUM, M(step), REQ | POS, 1e4, NULL},
    {"run", "rtol", NUM, M(rtol), REQ | POS | TOL, 1, NULL},
    {"run", "atol", NUM, M(atol), REQ | POS | TOL, 1, NULL},
    {"run", "attitude", WORD, M(euler), 0, 0, "quaternion euler"},
    {"run", "integrator", WORD, M(integrator), 0, 0, "rkck msadams rk8pd"},
};
/* kin's --ic file (docs/kin.md), and a model file's own [initial_conditions] */
static const key ic_keys[] = {
    {"initial_conditions", "t_s", NUM, I(t), REQ, 1e6, NULL},
    {"initial_conditions", "point_z_m", NUM, I(point_z), REQ, 1e3, NULL},
    {"initial_conditions", "phi_deg", DEG, I(phi), REQ, 1e4, NULL},
    {"initial_conditions", "theta_deg", DEG, I(theta), REQ, 1e4, NULL},
    {"initial_conditions", "psi_deg", DEG, I(psi), REQ, 1e4, NULL},
    {"initial_conditions", "u_m_s", NUM, I(u), REQ, 1e4, NULL},
    {"initial_conditions", "v_m_s", NUM, I(v), REQ, 1e4, NULL},
    {"initial_conditions", "w_m_s", NUM, I(w), REQ, 1e4, NULL},
    {"initial_conditions", "p_rad_s", NUM, I(p), REQ, 1e3, NULL},
    {"initial_conditions", "q_rad_s", NUM, I(q), REQ, 1e3, NULL},
    {"initial_conditions", "r_rad_s", NUM, I(r), REQ, 1e3, NULL},
    {"initial_conditions", "X_m", NUM, I(X), REQ, 1e7, NULL},
    {"initial_conditions", "Y_m", NUM, I(Y), REQ, 1e7, NULL},
    {"initial_conditions", "Z_m", NUM, I(Z), REQ, 1e7, NULL},
};
#undef M
#undef I
enum { NMODEL = sizeof model_keys / sizeof model_keys[0], NIC = sizeof ic_keys / sizeof ic_keys[0] };

typedef struct reader {
    const key *keys[2];
    size_t nkeys[2];
    void *base[2];            /* the struct each group's keys are stored in */
    long seen[NMODEL > NIC ? NMODEL : NIC][2]; /* the line each key was given on */
    const char *path;
    long line;
    imd_err *err;
    int failed;
    long first_ic_line;
} reader;

static int refuse(reader *r, const char *section, const char *name, const char *why,
                  const char *what)
{
    if (!r->failed)
        imd_err_set(r->err, IMD_EINPUT, r->path, r->line, "[%s] %s: %s%s", section, name, why,
                    what ? what : "");
    r->failed = 1;
    return 0;
}

static int store_value(reader *r, const key *k, const char *section, const char *name,
                       const char *value)
{
    char *at = (char *)r->base[k->group] + k->off;
    if (k->kind == TEXT) {
        char *d = dup_text(value);
        if (!d) {
            imd_err_set(r->err, IMD_ENOMEM, NULL, 0, "out of memory");
            r->failed = 1;
            return 0;
        }
        free(*(char **)at);
        *(char **)at = d;
        return 1;
    }
    if (k->kind == WORD) {
        int i = imd_word_index(k->words, value, strlen(value));
        if (i < 0)
            return refuse(r, section, name, "not one of: ", k->words);
        *(int *)at = i;
        return 1;
    }
    int n = k->kind == VEC3 ? 3 : 1;
    double v[3];
    int whole = imd_ini_decimals(value, n, v);
    if (whole < 0) {
        imd_err_set(r->err, IMD_ENOMEM, NULL, 0, "out of memory");
        r->failed = 1;
        return 0;
    }
    if (k->kind == ZERO) { /* K15: the centralised equations have none (Sec. 2.3.1) */
        return whole && v[0] == 0
                   ? 1
                   : refuse(r, section, name,
                            "the centralised equations need 0 (Sec. 2.3.1): O lies at the "
                            "centre of added mass",
                            NULL);
    }
    if (!whole)
        return refuse(r, section, name, n == 1 ? "not a number" : "not three numbers", NULL);
    for (int i = 0; i < n; i++) {
        if ((k->flags & POS) && !(v[i] > 0))
            return refuse(r, section, name, "must be positive", NULL);
        if ((k->flags & NONNEG) && !(v[i] >= 0))
            return refuse(r, section, name, "must not be negative", NULL);
        if (k->bound > 0 && fabs(v[i]) > k->bound)
            return refuse(r, section, name, "out of any physical range", NULL);
        if ((k->flags & TOL) && v[i] < 1e-14) /* beyond what doubles can hold to */
            return refuse(r, section, name, "a tolerance below 1e-14", NULL);
        if (k->kind == DEG)
            v[i] *= M_PI / 180;
    }
    memcpy(at, v, (size_t)n * sizeof *v);
    return 1;
}

static int handle(void *user, const char *section, const char *name, const char *value)
{
    reader *r = user;
    if (r->failed)
        return 0;
    for (int g = 0; g < 2; g++)
        for (size_t i = 0; i < r->nkeys[g]; i++) {
            const key *k = &r->keys[g][i];
            if (strcmp(k->section, section) != 0 || strcmp(k->name, name) != 0)
                continue;
            if (r->seen[i][g])
                return refuse(r, section, name, "given twice", NULL);
            r->seen[i][g] = r->line;
            if (g == 1 && !r->first_ic_line)
                r->first_ic_line = r->line;
            return store_value(r, k, section, name, value);
        }
    return refuse(r, section, name, "unknown section or key", NULL);
}

/* Parse `path` into the groups given; IMD_OK when every line was a known key. */
static imd_status parse(reader *r, const char *path, const char *what, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    r->path = path;
    r->err = err;
    /* imd_ini stops at the first fault: a bad line, or one the handler refused */
    return imd_ini_parse(path, what, handle, r, &r->line, err);
}

static imd_status require(const reader *r, int g, const char *path, const char *what,
                          imd_err *err)
{
    for (size_t i = 0; i < r->nkeys[g]; i++)
        if ((r->keys[g][i].flags & REQ) && !r->seen[i][g])
            return imd_err_set(err, IMD_EINPUT, path, 0, "missing key [%s] %s%s",
                               r->keys[g][i].section, r->keys[g][i].name, what);
    return IMD_OK;
}

imd_status imd_sim_ic_read(imd_sim_ic *ic, const char *path, imd_err *err)
{
    memset(ic, 0, sizeof *ic);
    reader r = {.keys = {model_keys, ic_keys}, .nkeys = {0, NIC}, .base = {NULL, ic}};
    imd_status s = parse(&r, path, "initial conditions", err);
    if (s)
        return s;
    if (!r.first_ic_line)
        return imd_err_set(err, IMD_EINPUT, path, 0,
                           "no [initial_conditions] keys: not kin's --ic file");
    ic->source = path, ic->line = r.seen[1][1]; /* where point_z_m was given */
    return require(&r, 1, path, ": not kin's --ic file", err);
}

/* ---- the model ------------------------------------------------------------------------------ */

void imd_model_free(imd_model *m)
{
    free(m->name);
    free(m->path);
    free(m->table_path);
    imd_canopy_free(&m->table);
    memset(m, 0, sizeof *m);
}

void imd_model_derive(imd_model *m)
{
    double D2 = m->D_p * m->D_p, ds2 = m->d_s * m->d_s;
    /* Sec. 2.3.3: canopy a hemispherical shell (2.18), the lines a conical frustum shell
     * (2.19), the store a solid cylinder (2.20); the parallel-axis terms m_i z_i^2 */
    double Ic = 0.02 * m->m_c * D2, IL = m->m_L * m->l_L * m->l_L / 12,
           Is = m->m_s * m->l_s * m->l_s / 12;
    double IzzL = m->lines_izz_printed ? m->m_L * (D2 + 4 * m->D_p * m->d_s - 2 * ds2) / 12
                                       : m->m_L * (D2 + m->D_p * m->d_s + ds2) / 12;
    m->m = m->m_c + m->m_L + m->m_s;
    m->K1 = m->m_c * m->z_C + m->m_L * m->z_L + m->m_s * m->z_S;
    m->Ixx = Ic + m->m_c * m->z_C * m->z_C + IL + m->m_L * m->z_L * m->z_L + Is +
             m->m_s * m->z_S * m->z_S;
    m->Izz = m->m_c * D2 / 12 + IzzL + m->m_s * ds2 / 8;
    /* Eqn 2.14: the added masses scale on a sphere of fluid of diameter D_p */
    double sphere = M_PI * m->rho * D2 * m->D_p / 6;
    m->A11 = m->K11 * sphere;
    m->A33 = m->K33 * sphere;
    m->A55 = m->K55 * M_PI * m->rho * D2 * D2 * m->D_p / 60;
    m->S_p = M_PI * D2 / 4;
}

/* Where the parts lie along the axis, in order from the apex to the nose. */
static imd_status check_geometry(const imd_model *m, imd_err *err)
{
    double apex = m->z_base - m->h_c, top = m->z_nose - m->l_s;
    /* Sec. 2.3.3: the lines run from the canopy's base to the store's top, with their mass
     * spread evenly along them; the store hangs below a canopy wider than itself */
    struct { int ok; const char *why; } rules[] = {
        {apex <= m->z_C && m->z_C <= m->z_base, "[canopy] centre_z_m lies outside the canopy"},
        {m->z_base < top, "[store] the store's top (nose_z_m - length_m) lies above the canopy base"},
        {fabs(top - m->z_base - m->l_L) <= 1e-3,
         "[lines] length_m is not the distance from the canopy's base to the store's top"},
        {fabs(m->z_L - (m->z_base + top) / 2) <= 1e-3,
         "[lines] centre_z_m is not the lines' mid-point"},
        {top < m->z_S && m->z_S < m->z_nose, "[store] centre_z_m lies outside the store"},
        {m->d_s < m->D_p, "[store] diameter_m is not less than the canopy's"},
        {apex <= m->z_imu && m->z_imu <= m->z_nose,
         "[points] imu_z_m lies off the body (apex to nose)"},
        {apex <= m->z_cp && m->z_cp <= m->z_base, "[canopy] cp_z_m lies outside the canopy"},
    };
    for (size_t i = 0; i < sizeof rules / sizeof rules[0]; i++)
        if (!rules[i].ok)
            return imd_err_set(err, IMD_EINPUT, m->path, 0, "%s", rules[i].why);
    if (m->moment != IMD_MOMENT_COUPLE && !m->table.cm)
        return imd_err_set(err, IMD_EINPUT, m->path, 0,
                           "[aerodynamics] moment = %s needs a C_M column, which %s has not",
                           m->moment == IMD_MOMENT_MEASURED ? "measured" : "both",
                           m->table.path);
    return IMD_OK;
}

/* The table [canopy] table names, beside the model; one that cannot be opened or read is
 * named as resolved, after where it was named (`where`, the model's file or "--set", and the
 * line: "m.ini:23: [canopy] table: ../t.csv: cannot open: ..."). */
static imd_status load_table(imd_model *m, const char *where, long line, imd_err *err)
{
    imd_canopy_free(&m->table);
    char *table = imd_ini_beside(m->path, m->table_path); /* beside the model */
    imd_status s = table ? imd_canopy_read(&m->table, table, err)
                         : imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    free(table);
    if (s == IMD_EIO) {
        char why[IMD_ERR_MSG + 256];
        imd_err_format(err, why, sizeof why);
        s = imd_err_set(err, IMD_EIO, where, line, "[canopy] table: %s", why);
    }
    return s;
}

imd_status imd_model_set(imd_model *m, const char *assignment, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    const char *dot = strchr(assignment, '.'), *eq = strchr(assignment, '=');
    if (!dot || !eq || dot > eq)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "'%s' is not SECTION.KEY=VALUE", assignment);
    reader r = {.keys = {model_keys, ic_keys}, .nkeys = {NMODEL, m->have_ic ? NIC : 0},
                .base = {m, &m->ic}, .path = "--set", .err = err};
    size_t ns = (size_t)(dot - assignment), nk = (size_t)(eq - dot - 1);
    for (int g = 0; g < 2; g++)
        for (size_t i = 0; i < r.nkeys[g]; i++) {
            const key *k = &r.keys[g][i];
            if (strlen(k->section) != ns || strncmp(k->section, assignment, ns) != 0 ||
                strlen(k->name) != nk || strncmp(k->name, dot + 1, nk) != 0)
                continue;
            if (!store_value(&r, k, k->section, k->name, eq + 1)) {
                err->status = IMD_EUSAGE;
                return IMD_EUSAGE;
            }
            if (g == 1) /* the start is now the option's */
                m->ic.source = "--set", m->ic.line = 0;
            imd_status s = k->off == offsetof(imd_model, table_path) && g == 0
                               ? load_table(m, "--set", 0, err)
                               : IMD_OK;
            if (!s && check_geometry(m, err)) {
                char why[IMD_ERR_MSG];
                snprintf(why, sizeof why, "%s", err->msg);
                s = imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--set %s': %s", assignment,
                                why);
            }
            if (!s)
                imd_model_derive(m);
            return s;
        }
    return imd_err_set(err, IMD_EUSAGE, NULL, 0, "'%.*s': no such key of a model", (int)(eq - assignment),
                       assignment);
}

imd_status imd_model_read(imd_model *m, const char *path, imd_err *err)
{
    memset(m, 0, sizeof *m);
    m->path = dup_text(path);
    if (!m->path)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    reader r = {.keys = {model_keys, ic_keys}, .nkeys = {NMODEL, NIC}, .base = {m, &m->ic}};
    imd_status s = parse(&r, path, "model configuration", err);
    if (!s)
        s = require(&r, 0, path, "", err);
    if (!s && r.first_ic_line) {
        m->have_ic = 1;
        m->ic_line = r.first_ic_line;
        m->ic.source = m->path, m->ic.line = r.seen[1][1];
        s = require(&r, 1, path, " (the section gives every initial condition or none)", err);
    }
    if (!s && !m->name && !(m->name = dup_text(path)))
        s = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    for (size_t i = 0; !s && i < NMODEL; i++) /* the key is required: it was given */
        if (model_keys[i].off == offsetof(imd_model, table_path))
            s = load_table(m, path, r.seen[i][0], err);
    if (!s)
        s = check_geometry(m, err);
    if (s) {
        imd_model_free(m);
        return s;
    }
    imd_model_derive(m);
    return IMD_OK;
}
