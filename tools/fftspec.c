/* fftspec: spectra, dominant modes, partitioned spectra; Fourier low-pass and bias (docs/fftspec.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "imd_fftspec.h"
#include "imd_tool.h"

static const imd_opt options[] = {
    {"mode", 'm', "MODE", "spectrum", "spectrum, peaks, partitions or filter"},
    {"columns", 'c', "LIST", NULL, "columns to analyse, comma-separated (default: all but t_s and flags)"},
    {"t0", 0, "S", NULL, "record window start, s (default: the record's start)"},
    {"t1", 0, "S", NULL, "record window end, s (default: the record's end)"},
    {"weighting", 'w', "KIND", "uniform", "weighting of the record: uniform (the seed's) or hann"},
    {"fill", 0, "HOW", "none", "missing samples: none (refuse) or linear (interpolate, flag I)"},
    {"quantities", 0, "LIST", "A,B,F,psd,Fnorm", "spectrum mode: which quantities to write"},
    {"peaks", 'n', "N", "3", "peaks mode: strongest modes per column"},
    {"partition", 0, "LEN:STEP", "12.5:6.25", "partitions mode: length and step, s (the seed's Fig. 3.71)"},
    {"lowpass", 'l', "COL=HZ,...", NULL, "filter mode: remove components at and above HZ in the window"},
    {"taper", 0, "HZ", "0", "filter mode: raised-cosine transition below the cut-off, Hz wide"},
    {"bias-to", 0, "COL=VALUE,...", NULL, "filter mode: correct COL so that its mean becomes VALUE"},
    {"bias-add", 0, "COL=VALUE,...", NULL, "filter mode: add the correction VALUE to COL"},
    {"bias-t0", 0, "S", NULL, "start of the window the bias is estimated in (default: t0)"},
    {"bias-t1", 0, "S", NULL, "end of the window the bias is estimated in (default: t1)"},
    {"alias-limit", 0, "SHARE", "0.05", "warn when this share of a column's variance lies at 0.8-1 of Nyquist"},
    {"plot", 'p', "FILE", NULL, "spectrum mode: draw the normalised amplitude spectra to FILE.svg or FILE.png (gnuplot)"},
    {"measure", 0, NULL, NULL, "plan with FFTW_MEASURE instead of FFTW_ESTIMATE"},
    {"wisdom", 0, "FILE", NULL, "FFTW wisdom: read from FILE if it exists, written back after"},
    {"quiet", 'q', NULL, NULL, "no summary or warnings on standard error"},
};

static const imd_tool_doc doc = {
    .name = "fftspec",
    .version = IMD_VERSION,
    .purpose = "fftspec - spectra of a drop's signals, Fourier low-pass filtering and bias correction",
    .synopsis = "[OPTION]... [STREAM]",
    .description =
        "Reads any imudrop stream (STREAM, or standard input; calib's output above all) and "
        "either writes spectra of chosen columns over a record window, or writes the stream "
        "back low-pass filtered and bias-corrected (seed Secs 3.8.2, 3.8.4, 3.9, App. C5).\n\n"
        "spectrum: per frequency f_k = k/T the Fourier coefficients A_k, B_k and the amplitude "
        "F_k in the signal's unit, the one-sided power spectral density in unit^2/Hz, and F_k "
        "normalised by its largest value at non-zero frequency. peaks: the strongest modes with "
        "interpolated frequency and amplitude. partitions: the strongest mode of overlapping "
        "partitions (the seed's stationarity test). filter: the Fourier series truncated at "
        "and above a cut-off inside the window, and biases estimated and corrected by one "
        "constant over the whole record.\n\n"
        "A record with missing samples in the window is refused, naming the gap, unless --fill "
        "linear interpolates them (flagged I). A warning is given when a column carries more "
        "than --alias-limit of its variance near the Nyquist frequency.",
    .exit_status = "0 done\n" IMD_EXIT_STATUS_COMMON,
    .examples = "$ calib demo.codes.csv | fftspec --columns p_rad_s,q_rad_s --plot rates.svg\n"
                "$ fftspec -m filter --lowpass dp_mmH2O=2.5 --bias-to az_m_s2=-9.8125 drop.csv",
    .operand = "stream",
    .see_also = "calib(1), kin(1), docs/fftspec.md",
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

enum { MODE_SPECTRUM, MODE_PEAKS, MODE_PARTITIONS, MODE_FILTER };

typedef struct assignment {
    char column[96];
    double value;
} assignment;

/* "COL=VALUE,COL=VALUE" */
static imd_status parse_assignments(const char *option, const char *list, assignment *a, int max,
                                    int *n, imd_err *err)
{
    char copy[2048];
    snprintf(copy, sizeof copy, "%s", list ? list : "");
    *n = 0;
    for (char *save, *item = strtok_r(copy, ",", &save); item; item = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(item, '='), *end;
        if (!eq || eq == item || *n == max || (size_t)(eq - item) >= sizeof a->column)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s': '%s' is not COL=VALUE",
                               option, item);
        a[*n].value = strtod(eq + 1, &end);
        if (end == eq + 1 || *end || !isfinite(a[*n].value))
            return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s': '%s' is not a number",
                               option, eq + 1);
        snprintf(a[*n].column, sizeof a->column, "%.*s", (int)(eq - item), item);
        (*n)++;
    }
    return IMD_OK;
}

/* The columns filter mode needs: those it changes, unless --columns says. */
static void filter_columns(char *buf, size_t size, const assignment *groups[3], const int n[3])
{
    size_t used = 0;
    buf[0] = '\0';
    for (int g = 0; g < 3; g++)
        for (int i = 0; i < n[g]; i++) {
            char probe[100];
            snprintf(probe, sizeof probe, ",%s,", groups[g][i].column);
            char have[2100];
            snprintf(have, sizeof have, ",%s,", buf);
            if (!strstr(have, probe))
                used += (size_t)snprintf(buf + used, size - used, "%s%s", used ? "," : "",
                                         groups[g][i].column);
        }
}

static int plot(const imd_fftspec *fs, const char *spectra_path, const char *file,
                const char *source, imd_err *err)
{
    const char *ext = strrchr(file, '.');
    const char *term = ext && strcmp(ext, ".png") == 0 ? "pngcairo size 1000,640"
                                                       : "svg size 1000,640 dynamic";
    FILE *gp = imd_gnuplot_open(err);
    if (!gp)
        return err->status;
    fprintf(gp, "set terminal %s\nset output '%s'\nset key autotitle columnhead\n"
                "set xlabel 'frequency f (Hz)'\nset ylabel 'normalised amplitude F/F_{max} (1)'\n"
                "set title \"Normalised amplitude spectra: %s, t = %g to %g s, %s weighting\" noenhanced\n"
                "set grid\nset yrange [0:*]\nplot ",
            term, file, source, fs->times[fs->i0], fs->times[fs->i1 - 1],
            fs->window == IMD_WINDOW_HANN ? "Hann" : "uniform");
    /* every ::1 leaves out f = 0: the mean is no part of a spectrum's shape */
    for (int c = 0; c < fs->ncols; c++)
        fprintf(gp, "%s'%s' every ::1 using 1:%d with lines title '%s' noenhanced", c ? ", " : "",
                spectra_path, 2 + 5 * c + 4, fs->table.in.cols[fs->col[c]]);
    fprintf(gp, "\n");
    return imd_gnuplot_close(gp, file, err);
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_fftspec fs = {0};
    imd_out out = {0};
    FILE *tmp = NULL;
    char tmp_path[] = "/tmp/fftspec-XXXXXX";
    int mode = 0, weighting = 0, fill = 0, quiet = imd_arg_given(&doc, &args, "quiet");
    double t0 = NAN, t1 = NAN, taper = 0, alias_limit = 0.05, bt0 = NAN, bt1 = NAN;
    long npeaks = 3;
    assignment low[32], to[32], add[32];
    int nlow = 0, nto = 0, nadd = 0;
    const char *wisdom = imd_arg_str(&doc, &args, "wisdom");
    const char *source = args.noperands ? args.operand[0] : "(standard input)";

    if (imd_arg_choice(&doc, &args, "mode", "spectrum peaks partitions filter", &mode, &err) ||
        imd_arg_choice(&doc, &args, "weighting", imd_window_words, &weighting, &err) ||
        imd_arg_choice(&doc, &args, "fill", "none linear", &fill, &err) ||
        imd_arg_double(&doc, &args, "t0", -1e12, 1e12, &t0, &err) ||
        imd_arg_double(&doc, &args, "t1", -1e12, 1e12, &t1, &err) ||
        imd_arg_double(&doc, &args, "bias-t0", -1e12, 1e12, &bt0, &err) ||
        imd_arg_double(&doc, &args, "bias-t1", -1e12, 1e12, &bt1, &err) ||
        imd_arg_double(&doc, &args, "taper", 0, 1e9, &taper, &err) ||
        imd_arg_double(&doc, &args, "alias-limit", 0, 1, &alias_limit, &err) ||
        imd_arg_long(&doc, &args, "peaks", 1, 1000, &npeaks, &err) ||
        parse_assignments("lowpass", imd_arg_str(&doc, &args, "lowpass"), low, 32, &nlow, &err) ||
        parse_assignments("bias-to", imd_arg_str(&doc, &args, "bias-to"), to, 32, &nto, &err) ||
        parse_assignments("bias-add", imd_arg_str(&doc, &args, "bias-add"), add, 32, &nadd, &err))
        goto fail;
    unsigned quantities = 0;
    {
        char copy[256];
        snprintf(copy, sizeof copy, "%s", imd_arg_str(&doc, &args, "quantities"));
        for (char *save, *q = strtok_r(copy, ",", &save); q; q = strtok_r(NULL, ",", &save)) {
            int k = imd_word_index(imd_quantity_words, q, strlen(q));
            if (k < 0) {
                imd_err_set(&err, IMD_EUSAGE, NULL, 0,
                            "option '--quantities': '%s' is not one of: %s", q, imd_quantity_words);
                goto fail;
            }
            quantities |= 1u << k;
        }
        if (!quantities) {
            imd_err_set(&err, IMD_EUSAGE, NULL, 0, "option '--quantities' names none");
            goto fail;
        }
    }
    if (mode != MODE_SPECTRUM && imd_arg_given(&doc, &args, "plot")) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--plot draws spectra: it needs --mode spectrum");
        goto fail;
    }
    if (mode == MODE_FILTER && nlow + nto + nadd == 0) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "filter mode needs --lowpass, --bias-to or --bias-add");
        goto fail;
    }
    if (mode != MODE_FILTER && nlow + nto + nadd > 0) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--lowpass and --bias-* need --mode filter");
        goto fail;
    }
    char columns[2048];
    const char *cols = imd_arg_str(&doc, &args, "columns");
    if (mode == MODE_FILTER && !cols) {
        const assignment *groups[3] = {low, to, add};
        int counts[3] = {nlow, nto, nadd};
        filter_columns(columns, sizeof columns, groups, counts);
        cols = columns;
    }
    if (wisdom)
        fftw_import_wisdom_from_filename(wisdom); /* absent on the first run: that is fine */
    unsigned flags = imd_arg_given(&doc, &args, "measure") ? FFTW_MEASURE : FFTW_ESTIMATE;
    if (imd_fftspec_open(&fs, args.noperands ? args.operand[0] : NULL, cols, t0, t1, fill,
                         (imd_window)weighting, flags, &err) ||
        imd_out_init(&out, stdout, NULL, &err))
        goto fail;
    if (mode != MODE_FILTER) /* only filtering writes the cells back */
        imd_table_drop_cells(&fs.table);

    size_t n = fs.i1 - fs.i0;
    char summary[2048], list[2048];
    size_t used = 0;
    double T = (double)n / fs.rate;
    char notes[32][512]; /* metadata known only after the work: written after the history */
    int nnotes = 0;
    imd_out_provenance(&out, &fs.table.in);
    if (mode == MODE_FILTER) {
        used = 0;
        for (int i = 0; i < nlow; i++) {
            int c = imd_fftspec_index(&fs, low[i].column);
            if (c < 0) {
                imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--lowpass: no column '%s' loaded", low[i].column);
                goto fail;
            }
            imd_fftspec_lowpass(&fs, c, low[i].value, taper);
            used += (size_t)snprintf(summary + used, sizeof summary - used, "%slow-pass %s at %g Hz",
                                     used ? "; " : "", low[i].column, low[i].value);
        }
        size_t ba = fs.i0, bb = fs.i1;
        while (!isnan(bt0) && ba < fs.table.nrows && fs.times[ba] < bt0 - 1e-9 / fs.rate)
            ba++;
        if (!isnan(bt1))
            for (bb = ba; bb < fs.table.nrows && fs.times[bb] <= bt1 + 1e-9 / fs.rate;)
                bb++;
        for (int g = 0; g < 2; g++)
            for (int i = 0; i < (g ? nadd : nto); i++) {
                const assignment *a = g ? &add[i] : &to[i];
                int c = imd_fftspec_index(&fs, a->column);
                if (c < 0) {
                    imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--bias: no column '%s' loaded", a->column);
                    goto fail;
                }
                double mean = imd_fftspec_mean(&fs, c, ba, bb);
                double corr = g ? a->value : a->value - mean;
                if (!isfinite(corr)) {
                    imd_err_set(&err, IMD_EINPUT, fs.table.in.name, 0,
                                "column '%s' has no sample in the bias window", a->column);
                    goto fail;
                }
                imd_fftspec_add(&fs, c, corr);
                char m[32], k[32], ta[32], tb[32];
                imd_format_double(m, sizeof m, mean);
                imd_format_double(k, sizeof k, corr);
                imd_format_double(ta, sizeof ta, fs.times[ba]);
                imd_format_double(tb, sizeof tb, fs.times[bb - 1]);
                if (nnotes < 32)
                    snprintf(notes[nnotes++], sizeof notes[0],
                             "%.95s mean=%.31s t0=%.31s t1=%.31s correction=%.31s%s", a->column, m, ta, tb, k,
                             g ? " (given)" : " (to the preferred mean)");
                used += (size_t)snprintf(summary + used, sizeof summary - used, "%sbias %s %+g",
                                         used ? "; " : "", a->column, corr);
            }
        imd_out_history(&out, doc.name, doc.version, args.history, summary);
        for (int i = 0; i < nnotes; i++)
            imd_out_meta(&out, "fftspec.bias", "%s", notes[i]);
        for (int i = 0; i < nlow; i++)
            imd_out_meta(&out, "fftspec.lowpass", "%s cutoff_Hz=%g taper_Hz=%g", low[i].column,
                         low[i].value, taper);
    } else {
        static const char *const names[] = {"spectrum", "peaks", "partitions"};
        char df[32], Ts[32], ta[32], tb[32];
        imd_format_double(df, sizeof df, fs.rate / (double)n);
        imd_format_double(Ts, sizeof Ts, T);
        imd_format_double(ta, sizeof ta, fs.times[fs.i0]);
        imd_format_double(tb, sizeof tb, fs.times[fs.i1 - 1]);
        snprintf(summary, sizeof summary, "%s: columns=%d samples=%zu t=%s..%s s",
                 names[mode], fs.ncols, n, ta, tb);
        imd_out_history(&out, doc.name, doc.version, args.history, summary);
        imd_out_meta(&out, "fftspec.window", "t0=%s t1=%s samples=%zu T_s=%s df_Hz=%s", ta, tb,
                     n, Ts, df);
        imd_out_meta(&out, "fftspec.weighting", "%s", weighting ? "hann" : "uniform");
    }
    used = 0;
    for (int c = 0; c < fs.ncols; c++)
        if (fs.nfilled[c])
            used += (size_t)snprintf(list + used, sizeof list - used, "%s%s=%zu", used ? " " : "",
                                     fs.table.in.cols[fs.col[c]], fs.nfilled[c]);
    if (used)
        imd_out_meta(&out, "fftspec.filled", "%s", list);

    if (mode == MODE_SPECTRUM) {
        double share[IMD_FFTSPEC_MAX_COLUMNS];
        if (imd_fftspec_alias(&fs, share, &err))
            goto fail;
        used = 0;
        for (int c = 0; c < fs.ncols; c++) {
            char v[32];
            imd_format_double(v, sizeof v, share[c]);
            used += (size_t)snprintf(list + used, sizeof list - used, "%s%s=%s", used ? " " : "",
                                     fs.table.in.cols[fs.col[c]], v);
            if (share[c] > alias_limit && !quiet)
                fprintf(stderr, "fftspec: %s: %.1f%% of its variance lies at 0.8-1.0 of the "
                                "Nyquist frequency (%g Hz): aliasing likely\n",
                        fs.table.in.cols[fs.col[c]], 100 * share[c], fs.rate / 2);
        }
        imd_out_meta(&out, "fftspec.alias_share", "%s", list);
        if (imd_fftspec_spectra(&fs, &out, quantities, &err))
            goto fail;
        if (imd_arg_given(&doc, &args, "plot")) {
            /* gnuplot reads the spectra from a file of their own */
            imd_out file_out = {0};
            if (imd_tmp_stream_open(tmp_path, &tmp, &file_out, &err))
                goto fail;
            imd_status st = imd_fftspec_spectra(&fs, &file_out, IMD_Q_ALL, &err); /* the plot reads column 5 of each */
            if (!st)
                st = imd_out_flush(&file_out, &err);
            imd_out_free(&file_out);
            fclose(tmp);
            tmp = NULL;
            if (st || plot(&fs, tmp_path, imd_arg_str(&doc, &args, "plot"), source, &err))
                goto fail;
        }
    } else if (mode == MODE_PEAKS) {
        if (imd_fftspec_peaks(&fs, &out, (int)npeaks, &err))
            goto fail;
    } else if (mode == MODE_PARTITIONS) {
        const char *p = imd_arg_str(&doc, &args, "partition");
        char *end;
        double len = strtod(p, &end), step = 0;
        if (*end == ':')
            step = strtod(end + 1, &end);
        if (*end || !(len > 0) || !(step > 0)) {
            imd_err_set(&err, IMD_EUSAGE, NULL, 0, "option '--partition': '%s' is not LEN:STEP", p);
            goto fail;
        }
        if (imd_fftspec_partitions(&fs, &out, len, step, &err))
            goto fail;
    } else {
        imd_fftspec_write(&fs, &out);
    }
    if (imd_out_flush(&out, &err))
        goto fail;
    if (wisdom)
        fftw_export_wisdom_to_filename(wisdom);
    status = IMD_EXIT_OK;
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    if (tmp)
        fclose(tmp);
    if (strcmp(tmp_path, "/tmp/fftspec-XXXXXX") != 0)
        remove(tmp_path);
    imd_out_free(&out);
    imd_fftspec_free(&fs);
    fftw_cleanup();
    imd_args_free(&args);
    return status;
}
