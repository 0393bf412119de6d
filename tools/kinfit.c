/* kinfit: a drop's bias corrections by nonlinear least squares on its kinematics
 * (docs/kinfit.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "imd_buf.h"
#include "imd_fit.h"
#include "imd_num.h"
#include "imd_table.h"
#include "imd_tool.h"

static const imd_opt options[] = {
    {"drop", 'd', "FILE", NULL, "the drop's reduction configuration (drops/*.ini; required): its [bias] is the start"},
    {"free", 'f', "LIST", "ax,ay", "the corrections to fit, comma-separated: p, q, r, ax, ay, az"},
    {"start", 0, "CH=VALUE,...", NULL, "start a correction there instead of at the configuration's [bias]"},
    {"t0", 0, "S", NULL, "start of the rigid-body window (default: the configuration's initial_conditions_s)"},
    {"t1", 0, "S", NULL, "end of the rigid-body window (default: the end)"},
    {"pitot-t0", 0, "S", NULL, "start of the Pitot window (default: the start; substituted rows never count)"},
    {"pitot-t1", 0, "S", NULL, "end of the Pitot window (default: the end)"},
    {"weight", 'w', "GROUP=W,...", "pitot=10,drift=1,vcp=1", "weights of the residual groups, s/m; 0 leaves a group out"},
    {"attitude-sd", 0, "DEG", "0", "the uncertainty of the initial phi and theta (from film), propagated with the sensors' noise"},
    {"mc", 0, "N", "20", "realisations of the sensors' noise propagated into the standard errors; 0: none"},
    {"min-rows", 0, "N", "20", "the fewest rows a weighted group may have"},
    {"max-iter", 0, "N", "50", "the most trust-region iterations"},
    {"release-altitude-ft", 0, "FT", NULL, "the release altitude, instead of the configuration's"},
    {"bias", 'b', "FILE", NULL, "write the fitted [bias] section, ready for the drop configuration, to FILE"},
    {"plot", 'p', "PREFIX", NULL, "draw PREFIX.fit.svg: w_P and w_N, the level velocity of P, before and after"},
    {"quiet", 'q', NULL, NULL, "no summary on standard error"},
};

static const imd_tool_doc doc = {
    .name = "kinfit",
    .version = IMD_VERSION,
    .purpose = "kinfit - a drop's accelerometer (and gyro) bias corrections by nonlinear least squares on its kinematics",
    .synopsis = "--drop FILE [OPTION]... [STREAM]",
    .description =
        "Reads what kin reads (calibrated signals, possibly through fftspec, and the drop "
        "configuration) and fits the chosen bias corrections, a_x and a_y by default, the way "
        "the seed did by trial and error (Secs 3.8.7-3.8.8): until the integrated axial "
        "velocity w_P fits the Pitot airspeed w_N and the velocities stop diverging. GSL's "
        "gsl_multifit_nlinear (trust region, Levenberg-Marquardt) adjusts them, each "
        "evaluation of the residuals a run of the kinematics, the Jacobian by forward "
        "differences.\n\n"
        "The residuals, in m/s times their group's weight: pitot, w_P - w_N where dp is "
        "positive after the substitution window; drift, the horizontal velocity of P in level "
        "axes less its mean over the rigid-body window (a steady wind keeps it constant; a "
        "bias makes it diverge); vcp, the resultant speed at the canopy's cp less its window "
        "mean.\n\n"
        "Each correction is given with its standard error (from the Jacobian and the "
        "residuals' variance and autocorrelation within each group, Morelli and Klein's "
        "correction for coloured residuals), the 95 % interval, the correlations, the residual "
        "rms before and after and the number of runs; --bias writes the [bias] section. The "
        "stream on standard output holds, row by row, w_N and the velocities of P before and "
        "after the fit. The distance fallen is checked against the release altitude, an upper "
        "bound (Sec. 3.8.7).\n\n"
        "No result is given, and the status is 3, when a weighted group has too few rows (no "
        "Pitot airspeed after the substitution, say), when the residuals cannot see a "
        "correction or tell two apart (a singular Jacobian), or when the fit does not converge.",
    .exit_status = "0 fitted\n"
                   "1 fitted, but the distance fallen exceeds the release altitude (flagged)\n"
                   "2 usage error: no --drop, a bad option, an unknown correction or group\n"
                   "3 unusable input, or no fit: too few rows, a singular Jacobian, no "
                   "convergence, a malformed stream or configuration\n"
                   "4 I/O failure or out of memory",
    .examples = "$ decode drops/demo/demo.lst | calib | fftspec -m filter --lowpass dp_mmH2O=2.5 | kinfit --drop drops/demo/demo.ini --bias bias.ini > fit.csv\n"
                "$ decode -q drops/demo/demo.lst | calib -q | fftspec -q -m filter --lowpass dp_mmH2O=2.5 > filtered.csv\n"
                "$ kinfit --drop drops/demo/demo.ini --free ax,ay,az --mc 0 --plot demo filtered.csv > fit.csv",
    .operand = "stream",
    .see_also = "kin(1), fftspec(1), docs/kinfit.md",
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

static const char *const short_name[IMD_KIN_NCH] = {"p", "q", "r", "ax", "ay", "az", "dp"};

/* The channel named by s[0..len) (p, q, r, ax, ay, az), or -1. */
static int channel_of(const char *s, size_t len)
{
    for (int k = IMD_KIN_P; k <= IMD_KIN_AZ; k++)
        if (strlen(short_name[k]) == len && strncmp(s, short_name[k], len) == 0)
            return k;
    return -1;
}

static imd_status parse_free(const char *list, imd_fit_config *f, imd_err *err)
{
    memset(f->free, 0, sizeof f->free);
    for (const char *s = list;; s++) {
        size_t len = strcspn(s, ",");
        int k = channel_of(s, len);
        if (k < 0)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--free': '%.*s' is not one of p q r ax ay az", (int)len,
                               s);
        if (f->free[k])
            return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--free': '%.*s' is named twice",
                               (int)len, s);
        f->free[k] = 1;
        s += len;
        if (!*s)
            return IMD_OK;
    }
}

/* "NAME=NUMBER,..." each NAME one of `names`: calls back with its index. */
typedef imd_status (*assign_fn)(int index, double value, void *user);

static imd_status parse_pairs(const char *option, const char *list, const char *names,
                              int (*lookup)(const char *, size_t), assign_fn fn, void *user,
                              imd_err *err)
{
    unsigned given = 0; /* by index: a name given twice is refused, not the last one taken */
    for (const char *s = list;; s++) {
        size_t len = strcspn(s, ","), name = strcspn(s, "=,");
        int index = name < len ? lookup(s, name) : -1;
        if (index < 0)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--%s': '%.*s' is not NAME=VALUE with NAME one of %s",
                               option, (int)len, s, names);
        if (given & 1u << index)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s': '%.*s' is given twice",
                               option, (int)name, s);
        given |= 1u << index;
        double v; /* a plain decimal, as a stream's cells (docs/formats.md) */
        imd_num_cause cause = imd_num_read_span(s + name + 1, len - name - 1, &v);
        if (cause != IMD_NUM_OK)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--%s': '%.*s': the value is not a %snumber", option,
                               (int)len, s, cause == IMD_NUM_NOT_FINITE ? "finite " : "");
        imd_status st = fn(index, v, user);
        if (st)
            return imd_err_set(err, st, NULL, 0, "option '--%s': '%.*s': the value is out of "
                                                 "range", option, (int)len, s);
        s += len;
        if (!*s)
            return IMD_OK;
    }
}

static imd_status set_start(int k, double v, void *user)
{
    ((imd_kin_config *)user)->bias[k] = v;
    return IMD_OK;
}

static int group_of(const char *s, size_t len)
{
    static const char *const g[] = {"pitot", "drift", "vcp"};
    for (int i = 0; i < 3; i++)
        if (strlen(g[i]) == len && strncmp(s, g[i], len) == 0)
            return i;
    return -1;
}

static imd_status set_weight(int i, double v, void *user)
{
    imd_fit_config *f = user;
    if (!(v >= 0) || v > 1e6)
        return IMD_EUSAGE;
    if (i == 0)
        f->weight[IMD_FIT_PITOT] = v;
    else if (i == 1)
        f->weight[IMD_FIT_DRIFT_X] = f->weight[IMD_FIT_DRIFT_Y] = v;
    else
        f->weight[IMD_FIT_VCP] = v;
    return IMD_OK;
}

static const char *const names[] = {
    "t_s", "w_N_m_s", "u_P_m_s", "v_P_m_s", "w_P_m_s", "V_X_P_m_s", "V_Y_P_m_s", "V_cp_m_s",
    "Z_P_m", "u_P_start_m_s", "v_P_start_m_s", "w_P_start_m_s", "V_X_P_start_m_s",
    "V_Y_P_start_m_s", "V_cp_start_m_s", "Z_P_start_m", "flags"};
enum { NCOLS = sizeof names / sizeof names[0] };

static void write_rows(imd_out *out, const imd_fit_result *r)
{
    const imd_fit_track *a = &r->track_fit, *b = &r->track_start;
    for (size_t i = 0; i < a->n; i++) {
        imd_out_double(out, a->t[i]);
        if (isfinite(a->wN[i]))
            imd_out_double(out, a->wN[i]);
        else
            imd_out_missing(out);
        const imd_fit_track *k[2] = {a, b};
        for (int j = 0; j < 2; j++) {
            double v[] = {k[j]->uP[i], k[j]->vP[i], k[j]->wP[i], k[j]->VX[i],
                          k[j]->VY[i], k[j]->Vcp[i], k[j]->Z[i]};
            for (size_t c = 0; c < sizeof v / sizeof v[0]; c++)
                imd_out_double(out, v[c]);
        }
        unsigned g = a->group[i]; /* the row's groups: P the Pitot's, D the drift window */
        imd_out_text(out, g & 1u << IMD_FIT_PITOT ? (g & 1u << IMD_FIT_DRIFT_X ? "kinfit:PD" : "kinfit:P")
                          : g & 1u << IMD_FIT_DRIFT_X ? "kinfit:D" : "");
        imd_out_end_row(out);
    }
}

static imd_status plot(const char *data, const char *prefix, const char *title, imd_err *err)
{
    FILE *gp = imd_gnuplot_open(err);
    if (!gp)
        return err->status;
    /* every name from outside quoted by imd_gnuplot_string: nothing in it runs */
    fputs("set terminal svg size 1000,900 dynamic\nset key noenhanced outside right\n"
          "set grid\nset output ", gp);
    imd_gnuplot_string(gp, prefix, ".fit.svg");
    fputs("\nset multiplot layout 2,1 title ", gp);
    imd_gnuplot_string(gp, "kinfit: ", title);
    fputs(" noenhanced\nset ylabel 'axial speed (m/s)'\nplot ", gp);
    imd_gnuplot_string(gp, data, NULL);
    fputs(" using 1:2 with lines lw 2 title 'w_N (Pitot)', '' using 1:12 with lines dt 2 "
          "title 'w_P before', '' using 1:5 with lines title 'w_P after'\n"
          "set xlabel 'time t (s)'\nset ylabel 'P, level axes (m/s)'\nplot ", gp);
    imd_gnuplot_string(gp, data, NULL);
    fputs(" using 1:13 with lines dt 2 title 'V_X before', '' using 1:14 with lines dt 2 "
          "title 'V_Y before', '' using 1:6 with lines title 'V_X after', '' using 1:7 with lines "
          "title 'V_Y after'\nunset multiplot\n", gp);
    return imd_gnuplot_close(gp, prefix, err);
}

static void number(char *buf, size_t size, double v)
{
    imd_format_double(buf, size, v);
}

static imd_status write_bias(const char *path, const imd_fit_result *r, const imd_kin_config *c,
                             const char *source, const char *flag, imd_err *err)
{
    FILE *fp = imd_tool_file_open(path, err);
    if (!fp)
        return IMD_EIO;
    fprintf(fp, "; kinfit %s: bias corrections of %s fitted to %s (docs/kinfit.md)\n",
            IMD_VERSION, c->name[0] ? c->name : "-", source);
    for (int j = 0; j < r->npar; j++)
        fprintf(fp, ";   %s = %.6g +- %.2g (95 %%; standard error %.2g: the fit's %.2g, the "
                    "sensors' %.2g), from %.6g\n",
                imd_kin_channel[r->ch[j]], r->value[j], 1.96 * r->se[j], r->se[j], r->se_fit[j],
                r->se_sensors[j], r->start[j]);
    for (int a = 0; a < r->npar; a++)
        for (int b = a + 1; b < r->npar; b++)
            fprintf(fp, ";   correlation %s %s: %.3f\n", imd_kin_channel[r->ch[a]],
                    imd_kin_channel[r->ch[b]], r->corr[a][b]);
    fprintf(fp, ";   residual rms (m/s) before -> after:");
    for (int g = 0; g < IMD_FIT_NGROUPS; g++)
        if (r->n[g])
            fprintf(fp, " %s %.3g -> %.3g", imd_fit_group[g], r->rms_start[g], r->rms_fit[g]);
    fprintf(fp, "\n;   %ld runs of the kinematics, %ld iteration%s\n", r->runs, r->iterations,
            r->iterations == 1 ? "" : "s");
    if (flag)
        fprintf(fp, "; FLAGGED: %s\n", flag);
    fprintf(fp, "[bias]\n");
    for (int k = 0; k < IMD_KIN_NCH; k++) {
        double v = c->bias[k];
        int fitted = 0;
        for (int j = 0; j < r->npar; j++)
            if (r->ch[j] == k)
                v = r->value[j], fitted = 1;
        if (v == 0 && !fitted)
            continue;
        char s[32];
        number(s, sizeof s, v);
        fprintf(fp, "%s = %s%s\n", imd_kin_channel[k], s,
                fitted ? "" : " ; as in the drop configuration");
    }
    return imd_tool_file_close(fp, path, err);
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_kin_config cfg;
    imd_fit_config fc;
    imd_table table = {0};
    imd_kin_signals sig = {0};
    imd_fit_result res = {0};
    imd_out out = {0};
    imd_buf summary = {0};
    double rate, release = 0;
    long min_rows, max_iter, mc;

    if (!imd_arg_given(&doc, &args, "drop")) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--drop FILE is required");
        goto fail;
    }
    if (imd_kin_config_read(&cfg, imd_arg_str(&doc, &args, "drop"), &err))
        goto fail;
    imd_fit_defaults(&fc, &cfg);
    release = cfg.release_altitude;
    if (parse_free(imd_arg_str(&doc, &args, "free"), &fc, &err) ||
        (imd_arg_given(&doc, &args, "start") &&
         parse_pairs("start", imd_arg_str(&doc, &args, "start"), "p q r ax ay az", channel_of,
                     set_start, &cfg, &err)) ||
        parse_pairs("weight", imd_arg_str(&doc, &args, "weight"), "pitot drift vcp", group_of,
                    set_weight, &fc, &err) ||
        imd_arg_double(&doc, &args, "t0", -1e9, 1e9, &fc.drift_t0, &err) ||
        imd_arg_double(&doc, &args, "t1", -1e9, 1e9, &fc.drift_t1, &err) ||
        imd_arg_double(&doc, &args, "pitot-t0", -1e9, 1e9, &fc.pitot_t0, &err) ||
        imd_arg_double(&doc, &args, "pitot-t1", -1e9, 1e9, &fc.pitot_t1, &err) ||
        imd_arg_double(&doc, &args, "attitude-sd", 0, 90, &fc.attitude_sd, &err) ||
        imd_arg_long(&doc, &args, "min-rows", 1, 1000000, &min_rows, &err) ||
        imd_arg_long(&doc, &args, "max-iter", 1, 10000, &max_iter, &err) ||
        imd_arg_long(&doc, &args, "mc", 0, 100000, &mc, &err))
        goto fail;
    if (imd_arg_given(&doc, &args, "release-altitude-ft")) {
        if (imd_arg_double(&doc, &args, "release-altitude-ft", 1, 1e6, &release, &err))
            goto fail;
        release *= 0.3048;
    }
    fc.attitude_sd *= M_PI / 180;
    fc.min_rows = min_rows;
    fc.max_iter = (int)max_iter;
    fc.mc = (int)mc;
    if (fc.drift_t1 < fc.drift_t0 || fc.pitot_t1 < fc.pitot_t0) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "a window must end after it starts");
        goto fail;
    }
    /* the files written after the fit, checked before it */
    static const char *const fit_files[] = {".fit.svg", NULL};
    const char *bias = imd_arg_str(&doc, &args, "bias");
    if ((bias && imd_writable_any(bias, "the bias corrections", &err)) ||
        imd_tool_plot_check(&doc, &args, fit_files, &err))
        goto fail;
    /* kin's input columns, every sample required, the record cut at touchdown (as kin) */
    if (imd_table_read(&table, args.noperands ? args.operand[0] : NULL, &err) ||
        imd_kin_signals_load(&sig, &table, &cfg, &rate, &err))
        goto fail;
    if (imd_fit_run(&cfg, &sig, &fc, &res, &err))
        goto fail;

    char flag[160] = "";
    if (release > 0 && res.fallen_fit > release)
        snprintf(flag, sizeof flag, "the distance fallen, %.1f m, exceeds the release altitude, "
                                    "%.1f m, an upper bound (Sec. 3.8.7)",
                 res.fallen_fit, release);

    if (imd_out_init(&out, stdout, NULL, &err))
        goto fail;
    imd_out_provenance(&out, &table.in);
    char s[64], v[32], se[32];
    imd_buf_printf(&summary, "bias corrections of %s:", cfg.name[0] ? cfg.name : "-");
    for (int j = 0; j < res.npar; j++)
        imd_buf_printf(&summary, " %s %.4g +- %.2g", imd_kin_channel[res.ch[j]], res.value[j],
                       1.96 * res.se[j]);
    imd_buf_printf(&summary, " (95 %%); %ld runs%s", res.runs,
                   flag[0] ? "; flagged: fallen past the release altitude" : "");
    if (imd_buf_check(&summary, "the summary", &err))
        goto fail;
    imd_out_history(&out, doc.name, doc.version, args.history, imd_buf_str(&summary));
    imd_out_meta(&out, "kinfit.drop", "%s", cfg.name[0] ? cfg.name : "-");
    imd_buf_reset(&summary);
    for (int j = 0; j < res.npar; j++) {
        imd_buf_sep(&summary, " ");
        imd_buf_puts(&summary, imd_kin_channel[res.ch[j]]);
    }
    if (imd_buf_check(&summary, "the free corrections", &err))
        goto fail;
    imd_out_meta(&out, "kinfit.free", "%s", imd_buf_str(&summary));
    for (int j = 0; j < res.npar; j++) {
        char lo[32], hi[32], st[32], sf[32], sa[32], sw[32];
        number(v, sizeof v, res.value[j]);
        number(se, sizeof se, res.se[j]);
        number(lo, sizeof lo, res.value[j] - 1.96 * res.se[j]);
        number(hi, sizeof hi, res.value[j] + 1.96 * res.se[j]);
        number(st, sizeof st, res.start[j]);
        number(sf, sizeof sf, res.se_fit[j]);
        number(sa, sizeof sa, res.se_sensors[j]);
        number(sw, sizeof sw, res.se_white[j]);
        snprintf(s, sizeof s, "kinfit.%s", imd_kin_channel[res.ch[j]]);
        imd_out_meta(&out, s, "value=%s se=%s ci95=%s..%s start=%s se_fit=%s se_sensors=%s "
                              "se_white=%s",
                     v, se, lo, hi, st, sf, sa, sw);
    }
    {
        char lv[IMD_KIN_NCH][32];
        for (int k = 0; k < IMD_KIN_NCH; k++)
            number(lv[k], sizeof lv[k], res.noise[k]);
        imd_out_meta(&out, "kinfit.noise", "realisations=%d %s=%s %s=%s %s=%s %s=%s %s=%s %s=%s "
                                           "%s=%s",
                     fc.mc, imd_kin_channel[0], lv[0], imd_kin_channel[1], lv[1],
                     imd_kin_channel[2], lv[2], imd_kin_channel[3], lv[3], imd_kin_channel[4],
                     lv[4], imd_kin_channel[5], lv[5], imd_kin_channel[6], lv[6]);
    }
    for (int a = 0; a < res.npar; a++)
        for (int b = a + 1; b < res.npar; b++) {
            number(v, sizeof v, res.corr[a][b]);
            imd_out_meta(&out, "kinfit.correlation", "%s %s %s", imd_kin_channel[res.ch[a]],
                         imd_kin_channel[res.ch[b]], v);
        }
    for (int g = 0; g < IMD_FIT_NGROUPS; g++) {
        char w[32], r0[32], r1[32];
        number(w, sizeof w, fc.weight[g]);
        number(r0, sizeof r0, res.rms_start[g]);
        number(r1, sizeof r1, res.rms_fit[g]);
        snprintf(s, sizeof s, "kinfit.%s", imd_fit_group[g]);
        if (res.n[g])
            imd_out_meta(&out, s, "rows=%ld weight_s_m=%s rms_start_m_s=%s rms_fit_m_s=%s",
                         res.n[g], w, r0, r1);
        else
            imd_out_meta(&out, s, "rows=0 weight_s_m=%s", w);
    }
    imd_out_meta(&out, "kinfit.runs", "%ld", res.runs);
    imd_out_meta(&out, "kinfit.iterations", "%ld", res.iterations);
    {
        char f0[32], f1[32], ra[32];
        number(f0, sizeof f0, res.fallen_start);
        number(f1, sizeof f1, res.fallen_fit);
        number(ra, sizeof ra, release);
        imd_out_meta(&out, "kinfit.fallen_m", "start=%s fit=%s (t = %g to %g s)", f0, f1,
                     res.t_first, res.t_last);
        if (release > 0)
            imd_out_meta(&out, "kinfit.release_altitude_m", "%s", ra);
        else
            imd_out_meta(&out, "kinfit.release_altitude_m", "not given");
        if (flag[0])
            imd_out_meta(&out, "kinfit.flag", "%s", flag);
    }
    imd_out_header(&out, names, NCOLS);
    write_rows(&out, &res);
    if (imd_out_flush(&out, &err))
        goto fail;

    if (imd_arg_given(&doc, &args, "plot")) {
        imd_out copy = {0};
        FILE *copy_fp = NULL;
        char copy_path[] = "/tmp/kinfit-XXXXXX";
        if (imd_tmp_stream_open(copy_path, &copy_fp, &copy, &err))
            goto fail;
        imd_out_header(&copy, names, NCOLS);
        write_rows(&copy, &res);
        imd_status st = imd_out_flush(&copy, &err);
        imd_out_free(&copy);
        fclose(copy_fp);
        if (!st)
            st = plot(copy_path, imd_arg_str(&doc, &args, "plot"), table.in.name, &err);
        remove(copy_path);
        if (st)
            goto fail;
    }
    if (imd_arg_given(&doc, &args, "bias") &&
        write_bias(imd_arg_str(&doc, &args, "bias"), &res, &cfg, table.in.name,
                   flag[0] ? flag : NULL, &err))
        goto fail;
    if (!imd_arg_given(&doc, &args, "quiet")) {
        fprintf(stderr, "kinfit: %s: %zu samples at %g Hz; %ld runs of the kinematics, %ld "
                        "iteration%s\n",
                table.in.name, sig.n, rate, res.runs, res.iterations,
                res.iterations == 1 ? "" : "s");
        for (int j = 0; j < res.npar; j++)
            fprintf(stderr, "kinfit: %-8s %10.5f +- %.5f (95 %%; the fit's %.5f, the sensors' "
                            "%.5f), from %g\n",
                    imd_kin_channel[res.ch[j]], res.value[j], 1.96 * res.se[j],
                    1.96 * res.se_fit[j], 1.96 * res.se_sensors[j], res.start[j]);
        for (int g = 0; g < IMD_FIT_NGROUPS; g++)
            if (res.n[g] && fc.weight[g] > 0)
                fprintf(stderr, "kinfit: %-8s %4ld rows, rms %.4f -> %.4f m/s\n",
                        imd_fit_group[g], res.n[g], res.rms_start[g], res.rms_fit[g]);
        if (release > 0)
            fprintf(stderr, "kinfit: fallen %.1f m (release altitude %.1f m)\n", res.fallen_fit,
                    release);
        else
            fprintf(stderr, "kinfit: fallen %.1f m (no release altitude given)\n", res.fallen_fit);
        if (flag[0])
            fprintf(stderr, "kinfit: flagged: %s\n", flag);
    }
    status = flag[0] ? IMD_EXIT_PARTIAL : IMD_EXIT_OK;
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    imd_buf_free(&summary);
    imd_out_free(&out);
    imd_fit_free(&res);
    imd_kin_signals_free(&sig);
    imd_table_free(&table);
    imd_args_free(&args);
    return status;
}
