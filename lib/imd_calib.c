#include "imd_calib.h"

#include "imd_ini.h"

#include <errno.h>
#include <libgen.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_fit.h>

#include "imd_stream.h"

typedef struct set_ctx {
    imd_calib_set *set;
    long line;
    char dir[512];
    char daq[512];
    imd_err *err;
    int failed;
} set_ctx;


/* dir/name into dst; -1 when it does not fit. */
static int join_path(char *dst, size_t size, const char *dir, const char *name)
{
    int n = snprintf(dst, size, "%s/%s", dir, name);
    return n < 0 || (size_t)n >= size ? -1 : 0;
}

static int fail(set_ctx *ctx, const char *what, const char *section, const char *name)
{
    if (!ctx->failed)
        imd_err_set(ctx->err, IMD_EINPUT, ctx->set->path, ctx->line, "[%s] %s: %s", section,
                    name, what);
    ctx->failed = 1;
    return 0;
}

static int number(const char *value, double *out)
{
    char *end;
    errno = 0;
    *out = strtod(value, &end);
    return end != value && !*end && !errno && isfinite(*out) ? 0 : -1;
}

static imd_sensor *sensor_for(imd_calib_set *set, const char *channel)
{
    imd_sensor *s = imd_calib_sensor(set, channel);
    if (s || set->nsensors == IMD_MAX_CHANNELS || strlen(channel) >= IMD_NAME_MAX)
        return s;
    s = &set->sensor[set->nsensors++];
    memset(s, 0, sizeof *s);
    snprintf(s->channel, sizeof s->channel, "%s", channel);
    s->curve_per_volt = 1;
    s->per_curve_input = 1;
    return s;
}

static int handle(void *user, const char *section, const char *name, const char *value)
{
    set_ctx *ctx = user;
    if (ctx->failed)
        return 0;
    if (strcmp(section, "set") == 0 && strcmp(name, "name") == 0) {
        snprintf(ctx->set->name, sizeof ctx->set->name, "%s", value);
        return 1;
    }
    if (strcmp(section, "acquisition") == 0 && strcmp(name, "table") == 0) {
        if (join_path(ctx->daq, sizeof ctx->daq, ctx->dir, value) != 0)
            return fail(ctx, "path too long", section, name);
        return 1;
    }
    if (strncmp(section, "channel ", 8) != 0)
        return fail(ctx, "unknown section or key", section, name);
    imd_sensor *s = sensor_for(ctx->set, section + 8);
    if (!s)
        return fail(ctx, "too many channels, or a name too long", section, name);
    double x;
    if (strcmp(name, "column") == 0) {
        snprintf(s->column, sizeof s->column, "%s", value);
    } else if (strcmp(name, "column2") == 0) {
        snprintf(s->column2, sizeof s->column2, "%s", value);
    } else if (strcmp(name, "curve") == 0 || strcmp(name, "linear") == 0) {
        s->kind = name[0] == 'c' ? IMD_SENSOR_CURVE : IMD_SENSOR_LINEAR;
        if (join_path(s->file, sizeof s->file, ctx->dir, value) != 0)
            return fail(ctx, "path too long", section, name);
    } else if (strcmp(name, "curve_per_volt") == 0 || strcmp(name, "per_curve_input") == 0 ||
               strcmp(name, "column2_per_unit") == 0) {
        if (number(value, &x) != 0 || x == 0)
            return fail(ctx, "not a non-zero number", section, name);
        *(name[0] == 'c' && name[1] == 'u'   ? &s->curve_per_volt
          : name[0] == 'p'                   ? &s->per_curve_input
                                             : &s->column2_per_unit) = x;
    } else {
        return fail(ctx, "unknown key", section, name);
    }
    return 1;
}

static imd_status read_daq(imd_calib_set *set, const char *path, imd_err *err)
{
    for (int i = 0; i < IMD_MUX_MAX; i++)
        set->zero_code[i] = set->mV_per_code[i] = NAN;
    imd_in in;
    imd_status s = imd_in_open(&in, path, err);
    if (s)
        return s;
    int cm = imd_in_col(&in, "mux_channel"), cz = imd_in_col(&in, "zero_offset_code"),
        cs = imd_in_col(&in, "scale_mV_per_code");
    if (cm < 0 || cz < 0 || cs < 0) {
        s = imd_err_set(err, IMD_EINPUT, path, 1,
                        "want columns mux_channel, zero_offset_code, scale_mV_per_code");
        imd_in_close(&in);
        return s;
    }
    int row;
    while ((row = imd_in_row(&in, err)) > 0) {
        double m, z, k;
        int mm, mz, mk;
        if ((s = imd_in_double(&in, (size_t)cm, &m, &mm, err)) ||
            (s = imd_in_double(&in, (size_t)cz, &z, &mz, err)) ||
            (s = imd_in_double(&in, (size_t)cs, &k, &mk, err)))
            break;
        if (mm || mz || mk || m != (int)m || m < 0 || m >= IMD_MUX_MAX || !(k > 0)) {
            s = imd_err_set(err, IMD_EINPUT, path, in.row_line,
                            "want a channel 0-255, a zero offset and a positive scale");
            break;
        }
        set->zero_code[(int)m] = z;
        set->mV_per_code[(int)m] = k;
    }
    if (!s && row < 0)
        s = err->status;
    imd_in_close(&in);
    return s;
}

/* The seed's "simple scale factor (linear least-squares fit)" (Sec. 3.8.1):
 * through the origin, after the zero is subtracted. */
static imd_status read_linear(imd_sensor *s, imd_err *err)
{
    imd_in in;
    imd_status st = imd_in_open(&in, s->file, err);
    if (st)
        return st;
    double x[256], y[256];
    size_t n = 0;
    int row;
    if (in.ncols != 2) {
        st = imd_err_set(err, IMD_EINPUT, s->file, 1, "want two columns: output, input");
        goto done;
    }
    while ((row = imd_in_row(&in, err)) > 0) {
        int m0, m1;
        if (n == 256) {
            st = imd_err_set(err, IMD_EINPUT, s->file, in.row_line, "more than 256 points");
            goto done;
        }
        if ((st = imd_in_double(&in, 0, &x[n], &m0, err)) ||
            (st = imd_in_double(&in, 1, &y[n], &m1, err)))
            goto done;
        if (!m0 && !m1)
            n++;
    }
    if (row < 0) {
        st = err->status;
        goto done;
    }
    double c1, cov, sumsq;
    if (n < 2 || gsl_fit_mul(x, 1, y, 1, n, &c1, &cov, &sumsq) != 0 || !isfinite(c1))
        st = imd_err_set(err, IMD_EINPUT, s->file, 0, "fewer than 2 points, or no fit");
    else
        s->scale = c1;
done:
    imd_in_close(&in);
    return st;
}

imd_status imd_calib_read(imd_calib_set *set, const char *path, imd_err *err)
{
    memset(set, 0, sizeof *set);
    snprintf(set->path, sizeof set->path, "%s", path);
    set_ctx ctx = {.set = set, .err = err};
    char copy[512];
    snprintf(copy, sizeof copy, "%s", path);
    snprintf(ctx.dir, sizeof ctx.dir, "%s", dirname(copy));
    int rc = imd_ini_parse(path, handle, &ctx, &ctx.line);
    if (rc < 0)
        return imd_err_set(err, IMD_EIO, path, 0, "cannot open calibration set: %s",
                           strerror(errno));
    imd_status s = IMD_OK;
    if (ctx.failed)
        s = err->status;
    else if (rc != 0)
        s = imd_err_set(err, IMD_EINPUT, path, rc > 0 ? rc : 0, "not a key = value line");
    else if (!ctx.daq[0])
        s = imd_err_set(err, IMD_EINPUT, path, 0, "missing key [acquisition] table");
    if (!s)
        s = read_daq(set, ctx.daq, err);
    for (int i = 0; !s && i < set->nsensors; i++) {
        imd_sensor *x = &set->sensor[i];
        if (!x->column[0])
            s = imd_err_set(err, IMD_EINPUT, path, 0, "[channel %s] has no column", x->channel);
        else if (x->column2[0] && x->column2_per_unit == 0)
            s = imd_err_set(err, IMD_EINPUT, path, 0, "[channel %s] column2 needs column2_per_unit",
                            x->channel);
        else if (x->kind == IMD_SENSOR_CURVE)
            s = imd_curve_read(&x->curve, x->file, err);
        else if (x->kind == IMD_SENSOR_LINEAR)
            s = read_linear(x, err);
    }
    if (s)
        imd_calib_free(set);
    return s;
}

void imd_calib_free(imd_calib_set *set)
{
    for (int i = 0; i < set->nsensors; i++)
        if (set->sensor[i].kind == IMD_SENSOR_CURVE)
            imd_curve_free(&set->sensor[i].curve);
    set->nsensors = 0;
}

imd_sensor *imd_calib_sensor(imd_calib_set *set, const char *channel)
{
    for (int i = 0; i < set->nsensors; i++)
        if (strcmp(set->sensor[i].channel, channel) == 0)
            return &set->sensor[i];
    return NULL;
}

double imd_calib_volts(const imd_calib_set *set, int mux, int code)
{
    if (mux < 0 || mux >= IMD_MUX_MAX)
        return NAN;
    return ((double)code - set->zero_code[mux]) * set->mV_per_code[mux] * 1e-3;
}

int imd_calib_code(const imd_calib_set *set, int mux, double volts)
{
    if (mux < 0 || mux >= IMD_MUX_MAX || !isfinite(volts))
        return -1;
    double code = round(volts * 1e3 / set->mV_per_code[mux] + set->zero_code[mux]);
    return code >= 0 && code <= 4095 ? (int)code : -1;
}

int imd_sensor_convert(const imd_sensor *s, imd_hysteresis *h, double volts, double *value,
                       double *value2)
{
    *value2 = NAN;
    switch (s->kind) {
    case IMD_SENSOR_VOLTS:
        *value = volts;
        break;
    case IMD_SENSOR_LINEAR:
        *value = s->scale * (volts - s->zero_V);
        break;
    case IMD_SENSOR_CURVE: {
        double in;
        if (imd_curve_input(&s->curve, h, volts * s->curve_per_volt, &in)) {
            *value = NAN;
            return IMD_CAL_RANGE;
        }
        *value = in * s->per_curve_input;
        break;
    }
    }
    if (s->column2[0])
        *value2 = *value * s->column2_per_unit;
    return IMD_CAL_OK;
}

/* ---- the whole stream -------------------------------------------------------------------- */

#include "imd_flags.h"

imd_status imd_channel_map_read(const imd_in *in, imd_channel_map *map, imd_err *err)
{
    memset(map, 0, sizeof *map);
    const char *names = imd_in_meta(in, "channels"), *mux = imd_in_meta(in, "mux");
    if (!names || !mux)
        return imd_err_set(err, IMD_EINPUT, in->name, 0,
                           "no '#@ channels' and '#@ mux' metadata: not a stream from decode");
    char copy[1024];
    snprintf(copy, sizeof copy, "%s", names);
    for (char *save, *t = strtok_r(copy, " ", &save); t; t = strtok_r(NULL, " ", &save)) {
        if (map->n == IMD_MAX_CHANNELS || strlen(t) >= IMD_NAME_MAX)
            return imd_err_set(err, IMD_EINPUT, in->name, 0, "'#@ channels': too many or too long");
        snprintf(map->name[map->n++], IMD_NAME_MAX, "%s", t);
    }
    const char *p = mux;
    for (int i = 0; i < map->n; i++) {
        char *end;
        long m = strtol(p, &end, 10);
        if (end == p || m < 0 || m >= IMD_MUX_MAX)
            return imd_err_set(err, IMD_EINPUT, in->name, 0,
                               "'#@ mux' does not give a multiplexer channel for each of '%s'",
                               names);
        map->mux[i] = (int)m;
        p = end;
    }
    for (int i = 0; i < map->n; i++) {
        char col[IMD_NAME_MAX + 8];
        snprintf(col, sizeof col, "%s_code", map->name[i]);
        if ((map->col[i] = imd_in_col(in, col)) < 0)
            return imd_err_set(err, IMD_EINPUT, in->name, 0, "no column '%s'", col);
    }
    return IMD_OK;
}

int imd_code_cell(const imd_in *in, int col, int *code, imd_err *err)
{
    /* the common case, 1 to 4 plain digits, without strtod */
    const char *s = in->fields[col];
    int v = 0, n = 0;
    while (n < 5 && s[n] >= '0' && s[n] <= '9')
        v = v * 10 + (s[n++] - '0');
    if (n >= 1 && n <= 4 && !s[n] && v <= 4095) {
        *code = v;
        return 1;
    }
    double x;
    int missing;
    if (imd_in_double(in, (size_t)col, &x, &missing, err) != IMD_OK)
        return -1;
    if (missing)
        return 0;
    if (x != floor(x) || x < 0 || x > 4095) {
        imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                    "column '%s': '%s' is not a code 0-4095", in->cols[col], in->fields[col]);
        return -1;
    }
    *code = (int)x;
    return 1;
}

static int saturated(int code)
{
    return code == 0 || code == 4095;
}

imd_status imd_calib_mean_volts(const imd_calib_set *set, const char *path, const char *channel,
                                double *volts, long *n, imd_err *err)
{
    imd_in in;
    imd_channel_map map;
    imd_status s = imd_in_open(&in, path, err);
    if (s)
        return s;
    if ((s = imd_channel_map_read(&in, &map, err)) != IMD_OK)
        goto done;
    int c = 0;
    while (c < map.n && strcmp(map.name[c], channel) != 0)
        c++;
    if (c == map.n) {
        s = imd_err_set(err, IMD_EINPUT, path, 0, "no channel '%s'", channel);
        goto done;
    }
    int flags_col = imd_in_col(&in, "flags"), row;
    double sum = 0;
    *n = 0;
    while ((row = imd_in_row(&in, err)) > 0) {
        int code, got = imd_code_cell(&in, map.col[c], &code, err);
        if (got < 0) {
            s = err->status;
            goto done;
        }
        imd_flagset f;
        if (flags_col >= 0 && imd_flags_parse(&f, in.fields[flags_col]) == 0 && f.n)
            for (int i = 0; i < f.n; i++)
                if (strcmp(f.channel[i], channel) == 0)
                    got = 0;
        if (got && !saturated(code)) {
            sum += imd_calib_volts(set, map.mux[c], code);
            (*n)++;
        }
    }
    if (row < 0)
        s = err->status;
    else if (*n == 0)
        s = imd_err_set(err, IMD_EINPUT, path, 0, "no clean reading of '%s'", channel);
    else
        *volts = sum / (double)*n;
done:
    imd_in_close(&in);
    return s;
}

imd_status imd_calib_stream(imd_calib_set *set, const imd_channel_map *map, imd_in *in,
                            imd_out *out, imd_calib_stats *stats, imd_err *err)
{
    memset(stats, 0, sizeof *stats);
    imd_sensor *sensor[IMD_MAX_CHANNELS];
    for (int c = 0; c < map->n; c++) {
        if (!(sensor[c] = imd_calib_sensor(set, map->name[c])))
            return imd_err_set(err, IMD_EINPUT, set->path, 0,
                               "no [channel %s] for the stream's channel '%s'", map->name[c],
                               map->name[c]);
        if (isnan(set->zero_code[map->mux[c]]))
            return imd_err_set(err, IMD_EINPUT, set->path, 0,
                               "the acquisition table has no multiplexer channel %d (%s)",
                               map->mux[c], map->name[c]);
    }
    /* the header: the columns passed through, then the physical ones, then flags */
    int flags_col = imd_in_col(in, "flags");
    int pass[64], npass = 0;
    const char *names[64 + 2 * IMD_MAX_CHANNELS + 1];
    size_t nnames = 0;
    for (size_t i = 0; i < in->ncols && npass < 64; i++) {
        int is_code = 0;
        for (int c = 0; c < map->n; c++)
            is_code |= map->col[c] == (int)i;
        if (!is_code && (int)i != flags_col) {
            pass[npass++] = (int)i;
            names[nnames++] = in->cols[i];
        }
    }
    for (int c = 0; c < map->n; c++) {
        names[nnames++] = sensor[c]->column;
        if (sensor[c]->column2[0])
            names[nnames++] = sensor[c]->column2;
    }
    names[nnames++] = "flags";
    imd_out_header(out, names, nnames);

    imd_hysteresis h[IMD_MAX_CHANNELS];
    for (int c = 0; c < map->n; c++)
        imd_hysteresis_init(&h[c]);
    char order[IMD_MAX_CHANNELS][IMD_NAME_MAX], cell[512];
    memcpy(order, map->name, sizeof order);
    int row, t_col = imd_in_col(in, "t_s"), have_t = 0;
    double t_prev = 0;
    while ((row = imd_in_row(in, err)) > 0) {
        stats->rows++;
        /* the hysteresis rule reads the series in time order: it must be one */
        if (t_col >= 0 && imd_in_time_order(in, t_col, &t_prev, &have_t, err) != IMD_OK)
            return err->status;
        imd_flagset flags = {0};
        if (flags_col >= 0 && imd_flags_parse(&flags, in->fields[flags_col]) != 0)
            return imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                               "flags: '%s' is not CHANNEL:LETTERS ...", in->fields[flags_col]);
        for (int i = 0; i < npass; i++)
            imd_out_text(out, in->fields[pass[i]]);
        for (int c = 0; c < map->n; c++) {
            int code, got = imd_code_cell(in, map->col[c], &code, err);
            double v = NAN, v2 = NAN;
            if (got < 0)
                return err->status;
            if (!got) {
                stats->missing[c]++;
            } else if (saturated(code)) {
                stats->saturated[c]++;
                imd_flags_add(&flags, map->name[c], 'X');
            } else {
                double volts = imd_calib_volts(set, map->mux[c], code);
                if (imd_sensor_convert(sensor[c], &h[c], volts, &v, &v2) == IMD_CAL_RANGE) {
                    stats->range[c]++;
                    imd_flags_add(&flags, map->name[c], 'R');
                } else {
                    stats->converted[c]++;
                }
            }
            imd_out_double(out, v);
            if (sensor[c]->column2[0])
                imd_out_double(out, v2);
        }
        imd_flags_write(&flags, order, map->n, cell, sizeof cell);
        if (strpbrk(cell, "MSXR"))
            stats->flagged_rows++;
        if (cell[0])
            imd_out_text(out, cell);
        else
            imd_out_missing(out);
        imd_out_end_row(out);
    }
    if (row < 0)
        return err->status;
    if (stats->rows == 0)
        return imd_err_set(err, IMD_EINPUT, in->name, in->line, "no data rows after the header");
    return IMD_OK;
}
