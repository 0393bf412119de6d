/* compare: the simulated descent laid over the reduced one (docs/compare.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "imd_compare.h"
#include "imd_tool.h"

static const imd_opt options[] = {
    {"t0", 0, "S", NULL, "start of the comparison (default: the common window's)"},
    {"t1", 0, "S", NULL, "end of the comparison (default: the common window's)"},
    {"band", 'b', "DEG", "0.5",
     "an excursion of phi, theta or the attitude begins this far from its mean (peaks --band)"},
    {"plot", 'p', "PREFIX", NULL,
     "draw PREFIX.angles.svg, PREFIX.speeds.svg and PREFIX.trajectory.svg: the two laid over"},
    {"quiet", 'q', NULL, NULL, "no summary on standard error"},
};

static const imd_tool_doc doc = {
    .name = "compare",
    .version = IMD_VERSION,
    .purpose = "compare - the simulated descent laid over the reduced one",
    .synopsis = "[OPTION]... MEASURED SIMULATED",
    .description =
        "Lays a simulated descent (sim's stream) over a measured one (kin's) as the seed "
        "judges its model (Sec. 4.3-4.4, Figs 4.1-4.10, Table 4.1), on the time both cover: "
        "for every quantity both carry (phi, theta, psi, the attitude, u, v and w of P, the "
        "airspeed and angles of attack at the cp, P's position) the measured value, the "
        "simulated one and their difference, a row at each of the measured stream's times in "
        "the window. Where the simulated stream has the same instants its values are taken as "
        "they are; otherwise they are interpolated by Steffen's monotone cubic (psi and beta "
        "unwrapped first, their differences wrapped to +-180 deg).\n\n"
        "The summary, in '#@ compare.*' metadata and on standard error: the distance fallen by "
        "P since release at the window's last instant (the seed's measure, Table 4.1), the "
        "mean descent speed over the window, for phi, theta and the attitude of each stream "
        "the mean frequency, damping and mean peak amplitude as peaks finds them (about each "
        "signal's mean over the window, counted from the second peak), the rms differences, and "
        "the time each stream stops.\n\n"
        "Either stream may be kin's or sim's (two simulations compare as well); anything else, "
        "a missing column, or no common window of two samples is refused.",
    .exit_status = "0 done\n" IMD_EXIT_STATUS_COMMON,
    .examples = "$ decode drops/demo/demo.lst | calib | kin --drop drops/demo/demo.ini --ic ic.ini > kin.csv\n"
                "$ sim --model drops/models/drop02.ini --ic ic.ini > sim.csv\n"
                "$ compare --plot demo kin.csv sim.csv > compare.csv",
    .see_also = "kin(1), sim(1), peaks(1), docs/compare.md",
    .operand = "stream",
    .operands = 2,
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

static const char *const who[2] = {"measured", "simulated"};

/* A stream of kin's or sim's, read whole. */
static imd_status load(imd_table *t, imd_track *tr, const char *path, imd_err *err)
{
    imd_status s = imd_table_read(t, path, err);
    if (s)
        return s;
    if (!imd_in_meta(&t->in, "kin.drop") && !imd_in_meta(&t->in, "sim.model"))
        return imd_err_set(err, IMD_EINPUT, t->in.name, 0,
                           "not a stream of kin's or sim's (no '#@ kin.drop' or '#@ sim.model')");
    return imd_track_from_table(tr, t, err);
}

/* The point P a stream of kin's or sim's is of, from the IMU's virtual origin: a stream that
 * does not say, or says it in other than a number, is refused (the comparison is at one P). */
static const char *const point_key[2] = {"kin.point_z_m", "sim.point_z_m"};

static imd_status stream_point(const imd_in *in, double *z, imd_err *err)
{
    long line = 0;
    for (int k = 0; k < 2 && !line; k++)
        if (imd_in_meta_double(in, point_key[k], z, &line, err))
            return err->status;
    if (!line)
        return imd_err_set(err, IMD_EINPUT, in->name, 0,
                           "no '#@ kin.point_z_m' or '#@ sim.point_z_m': the point P its motion "
                           "is of is not known");
    return IMD_OK;
}

static const char *point_text(const imd_in *in)
{
    const char *v = imd_in_meta(in, point_key[0]);
    return v ? v : imd_in_meta(in, point_key[1]);
}

static void meta_number(imd_out *out, const char *key, const char *fmt_key, double value)
{
    char v[32], name[96];
    imd_format_double(v, sizeof v, value);
    snprintf(name, sizeof name, fmt_key, key);
    imd_out_meta(out, name, "%s", v);
}

static void write_summary(imd_out *out, const imd_comparison *c, const imd_track *tr[2])
{
    imd_out_meta(out, "compare.measured", "%s", tr[0]->name);
    imd_out_meta(out, "compare.simulated", "%s", tr[1]->name);
    char a[32], b[32], d[32];
    imd_format_double(a, sizeof a, c->t0);
    imd_format_double(b, sizeof b, c->t1);
    imd_out_meta(out, "compare.window", "t0=%s t1=%s rows=%zu simulated=%s", a, b, c->n,
                 c->resampled ? "interpolated" : "as given");
    char r[32];
    imd_format_double(a, sizeof a, c->fallen[0]);
    imd_format_double(b, sizeof b, c->fallen[1]);
    imd_format_double(d, sizeof d, c->fallen[1] - c->fallen[0]);
    imd_format_double(r, sizeof r, c->t_release);
    imd_out_meta(out, "compare.fallen_m", "measured=%s simulated=%s difference=%s since_t_s=%s",
                 a, b, d, r);
    imd_format_double(a, sizeof a, c->window_fallen[0]);
    imd_format_double(b, sizeof b, c->window_fallen[1]);
    imd_out_meta(out, "compare.window_fallen_m", "measured=%s simulated=%s", a, b);
    imd_format_double(a, sizeof a, c->descent[0]);
    imd_format_double(b, sizeof b, c->descent[1]);
    imd_out_meta(out, "compare.descent_m_s", "measured=%s simulated=%s", a, b);
    imd_format_double(a, sizeof a, c->t_stop[0]);
    imd_format_double(b, sizeof b, c->t_stop[1]);
    imd_out_meta(out, "compare.stop_s", "measured=%s simulated=%s", a, b);
    for (int k = 0; k < IMD_CMP_NCOLS; k++)
        if (!isnan(c->rms[k]))
            meta_number(out, imd_compare_column[k], "compare.rms.%s", c->rms[k]);
    static const int col[IMD_CMP_NOSC] = {IMD_CMP_PHI, IMD_CMP_THETA, IMD_CMP_ATTITUDE};
    for (int k = 0; k < IMD_CMP_NOSC; k++)
        for (int w = 0; w < 2; w++) {
            const imd_peaks *p = &c->osc[w][k];
            char key[96];
            snprintf(key, sizeof key, "compare.%s.%s", imd_compare_column[col[k]], who[w]);
            if (!p->pairs) {
                imd_out_meta(out, key, "peaks=%zu: fewer than four, no frequency", p->n);
                continue;
            }
            imd_format_double(a, sizeof a, p->mean_frequency);
            imd_format_double(b, sizeof b, p->mean_damping);
            imd_format_double(d, sizeof d, p->mean_amplitude);
            imd_out_meta(out, key, "peaks=%zu frequency_Hz=%s damping_ratio=%s amplitude=%s",
                         p->n, a, b, d);
        }
}

static void say_summary(const imd_comparison *c)
{
    fprintf(stderr, "compare: %zu rows, t = %g-%g s%s\n", c->n, c->t0, c->t1,
            c->resampled ? " (the simulated stream interpolated)" : "");
    fprintf(stderr, "compare: distance fallen by P from t = %g s to %g s: measured %.1f m, "
                    "simulated %.1f m (%+.1f %%); over the window %.1f and %.1f m, mean descent "
                    "%.2f and %.2f m/s\n",
            c->t_release, c->t1, c->fallen[0], c->fallen[1],
            100 * (c->fallen[1] / c->fallen[0] - 1), c->window_fallen[0], c->window_fallen[1],
            c->descent[0], c->descent[1]);
    static const int col[IMD_CMP_NOSC] = {IMD_CMP_PHI, IMD_CMP_THETA, IMD_CMP_ATTITUDE};
    for (int k = 0; k < IMD_CMP_NOSC; k++) {
        fprintf(stderr, "compare: %-12s", imd_compare_column[col[k]]);
        for (int w = 0; w < 2; w++) {
            const imd_peaks *p = &c->osc[w][k];
            if (p->pairs)
                fprintf(stderr, "  %s %.3f Hz, damping %.3f, amplitude %.1f", who[w],
                        p->mean_frequency, p->mean_damping, p->mean_amplitude);
            else
                fprintf(stderr, "  %s: %zu peaks, no frequency", who[w], p->n);
        }
        fputc('\n', stderr);
    }
    fprintf(stderr, "compare: rms differences: u_P %.3f, v_P %.3f, w_P %.3f m/s, alpha_cp %.2f deg; "
                    "the streams stop at %g and %g s\n",
            c->rms[IMD_CMP_UP], c->rms[IMD_CMP_VP], c->rms[IMD_CMP_WP], c->rms[IMD_CMP_ALPHA_CP],
            c->t_stop[0], c->t_stop[1]);
}

static void write_rows(imd_out *out, const imd_comparison *c)
{
    for (size_t i = 0; i < c->n; i++) {
        imd_out_double(out, c->t[i]);
        for (int k = 0; k < IMD_CMP_NCOLS; k++) {
            if (!c->measured[k])
                continue;
            double m = c->measured[k][i], s = c->simulated[k][i], d = s - m;
            imd_out_double(out, m);
            imd_out_double(out, s);
            imd_out_double(out, imd_compare_wraps[k] ? d - 360 * ceil((d - 180) / 360) : d);
        }
        imd_out_end_row(out);
    }
}

/* Figures like the seed's 4.1 and 4.2: each quantity measured (lines) and simulated (dashed). */
static imd_status plot(const char *data, const char *prefix, const imd_comparison *c, imd_err *err)
{
    FILE *gp = imd_gnuplot_open(err);
    if (!gp)
        return err->status;
    fprintf(gp, "set terminal svg size 1000,640 dynamic\nset key noenhanced\nset grid\n"
                "set xlabel 'time t (s)'\n");
    static const char *const panels[2][4] = {{"phi_deg", "theta_deg", "psi_deg", "attitude_deg"},
                                             {"u_P_m_s", "v_P_m_s", "w_P_m_s", "V_cp_m_s"}};
    static const char *const what[2][2] = {
        {"angle (deg)", "Euler angles and attitude, measured and simulated"},
        {"speed (m/s)", "Velocity of P in body axes and airspeed at the cp"}};
    for (int f = 0; f < 2; f++) {
        fputs("set output ", gp);
        imd_gnuplot_string(gp, prefix, imd_plot_kinematics_files[f]); /* the same three */
        fprintf(gp, "\nset ylabel '%s'\nset title \"%s\"\nplot ", what[f][0], what[f][1]);
        int first = 1;
        for (int i = 0; i < 4; i++) {
            int k = -1;
            for (int j = 0; j < IMD_CMP_NCOLS; j++)
                if (strcmp(imd_compare_column[j], panels[f][i]) == 0 && c->measured[j])
                    k = j;
            if (k < 0)
                continue;
            for (int w = 0; w < 2; w++) {
                if (first)
                    imd_gnuplot_string(gp, data, NULL);
                fprintf(gp, "%s using 't_s':'%s_%s' with lines lc %d dt %d title '%s %s'",
                        first ? "" : ", ''", who[w], panels[f][i], i + 1, w ? 2 : 1,
                        panels[f][i], who[w]);
                first = 0;
            }
        }
        fprintf(gp, "\n");
    }
    fputs("set output ", gp);
    imd_gnuplot_string(gp, prefix, imd_plot_kinematics_files[2]);
    fputs("\nset multiplot layout 1,2 title "
          "\"Trajectory of P: measured (solid) and simulated (dashed)\"\n"
          "set xlabel 'X (m)'\nset ylabel 'Y (m)'\nset title 'plan'\nset size ratio -1\nplot ",
          gp);
    imd_gnuplot_string(gp, data, NULL);
    fputs(" using 'measured_X_P_m':'measured_Y_P_m' with lines lc 1 title "
          "'measured', '' using 'simulated_X_P_m':'simulated_Y_P_m' with lines lc 2 dt 2 "
          "title 'simulated'\n"
          "set ylabel 'height, -Z (m)'\nset title 'side'\nset size noratio\n"
          "plot '' using 'measured_X_P_m':(-column('measured_Z_P_m')) with lines lc 1 "
          "title 'measured', '' using 'simulated_X_P_m':(-column('simulated_Z_P_m')) "
          "with lines lc 2 dt 2 title 'simulated'\nunset multiplot\n",
          gp);
    return imd_gnuplot_close(gp, prefix, err);
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_table table[2];
    memset(table, 0, sizeof table);
    imd_track track[2] = {{0}};
    imd_comparison cmp = {0};
    imd_out out = {0}, copy = {0};
    FILE *copy_fp = NULL;
    char copy_path[] = "/tmp/compare-XXXXXX";
    double t0 = -INFINITY, t1 = INFINITY, band = 0.5;
    if (imd_arg_double(&doc, &args, "t0", -1e9, 1e9, &t0, &err) ||
        imd_arg_double(&doc, &args, "t1", -1e9, 1e9, &t1, &err) ||
        imd_arg_double(&doc, &args, "band", 0, 90, &band, &err))
        goto fail;
    if (!(t1 > t0)) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--t1 must lie after --t0");
        goto fail;
    }
    if (imd_tool_plot_check(&doc, &args, imd_plot_kinematics_files, &err))
        goto fail;
    for (int w = 0; w < 2; w++)
        if (load(&table[w], &track[w], args.operand[w], &err))
            goto fail;
    /* P must be one point: kin's reference point, sim's start (both from the IMU's origin) */
    double point[2];
    for (int w = 0; w < 2; w++)
        if (stream_point(&table[w].in, &point[w], &err))
            goto fail;
    if (point[0] != point[1]) {
        imd_err_set(&err, IMD_EINPUT, table[1].in.name, 0,
                    "its P lies %s m from the IMU's origin, %s's %s m: not one point",
                    point_text(&table[1].in), table[0].in.name, point_text(&table[0].in));
        goto fail;
    }
    const imd_track *tr[2] = {&track[0], &track[1]};
    if (imd_compare_run(&track[0], &track[1], t0, t1, band, &cmp, &err))
        goto fail;

    if (imd_out_init(&out, stdout, NULL, &err))
        goto fail;
    for (int w = 0; w < 2; w++)
        imd_out_provenance(&out, &table[w].in);
    char summary[160];
    snprintf(summary, sizeof summary, "the simulated laid over the measured: %zu rows", cmp.n);
    imd_out_history(&out, doc.name, doc.version, args.history, summary);
    write_summary(&out, &cmp, tr);
    /* t_s, then measured_COL, simulated_COL, diff_COL for each quantity both carry */
    const char *names[1 + 3 * IMD_CMP_NCOLS];
    char *owned[3 * IMD_CMP_NCOLS] = {0};
    size_t nn = 0, no = 0;
    names[nn++] = "t_s";
    for (int k = 0; k < IMD_CMP_NCOLS; k++) {
        if (!cmp.measured[k])
            continue;
        static const char *const part[3] = {"measured_", "simulated_", "diff_"};
        for (int j = 0; j < 3; j++) {
            size_t len = strlen(part[j]) + strlen(imd_compare_column[k]) + 1;
            if (!(owned[no] = malloc(len))) {
                imd_err_set(&err, IMD_ENOMEM, NULL, 0, "out of memory");
                for (size_t i = 0; i < no; i++)
                    free(owned[i]);
                goto fail;
            }
            snprintf(owned[no], len, "%s%s", part[j], imd_compare_column[k]);
            names[nn++] = owned[no++];
        }
    }
    imd_out_header(&out, names, nn);
    write_rows(&out, &cmp);
    imd_status run = imd_out_flush(&out, &err);
    if (!run && imd_arg_given(&doc, &args, "plot")) {
        run = imd_tmp_stream_open(copy_path, &copy_fp, &copy, &err);
        if (!run) {
            imd_out_header(&copy, names, nn);
            write_rows(&copy, &cmp);
            run = imd_out_flush(&copy, &err);
            imd_out_free(&copy);
            fclose(copy_fp);
            if (!run)
                run = plot(copy_path, imd_arg_str(&doc, &args, "plot"), &cmp, &err);
            remove(copy_path);
        }
    }
    for (size_t i = 0; i < no; i++)
        free(owned[i]);
    if (run)
        goto fail;
    if (!imd_arg_given(&doc, &args, "quiet"))
        say_summary(&cmp);
    status = IMD_EXIT_OK;
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    imd_comparison_free(&cmp);
    imd_out_free(&out);
    for (int w = 0; w < 2; w++) {
        imd_track_free(&track[w]);
        imd_table_free(&table[w]);
    }
    imd_args_free(&args);
    return status;
}
