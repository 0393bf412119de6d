#include "imd_fftspec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "imd_flags.h"
#include "imd_num.h"
#include "imd_opt.h"

const char imd_fftspec_mode_words[] = "spectrum peaks partitions filter";
const char imd_quantity_words[] = "A B F psd Fnorm";

/* ---- options ---------------------------------------------------------------------------- */

void imd_fftspec_opts_init(imd_fftspec_opts *o)
{
    memset(o, 0, sizeof *o);
    o->mode = IMD_FFTSPEC_SPECTRUM;
    o->t0 = o->t1 = o->bias_t0 = o->bias_t1 = NAN;
    o->window = IMD_WINDOW_UNIFORM;
    o->quantities = IMD_Q_ALL;
    o->npeaks = 3;
    o->part_len = 12.5;
    o->part_step = 6.25;
    o->alias_limit = 0.05;
}

static void free_assignments(imd_assignments *a)
{
    for (int i = 0; i < a->n; i++)
        free(a->a[i].column);
    free(a->a);
    a->a = NULL;
    a->n = 0;
}

void imd_fftspec_opts_free(imd_fftspec_opts *o)
{
    for (int i = 0; i < o->ncolumns; i++)
        free(o->columns[i]);
    free(o->columns);
    o->columns = NULL;
    o->ncolumns = 0;
    free_assignments(&o->lowpass);
    free_assignments(&o->bias_to);
    free_assignments(&o->bias_add);
}

/* The items of a comma-separated list, each its own string; an empty list
 * or an empty item is refused. */
static imd_status split(const char *option, const char *list, char ***items, int *n,
                        imd_err *err)
{
    *items = NULL;
    *n = 0;
    int count = 1;
    for (const char *c = list; *c; c++)
        count += *c == ',';
    char **v = calloc((size_t)count, sizeof *v);
    if (!v)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    const char *p = list;
    for (int i = 0; i < count; i++) {
        size_t len = strcspn(p, ",");
        if (len == 0) {
            for (int k = 0; k < i; k++)
                free(v[k]);
            free(v);
            return *list ? imd_err_set(err, IMD_EUSAGE, NULL, 0,
                                       "option '--%s': '%s' has an empty item", option, list)
                         : imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s' names none",
                                       option);
        }
        if (!(v[i] = strndup(p, len))) {
            for (int k = 0; k < i; k++)
                free(v[k]);
            free(v);
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        }
        p += len + (p[len] == ',');
    }
    *items = v;
    *n = count;
    return IMD_OK;
}

/* t_s and flags are no signals: a column of them can be neither analysed nor filtered. */
static imd_status signal_column(const char *option, const char *name, imd_err *err)
{
    if (strcmp(name, "t_s") == 0)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "option '--%s': 't_s' is the time, not a signal", option);
    if (strcmp(name, "flags") == 0)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "option '--%s': 'flags' is text, not a signal", option);
    return IMD_OK;
}

static imd_status unique(const char *option, const char *const *names, int n, imd_err *err)
{
    int oom;
    const char *twice = imd_names_repeated(names, (size_t)n, &oom);
    if (oom)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    if (twice)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s': '%s' is named twice",
                           option, twice);
    return IMD_OK;
}

imd_status imd_fftspec_parse_columns(const char *option, const char *list, imd_fftspec_opts *o,
                                     imd_err *err)
{
    if (!list)
        return IMD_OK;
    char **v;
    int n;
    imd_status s = split(option, list, &v, &n, err);
    for (int i = 0; !s && i < n; i++)
        s = signal_column(option, v[i], err);
    if (!s)
        s = unique(option, (const char *const *)v, n, err);
    if (s) {
        for (int i = 0; i < n; i++)
            free(v[i]);
        free(v);
        return s;
    }
    o->columns = v;
    o->ncolumns = n;
    return IMD_OK;
}

imd_status imd_fftspec_parse_assignments(const char *option, const char *list,
                                         imd_assignments *out, imd_err *err)
{
    if (!list)
        return IMD_OK;
    char **v;
    int n;
    imd_status s = split(option, list, &v, &n, err);
    if (s)
        return s;
    out->a = calloc((size_t)n, sizeof *out->a);
    if (!out->a) {
        for (int i = 0; i < n; i++)
            free(v[i]);
        free(v);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    for (int i = 0; !s && i < n; i++) {
        char *eq = strchr(v[i], '=');
        if (!eq || eq == v[i]) {
            s = imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s': '%s' is not COL=VALUE",
                            option, v[i]);
            break;
        }
        *eq = '\0';
        double x;
        if (imd_num_read(eq + 1, &x) != IMD_NUM_OK) {
            s = imd_err_set(err, IMD_EUSAGE, NULL, 0,
                            "option '--%s': '%s' is not a finite number", option, eq + 1);
            break;
        }
        if ((s = signal_column(option, v[i], err)))
            break;
        out->a[i].column = v[i];
        out->a[i].value = x;
        v[i] = NULL;
        out->n++;
    }
    const char **names = s ? NULL : malloc((size_t)n * sizeof *names);
    if (names) {
        for (int i = 0; i < n; i++)
            names[i] = out->a[i].column;
        s = unique(option, names, n, err);
        free(names);
    } else if (!s) {
        s = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    for (int i = 0; i < n; i++)
        free(v[i]);
    free(v);
    if (s)
        free_assignments(out);
    return s;
}

imd_status imd_fftspec_parse_quantities(const char *option, const char *list, unsigned *out,
                                        imd_err *err)
{
    char **v;
    int n;
    imd_status s = split(option, list, &v, &n, err);
    if (s)
        return s;
    *out = 0;
    for (int i = 0; i < n; i++) {
        int k = imd_word_index(imd_quantity_words, v[i], strlen(v[i]));
        if (k < 0 && !s)
            s = imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s': '%s' is not one of: %s",
                            option, v[i], imd_quantity_words);
        if (k >= 0 && (*out & 1u << k) && !s)
            s = imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s': '%s' is named twice",
                            option, v[i]);
        if (k >= 0)
            *out |= 1u << k;
        free(v[i]);
    }
    free(v);
    return s;
}

imd_status imd_fftspec_parse_partition(const char *option, const char *text, double *len,
                                       double *step, imd_err *err)
{
    size_t colon = strcspn(text, ":");
    double a = 0, b = 0;
    int read = text[colon] == ':' && imd_num_read_span(text, colon, &a) == IMD_NUM_OK &&
               imd_num_read(text + colon + 1, &b) == IMD_NUM_OK;
    if (!read || !(a > 0 && a <= 1e12) || !(b > 0 && b <= 1e12))
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "option '--%s': '%s' is not LEN:STEP, two positive lengths in s",
                           option, text);
    *len = a;
    *step = b;
    return IMD_OK;
}

static int among(const imd_fftspec_opts *o, const char *name)
{
    for (int i = 0; i < o->ncolumns; i++)
        if (strcmp(o->columns[i], name) == 0)
            return 1;
    return 0;
}

/* The ends of a window in order; *ta and *tb are NAN when not given. */
static imd_status ends_in_order(const char *a, const char *b, double ta, double tb, imd_err *err)
{
    if (!isnan(ta) && !isnan(tb) && tb < ta)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s': %g s lies before --%s (%g s)",
                           b, tb, a, ta);
    return IMD_OK;
}

imd_status imd_fftspec_opts_check(const imd_fftspec_opts *o, imd_err *err)
{
    imd_status s;
    if ((s = ends_in_order("t0", "t1", o->t0, o->t1, err)) ||
        (s = ends_in_order("bias-t0", "bias-t1", o->bias_t0, o->bias_t1, err)))
        return s;
    int filters = o->lowpass.n + o->bias_to.n + o->bias_add.n;
    if (o->mode == IMD_FFTSPEC_FILTER && filters == 0)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "filter mode needs --lowpass, --bias-to or --bias-add");
    if (o->mode != IMD_FFTSPEC_FILTER && filters > 0)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "--lowpass and --bias-* need --mode filter");
    if (o->taper > 0 && o->lowpass.n == 0)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--taper' needs --lowpass");
    if ((!isnan(o->bias_t0) || !isnan(o->bias_t1)) && o->bias_to.n + o->bias_add.n == 0)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "options '--bias-t0' and '--bias-t1' need --bias-to or --bias-add");
    for (int i = 0; i < o->lowpass.n; i++) {
        const imd_assignment *a = &o->lowpass.a[i];
        if (!(a->value > 0))
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--lowpass': the cut-off of '%s' is %g Hz: it must be "
                               "above 0",
                               a->column, a->value);
        if (o->taper > a->value)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--taper': %g Hz is wider than the cut-off of '%s' (%g Hz)",
                               o->taper, a->column, a->value);
    }
    for (int i = 0; i < o->bias_to.n; i++)
        for (int k = 0; k < o->bias_add.n; k++)
            if (strcmp(o->bias_to.a[i].column, o->bias_add.a[k].column) == 0)
                return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                                   "'%s' is given both --bias-to and --bias-add: one correction "
                                   "a column",
                                   o->bias_to.a[i].column);
    const struct { const char *option; const imd_assignments *a; } groups[] = {
        {"lowpass", &o->lowpass}, {"bias-to", &o->bias_to}, {"bias-add", &o->bias_add}};
    for (size_t g = 0; o->columns && g < 3; g++)
        for (int i = 0; i < groups[g].a->n; i++)
            if (!among(o, groups[g].a->a[i].column))
                return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                                   "option '--%s': column '%s' is not among --columns",
                                   groups[g].option, groups[g].a->a[i].column);
    return IMD_OK;
}

/* ---- reading ---------------------------------------------------------------------------- */

const char *imd_fftspec_name(const imd_fftspec *fs, int c)
{
    return fs->table.in.cols[fs->c[c].col];
}

static int add_column(imd_fftspec *fs, int col)
{
    for (int c = 0; c < fs->ncols; c++)
        if (fs->c[c].col == col)
            return 0; /* in filter mode a column may be low-passed and corrected */
    fs->c[fs->ncols++].col = col;
    return 0;
}

static imd_status pick_columns(imd_fftspec *fs, imd_err *err)
{
    const imd_in *in = &fs->table.in;
    const imd_fftspec_opts *o = fs->opts;
    size_t most = in->ncols;
    fs->c = calloc(most ? most : 1, sizeof *fs->c);
    if (!fs->c)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    const imd_assignments *groups[3] = {&o->lowpass, &o->bias_to, &o->bias_add};
    if (o->columns) {
        for (int i = 0; i < o->ncolumns; i++) {
            int c = imd_in_col(in, o->columns[i]);
            if (c < 0)
                return imd_err_set(err, IMD_EUSAGE, in->name, 0, "no column '%s'", o->columns[i]);
            add_column(fs, c);
        }
    } else if (o->mode == IMD_FFTSPEC_FILTER) { /* the columns it changes, in order */
        for (int g = 0; g < 3; g++)
            for (int i = 0; i < groups[g]->n; i++) {
                int c = imd_in_col(in, groups[g]->a[i].column);
                if (c < 0)
                    return imd_err_set(err, IMD_EUSAGE, in->name, 0, "no column '%s'",
                                       groups[g]->a[i].column);
                add_column(fs, c);
            }
    } else {
        for (size_t i = 0; i < in->ncols; i++)
            if (strcmp(in->cols[i], "t_s") != 0 && strcmp(in->cols[i], "flags") != 0)
                add_column(fs, (int)i);
    }
    if (fs->ncols == 0)
        return imd_err_set(err, IMD_EINPUT, in->name, 0, "no column to analyse but t_s and flags");
    return IMD_OK;
}

/* Missing samples inside the window: refused, or filled linearly. */
static imd_status gaps(imd_fftspec *fs, imd_fftspec_column *col, imd_err *err)
{
    double *x = col->data;
    const imd_table *t = &fs->table;
    const char *name = t->in.cols[col->col];
    for (size_t r = fs->i0; r < fs->i1; r++) {
        if (!isnan(x[r]))
            continue;
        size_t a = r, b = r;
        while (b < fs->i1 && isnan(x[b]))
            b++;
        if (!fs->opts->fill)
            return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                               "column '%s': %zu missing samples from t = %.17g s: a spectrum "
                               "needs them all (--fill linear interpolates)",
                               name, b - a, fs->times[r]);
        if (a == fs->i0 || b == fs->i1)
            return imd_err_set(err, IMD_EINPUT, t->in.name, t->line[r],
                               "column '%s': missing samples at the window's %s cannot be "
                               "interpolated",
                               name, a == fs->i0 ? "start" : "end");
        for (size_t k = a; k < b; k++) {
            double w = (double)(k - a + 1) / (double)(b - a + 1);
            x[k] = (1 - w) * x[a - 1] + w * x[b];
            col->filled[k] = 1;
            col->missing[k] = 0;
            col->nfilled++;
            col->modified = 1;
        }
        r = b;
    }
    return IMD_OK;
}

/* The rows [*a, *b) of the window [ta, tb] (NAN: the rows given), checked
 * against the record and named by its options. */
static imd_status window(const imd_fftspec *fs, const char *what, const char *oa, const char *ob,
                         double ta, double tb, size_t need, size_t *a, size_t *b, imd_err *err)
{
    size_t n = fs->table.nrows;
    double eps = 1e-9 / fs->rate, first = fs->times[0], last = fs->times[n - 1];
    char x[32], y[32];
    if (!isnan(ta) && ta > last + eps) {
        imd_format_double(x, sizeof x, ta);
        imd_format_double(y, sizeof y, last);
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "option '--%s': %s s lies after the record's end (%s s)", oa, x, y);
    }
    if (!isnan(tb) && tb < first - eps) {
        imd_format_double(x, sizeof x, tb);
        imd_format_double(y, sizeof y, first);
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "option '--%s': %s s lies before the record's start (%s s)", ob, x, y);
    }
    while (!isnan(ta) && *a < n && fs->times[*a] < ta - eps)
        ++*a;
    while (!isnan(tb) && *b > *a && fs->times[*b - 1] > tb + eps)
        --*b;
    if (*b - *a < need) {
        imd_format_double(x, sizeof x, isnan(ta) ? fs->times[*a < n ? *a : n - 1] : ta);
        imd_format_double(y, sizeof y, isnan(tb) ? fs->times[*b ? *b - 1 : 0] : tb);
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "the %s [%s, %s] s (--%s, --%s) holds %zu samples: too few", what, x,
                           y, oa, ob, *b - *a);
    }
    return IMD_OK;
}

static imd_status windows(imd_fftspec *fs, imd_err *err)
{
    const imd_fftspec_opts *o = fs->opts;
    size_t n = fs->table.nrows;
    fs->i0 = 0;
    fs->i1 = n;
    imd_status s = window(fs, "window", "t0", "t1", o->t0, o->t1, 2, &fs->i0, &fs->i1, err);
    if (s)
        return s;
    if (o->mode == IMD_FFTSPEC_FILTER && o->bias_to.n + o->bias_add.n) {
        /* the bias window: the record window unless given, anywhere in the record */
        fs->b0 = isnan(o->bias_t0) ? fs->i0 : 0;
        fs->b1 = isnan(o->bias_t1) ? fs->i1 : n;
        if ((s = window(fs, "bias window", "bias-t0", "bias-t1", o->bias_t0, o->bias_t1, 1,
                        &fs->b0, &fs->b1, err)))
            return s;
    }
    if (o->mode == IMD_FFTSPEC_PARTITIONS) {
        double have = (double)(fs->i1 - fs->i0), len = o->part_len * fs->rate,
               step = o->part_step * fs->rate;
        if (!(len < have + 0.5))
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--partition': partitions of %g s do not fit the window "
                               "of %zu samples (%g s)",
                               o->part_len, fs->i1 - fs->i0, have / fs->rate);
        fs->part_len = (size_t)llround(len);
        fs->part_step = step < have + 0.5 ? (size_t)llround(step) : fs->i1 - fs->i0;
        if (fs->part_len < 2)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--partition': partitions of %g s hold %zu samples: a "
                               "spectrum needs 2",
                               o->part_len, fs->part_len);
        if (fs->part_step < 1)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--partition': a step of %g s is less than a sample",
                               o->part_step);
        fs->nparts = (fs->i1 - fs->i0 - fs->part_len) / fs->part_step + 1;
    }
    return IMD_OK;
}

imd_status imd_fftspec_open(imd_fftspec *fs, const char *path, const imd_fftspec_opts *opts,
                            imd_err *err)
{
    memset(fs, 0, sizeof *fs);
    fs->opts = opts;
    imd_status s = imd_table_read(&fs->table, path, err);
    if (s)
        return s;
    size_t n = fs->table.nrows;
    fs->times = malloc((n ? n : 1) * sizeof *fs->times);
    if (!fs->times)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    if ((s = imd_table_times(&fs->table, fs->times, &fs->rate, err)) ||
        (s = pick_columns(fs, err)) || (s = windows(fs, err)))
        return s;
    for (int c = 0; c < fs->ncols; c++) {
        imd_fftspec_column *col = &fs->c[c];
        size_t missing;
        col->data = malloc((n ? n : 1) * sizeof *col->data);
        col->missing = malloc(n ? n : 1);
        col->filled = calloc(n ? n : 1, 1);
        if (!col->data || !col->missing || !col->filled)
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        if ((s = imd_table_numbers(&fs->table, (size_t)col->col, col->data, &missing, err)))
            return s;
        for (size_t r = 0; r < n; r++) {
            col->missing[r] = isnan(col->data[r]);
            if (fabs(col->data[r]) > col->largest)
                col->largest = fabs(col->data[r]);
        }
        if ((s = gaps(fs, col, err)))
            return s;
    }
    if (opts->mode != IMD_FFTSPEC_FILTER) /* only filtering writes the cells back */
        imd_table_drop_cells(&fs->table);
    return imd_fft_init(&fs->fft, fs->i1 - fs->i0, opts->fftw_flags, err);
}

void imd_fftspec_free(imd_fftspec *fs)
{
    for (int c = 0; fs->c && c < fs->ncols; c++) {
        free(fs->c[c].data);
        free(fs->c[c].missing);
        free(fs->c[c].filled);
        free(fs->c[c].peaks);
        imd_spectrum_free(&fs->c[c].sp);
    }
    free(fs->c);
    free(fs->bias);
    free(fs->parts);
    free(fs->times);
    imd_fft_free(&fs->fft);
    imd_table_free(&fs->table);
    memset(fs, 0, sizeof *fs);
}

/* ---- the numbers ------------------------------------------------------------------------ */

/* Modes are sought in the record less its mean: a window other than the
 * uniform one would leak the mean into the first bins as a false mode. */
static void less_mean(const double *x, size_t n, double *out)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        m += x[i] / (double)n;
    for (size_t i = 0; i < n; i++)
        out[i] = x[i] - m;
}

/* IMD_EINPUT when a number of column c cannot be a double: the refusal of
 * an overflow, which would otherwise be written as an empty (missing) cell. */
static imd_status overflow(const imd_fftspec *fs, int c, const char *what, imd_err *err)
{
    return imd_err_set(err, IMD_EINPUT, fs->table.in.name, 0,
                       "column '%s': %s overflows a double (its samples reach %.3g): rescale "
                       "the column",
                       imd_fftspec_name(fs, c), what, fs->c[c].largest);
}

/* The first quantity of a spectrum that is not finite, or NULL. */
static const char *not_finite(const imd_spectrum *sp)
{
    static const char *const what[5] = {"its Fourier coefficient A", "its Fourier coefficient B",
                                        "its amplitude spectrum F", "its power spectral density",
                                        "its normalised spectrum"};
    const double *v[5] = {sp->A, sp->B, sp->F, sp->P, sp->Fnorm};
    if (!isfinite(sp->df))
        return "the frequency step";
    for (int q = 0; q < 5; q++)
        for (size_t k = 0; k < sp->nf; k++)
            if (!isfinite(v[q][k]))
                return what[q];
    return NULL;
}

static imd_status spectra(imd_fftspec *fs, imd_err *err)
{
    imd_status s = IMD_OK;
    for (int c = 0; c < fs->ncols && !s; c++) {
        imd_fftspec_column *col = &fs->c[c];
        if ((s = imd_spectrum_alloc(&col->sp, fs->fft.n, err)))
            break;
        imd_spectrum_compute(&fs->fft, col->data + fs->i0, fs->rate, fs->opts->window, &col->sp);
        const char *bad = not_finite(&col->sp);
        if (bad)
            s = overflow(fs, c, bad, err);
        col->alias_share = imd_spectrum_share_above(&col->sp, 0.8);
    }
    return s;
}

/* The modes of x[0..n) (less its mean) into peaks; their number. */
static int modes(imd_fftspec *fs, imd_fft *fft, const double *x, double *work, imd_spectrum *sp,
                 int max, imd_peak *peaks, const char **bad)
{
    less_mean(x, fft->n, work);
    imd_spectrum_compute(fft, work, fs->rate, fs->opts->window, sp);
    *bad = not_finite(sp);
    if (*bad)
        return 0;
    int n = imd_spectrum_peaks(sp, max, peaks);
    for (int i = 0; i < n; i++)
        if (!isfinite(peaks[i].f_hz) || !isfinite(peaks[i].amplitude))
            *bad = "a mode's amplitude";
    return n;
}

static imd_status peaks(imd_fftspec *fs, imd_err *err)
{
    imd_spectrum sp;
    imd_status s = imd_spectrum_alloc(&sp, fs->fft.n, err);
    if (s)
        return s;
    double *x = malloc(fs->fft.n * sizeof *x);
    if (!x) {
        imd_spectrum_free(&sp);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    for (int c = 0; !s && c < fs->ncols; c++) {
        imd_fftspec_column *col = &fs->c[c];
        const char *bad;
        if (!(col->peaks = malloc((size_t)fs->opts->npeaks * sizeof *col->peaks))) {
            s = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
            break;
        }
        col->npeaks = modes(fs, &fs->fft, col->data + fs->i0, x, &sp, fs->opts->npeaks,
                            col->peaks, &bad);
        if (bad)
            s = overflow(fs, c, bad, err);
    }
    imd_spectrum_free(&sp);
    free(x);
    return s;
}

static imd_status partitions(imd_fftspec *fs, imd_err *err)
{
    size_t len = fs->part_len, width = 2 + 2 * (size_t)fs->ncols;
    imd_fft fft;
    imd_spectrum sp;
    double *x = malloc(len * sizeof *x);
    fs->parts = malloc(fs->nparts * width * sizeof *fs->parts);
    if (!x || !fs->parts) {
        free(x);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    imd_status s = imd_fft_init(&fft, len, fs->opts->fftw_flags, err);
    if (!s && (s = imd_spectrum_alloc(&sp, len, err)))
        imd_fft_free(&fft);
    if (s) {
        free(x);
        return s;
    }
    for (size_t k = 0; !s && k < fs->nparts; k++) {
        size_t a = fs->i0 + k * fs->part_step;
        double *row = fs->parts + k * width;
        row[0] = fs->times[a];
        row[1] = fs->times[a + len - 1];
        for (int c = 0; !s && c < fs->ncols; c++) {
            imd_peak p;
            const char *bad;
            int n = modes(fs, &fft, fs->c[c].data + a, x, &sp, 1, &p, &bad);
            if (bad)
                s = overflow(fs, c, bad, err);
            /* a partition without a mode (a constant signal) has none to give: NAN,
             * written as empty cells (docs/fftspec.md) */
            row[2 + 2 * c] = n == 1 ? p.f_hz : NAN;
            row[3 + 2 * c] = n == 1 ? p.amplitude : NAN;
        }
    }
    imd_spectrum_free(&sp);
    imd_fft_free(&fft);
    free(x);
    return s;
}

static int index_of(const imd_fftspec *fs, const char *name)
{
    for (int c = 0; c < fs->ncols; c++)
        if (strcmp(imd_fftspec_name(fs, c), name) == 0)
            return c;
    return -1;
}

static imd_status filter(imd_fftspec *fs, imd_err *err)
{
    const imd_fftspec_opts *o = fs->opts;
    for (int i = 0; i < o->lowpass.n; i++) {
        imd_fftspec_column *col = &fs->c[index_of(fs, o->lowpass.a[i].column)];
        imd_lowpass(&fs->fft, col->data + fs->i0, fs->rate, o->lowpass.a[i].value, o->taper);
        col->modified = 1;
    }
    fs->bias = calloc((size_t)(o->bias_to.n + o->bias_add.n) + 1, sizeof *fs->bias);
    if (!fs->bias)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    for (int g = 0; g < 2; g++) {
        const imd_assignments *list = g ? &o->bias_add : &o->bias_to;
        for (int i = 0; i < list->n; i++) {
            int c = index_of(fs, list->a[i].column);
            imd_fftspec_column *col = &fs->c[c];
            double sum = 0;
            size_t n = 0;
            for (size_t r = fs->b0; r < fs->b1; r++)
                if (!isnan(col->data[r])) {
                    sum += col->data[r];
                    n++;
                }
            if (n == 0)
                return imd_err_set(err, IMD_EINPUT, fs->table.in.name, 0,
                                   "column '%s' has no sample in the bias window",
                                   list->a[i].column);
            if (!isfinite(sum))
                return overflow(fs, c, "its mean", err);
            double mean = sum / (double)n;
            imd_fftspec_bias *b = &fs->bias[fs->nbias++];
            *b = (imd_fftspec_bias){c, mean, g ? list->a[i].value : list->a[i].value - mean, g};
            for (size_t r = 0; r < fs->table.nrows; r++)
                col->data[r] += b->correction; /* NAN stays NAN: missing stays missing */
            col->modified = 1;
        }
    }
    for (int c = 0; c < fs->ncols; c++) /* a present sample must stay a number */
        for (size_t r = 0; fs->c[c].modified && r < fs->table.nrows; r++)
            if (!fs->c[c].missing[r] && !isfinite(fs->c[c].data[r]))
                return overflow(fs, c, "a filtered or corrected sample", err);
    return IMD_OK;
}

imd_status imd_fftspec_compute(imd_fftspec *fs, imd_err *err)
{
    switch (fs->opts->mode) {
    case IMD_FFTSPEC_SPECTRUM: return spectra(fs, err);
    case IMD_FFTSPEC_PEAKS: return peaks(fs, err);
    case IMD_FFTSPEC_PARTITIONS: return partitions(fs, err);
    default: return filter(fs, err);
    }
}

/* ---- writing ---------------------------------------------------------------------------- */

void imd_fftspec_summary(const imd_fftspec *fs, imd_buf *b)
{
    const imd_fftspec_opts *o = fs->opts;
    if (o->mode == IMD_FFTSPEC_FILTER) {
        for (int i = 0; i < o->lowpass.n; i++) {
            imd_buf_sep(b, "; ");
            imd_buf_printf(b, "low-pass %s at %g Hz", o->lowpass.a[i].column, o->lowpass.a[i].value);
        }
        for (int i = 0; i < fs->nbias; i++) {
            imd_buf_sep(b, "; ");
            imd_buf_printf(b, "bias %s %+g", imd_fftspec_name(fs, fs->bias[i].c),
                           fs->bias[i].correction);
        }
        return;
    }
    static const char *const names[] = {"spectrum", "peaks", "partitions"};
    char ta[32], tb[32];
    imd_format_double(ta, sizeof ta, fs->times[fs->i0]);
    imd_format_double(tb, sizeof tb, fs->times[fs->i1 - 1]);
    imd_buf_printf(b, "%s: columns=%d samples=%zu t=%s..%s s", names[o->mode], fs->ncols,
                   fs->i1 - fs->i0, ta, tb);
}

/* "#@ key TEXT" from a buffer, emptied after; its failure is the stream's. */
static void meta(imd_out *out, const char *key, imd_buf *b)
{
    if (b->failed)
        out->failed = out->oom = 1;
    imd_out_meta(out, key, "%s", imd_buf_str(b));
    imd_buf_reset(b);
}

void imd_fftspec_write_meta(const imd_fftspec *fs, imd_out *out)
{
    const imd_fftspec_opts *o = fs->opts;
    imd_buf b = {0};
    char x[4][32];
    if (o->mode == IMD_FFTSPEC_FILTER) {
        imd_format_double(x[2], sizeof x[2], fs->times[fs->b0]);
        imd_format_double(x[3], sizeof x[3], fs->times[fs->b1 ? fs->b1 - 1 : 0]);
        for (int i = 0; i < fs->nbias; i++) {
            const imd_fftspec_bias *bias = &fs->bias[i];
            imd_format_double(x[0], sizeof x[0], bias->mean);
            imd_format_double(x[1], sizeof x[1], bias->correction);
            imd_buf_printf(&b, "%s mean=%s t0=%s t1=%s correction=%s%s",
                           imd_fftspec_name(fs, bias->c), x[0], x[2], x[3], x[1],
                           bias->given ? " (given)" : " (to the preferred mean)");
            meta(out, "fftspec.bias", &b);
        }
        for (int i = 0; i < o->lowpass.n; i++)
            imd_out_meta(out, "fftspec.lowpass", "%s cutoff_Hz=%g taper_Hz=%g",
                         o->lowpass.a[i].column, o->lowpass.a[i].value, o->taper);
    } else {
        size_t n = fs->i1 - fs->i0;
        imd_format_double(x[0], sizeof x[0], fs->times[fs->i0]);
        imd_format_double(x[1], sizeof x[1], fs->times[fs->i1 - 1]);
        imd_format_double(x[2], sizeof x[2], (double)n / fs->rate);
        imd_format_double(x[3], sizeof x[3], fs->rate / (double)n);
        imd_out_meta(out, "fftspec.window", "t0=%s t1=%s samples=%zu T_s=%s df_Hz=%s", x[0],
                     x[1], n, x[2], x[3]);
        imd_out_meta(out, "fftspec.weighting", "%s",
                     o->window == IMD_WINDOW_HANN ? "hann" : "uniform");
    }
    for (int c = 0; c < fs->ncols; c++)
        if (fs->c[c].nfilled) {
            imd_buf_sep(&b, " ");
            imd_buf_printf(&b, "%s=%zu", imd_fftspec_name(fs, c), fs->c[c].nfilled);
        }
    if (b.len)
        meta(out, "fftspec.filled", &b);
    if (o->mode == IMD_FFTSPEC_SPECTRUM) {
        for (int c = 0; c < fs->ncols; c++) {
            imd_format_double(x[0], sizeof x[0], fs->c[c].alias_share);
            imd_buf_sep(&b, " ");
            imd_buf_printf(&b, "%s=%s", imd_fftspec_name(fs, c), x[0]);
        }
        meta(out, "fftspec.alias_share", &b);
    }
    imd_buf_free(&b);
}

/* A header of names built in one buffer: each "PREFIX" NAME "SUFFIX". */
typedef struct names {
    imd_buf text;
    size_t *at, n;
} names;

static void name_add(names *h, const char *fmt, const char *name)
{
    h->at[h->n++] = h->text.len;
    imd_buf_printf(&h->text, fmt, name);
    imd_buf_putc(&h->text, '\0');
}

static void header_write(imd_out *out, names *h)
{
    const char **v = malloc((h->n ? h->n : 1) * sizeof *v);
    if (!v || h->text.failed) {
        out->failed = out->oom = 1;
    } else {
        for (size_t i = 0; i < h->n; i++)
            v[i] = h->text.s + h->at[i];
        imd_out_header(out, v, h->n);
    }
    free(v);
}

static int names_init(names *h, size_t n, imd_out *out)
{
    memset(h, 0, sizeof *h);
    if (!(h->at = malloc(n * sizeof *h->at))) {
        out->failed = out->oom = 1;
        return -1;
    }
    return 0;
}

static void names_free(names *h)
{
    imd_buf_free(&h->text);
    free(h->at);
}

void imd_fftspec_write_spectra(const imd_fftspec *fs, imd_out *out, unsigned quantities)
{
    static const char *const fmt[5] = {"A_%s", "B_%s", "F_%s", "psd_%s_sq_per_Hz",
                                       "Fnorm_%s_ratio"};
    names h;
    if (names_init(&h, 1 + 5 * (size_t)fs->ncols, out))
        return;
    name_add(&h, "%s", "f_Hz");
    for (int c = 0; c < fs->ncols; c++)
        for (int q = 0; q < 5; q++)
            if (quantities & (1u << q))
                name_add(&h, fmt[q], imd_fftspec_name(fs, c));
    header_write(out, &h);
    names_free(&h);
    const imd_spectrum *sp0 = &fs->c[0].sp;
    for (size_t k = 0; k < sp0->nf; k++) {
        imd_out_double(out, (double)k * sp0->df);
        for (int c = 0; c < fs->ncols; c++) {
            const imd_spectrum *sp = &fs->c[c].sp;
            const double *v[5] = {sp->A, sp->B, sp->F, sp->P, sp->Fnorm};
            for (int q = 0; q < 5; q++)
                if (quantities & (1u << q))
                    imd_out_double(out, v[q][k]);
        }
        imd_out_end_row(out);
    }
}

static void write_peaks(const imd_fftspec *fs, imd_out *out)
{
    const char *cols[] = {"column", "rank", "f_Hz", "amplitude", "resolution_Hz"};
    imd_out_header(out, cols, 5);
    double df = fs->rate / (double)fs->fft.n;
    for (int c = 0; c < fs->ncols; c++)
        for (int i = 0; i < fs->c[c].npeaks; i++) {
            imd_out_text(out, imd_fftspec_name(fs, c));
            imd_out_int(out, i + 1);
            imd_out_double(out, fs->c[c].peaks[i].f_hz);
            imd_out_double(out, fs->c[c].peaks[i].amplitude);
            imd_out_double(out, df);
            imd_out_end_row(out);
        }
}

static void write_partitions(const imd_fftspec *fs, imd_out *out)
{
    names h;
    if (names_init(&h, 2 + 2 * (size_t)fs->ncols, out))
        return;
    name_add(&h, "%s", "t0_s");
    name_add(&h, "%s", "t1_s");
    for (int c = 0; c < fs->ncols; c++) {
        name_add(&h, "%s_peak_f_Hz", imd_fftspec_name(fs, c));
        name_add(&h, "%s_peak_F", imd_fftspec_name(fs, c));
    }
    header_write(out, &h);
    names_free(&h);
    size_t width = 2 + 2 * (size_t)fs->ncols;
    for (size_t k = 0; k < fs->nparts; k++) {
        for (size_t i = 0; i < width; i++)
            imd_out_double(out, fs->parts[k * width + i]);
        imd_out_end_row(out);
    }
}

static void write_filtered(const imd_fftspec *fs, imd_out *out)
{
    const imd_table *t = &fs->table;
    size_t nc = t->in.ncols;
    int flags_col = imd_in_col(&t->in, "flags");
    int any_filled = 0;
    for (int c = 0; c < fs->ncols; c++)
        any_filled |= fs->c[c].nfilled > 0;
    int *which = malloc(nc * sizeof *which); /* the column's data, or -1: as read */
    const char **cols = malloc((nc + 1) * sizeof *cols);
    if (!cols || !which) {
        free(which);
        free(cols);
        out->failed = out->oom = 1;
        return;
    }
    for (size_t i = 0; i < nc; i++)
        which[i] = -1;
    for (int c = 0; c < fs->ncols; c++)
        if (fs->c[c].modified)
            which[fs->c[c].col] = c;
    for (size_t i = 0; i < nc; i++)
        cols[i] = t->in.cols[i];
    size_t ncols_out = nc;
    if (flags_col < 0 && any_filled)
        cols[ncols_out++] = "flags";
    imd_out_header(out, cols, ncols_out);
    free(cols);
    char order[IMD_MAX_CHANNELS][IMD_NAME_MAX] = {{0}}, cell[512];
    for (size_t r = 0; r < t->nrows; r++) {
        imd_flagset f = {0};
        int flagged = 0;
        for (int c = 0; c < fs->ncols; c++)
            if (fs->c[c].filled[r])
                flagged = 1;
        if (flagged && flags_col >= 0)
            imd_flags_parse(&f, imd_table_cell(t, r, (size_t)flags_col));
        for (int c = 0; flagged && c < fs->ncols; c++)
            if (fs->c[c].filled[r]) {
                char channel[IMD_NAME_MAX];
                const char *name = imd_fftspec_name(fs, c), *u = strchr(name, '_');
                snprintf(channel, sizeof channel, "%.*s", (int)(u ? u - name : (long)strlen(name)),
                         name);
                imd_flags_add(&f, channel, IMD_LETTER_FILLED);
            }
        if (flagged)
            imd_flags_write(&f, order, 0, cell, sizeof cell);
        for (size_t i = 0; i < nc; i++) {
            const char *text;
            if ((int)i == flags_col && flagged)
                imd_out_text(out, cell);
            else if (which[i] >= 0)
                imd_out_double(out, fs->c[which[i]].data[r]);
            else if ((text = imd_table_cell(t, r, i))) /* a text column's cell, as read */
                imd_out_text(out, text);
            else /* t_s and the columns not filtered: the number read, as fftspec writes one */
                imd_out_double(out, imd_table_number(t, r, i));
        }
        if (flags_col < 0 && any_filled) {
            if (flagged)
                imd_out_text(out, cell);
            else
                imd_out_missing(out);
        }
        imd_out_end_row(out);
    }
    free(which);
}

void imd_fftspec_write_body(const imd_fftspec *fs, imd_out *out)
{
    switch (fs->opts->mode) {
    case IMD_FFTSPEC_SPECTRUM: imd_fftspec_write_spectra(fs, out, fs->opts->quantities); break;
    case IMD_FFTSPEC_PEAKS: write_peaks(fs, out); break;
    case IMD_FFTSPEC_PARTITIONS: write_partitions(fs, out); break;
    default: write_filtered(fs, out); break;
    }
}
