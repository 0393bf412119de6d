/* fftspec: spectra, dominant modes, partitioned spectra; Fourier low-pass and bias (docs/fftspec.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "imd_buf.h"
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
    .examples = "$ decode -q drops/demo/demo.lst | calib -q > demo.si.csv\n"
                "$ fftspec --columns p_rad_s,q_rad_s --plot rates.svg demo.si.csv > rates.csv\n"
                "$ fftspec -m filter --lowpass dp_mmH2O=2.5 --bias-to az_m_s2=-9.8125 demo.si.csv > demo.filtered.csv",
    .operand = "stream",
    .see_also = "calib(1), kin(1), docs/fftspec.md",
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

/* The options into o, each checked, before any input is read (GMT's habit). */
static imd_status parse(const imd_args *args, imd_fftspec_opts *o, imd_err *err)
{
    int weighting = 0;
    long npeaks = o->npeaks;
    imd_status s;
    if ((s = imd_arg_choice(&doc, args, "mode", imd_fftspec_mode_words, &o->mode, err)) ||
        (s = imd_arg_choice(&doc, args, "weighting", imd_window_words, &weighting, err)) ||
        (s = imd_arg_choice(&doc, args, "fill", "none linear", &o->fill, err)) ||
        (s = imd_arg_double(&doc, args, "t0", -1e12, 1e12, &o->t0, err)) ||
        (s = imd_arg_double(&doc, args, "t1", -1e12, 1e12, &o->t1, err)) ||
        (s = imd_arg_double(&doc, args, "bias-t0", -1e12, 1e12, &o->bias_t0, err)) ||
        (s = imd_arg_double(&doc, args, "bias-t1", -1e12, 1e12, &o->bias_t1, err)) ||
        (s = imd_arg_double(&doc, args, "taper", 0, 1e9, &o->taper, err)) ||
        (s = imd_arg_double(&doc, args, "alias-limit", 0, 1, &o->alias_limit, err)) ||
        (s = imd_arg_long(&doc, args, "peaks", 1, 1000, &npeaks, err)) ||
        (s = imd_fftspec_parse_columns("columns", imd_arg_str(&doc, args, "columns"), o, err)) ||
        (s = imd_fftspec_parse_quantities("quantities", imd_arg_str(&doc, args, "quantities"),
                                          &o->quantities, err)) ||
        (s = imd_fftspec_parse_partition("partition", imd_arg_str(&doc, args, "partition"),
                                         &o->part_len, &o->part_step, err)) ||
        (s = imd_fftspec_parse_assignments("lowpass", imd_arg_str(&doc, args, "lowpass"),
                                           &o->lowpass, err)) ||
        (s = imd_fftspec_parse_assignments("bias-to", imd_arg_str(&doc, args, "bias-to"),
                                           &o->bias_to, err)) ||
        (s = imd_fftspec_parse_assignments("bias-add", imd_arg_str(&doc, args, "bias-add"),
                                           &o->bias_add, err)) ||
        (s = imd_fftspec_opts_check(o, err)))
        return s;
    o->window = (imd_window)weighting;
    o->npeaks = (int)npeaks;
    o->fftw_flags = imd_arg_given(&doc, args, "measure") ? FFTW_MEASURE : FFTW_ESTIMATE;
    const char *plot = imd_arg_str(&doc, args, "plot"), *wisdom = imd_arg_str(&doc, args, "wisdom");
    if (plot && o->mode != IMD_FFTSPEC_SPECTRUM)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "--plot draws spectra: it needs --mode spectrum");
    if (plot && (s = imd_writable(plot, "the picture", err)))
        return s;
    return wisdom ? imd_wisdom_load(wisdom, err) : IMD_OK;
}

static imd_status plot(const imd_fftspec *fs, const char *file, const char *source, imd_err *err)
{
    /* gnuplot reads the spectra from a file of their own, with every quantity */
    char path[] = "/tmp/fftspec-XXXXXX";
    FILE *tmp;
    imd_out out;
    imd_status s = imd_tmp_stream_open(path, &tmp, &out, err);
    if (s)
        return s;
    imd_fftspec_write_spectra(fs, &out, IMD_Q_ALL);
    s = imd_out_flush(&out, err);
    imd_out_free(&out);
    fclose(tmp);
    const char *ext = strrchr(file, '.');
    const char *term = ext && strcmp(ext, ".png") == 0 ? "pngcairo size 1000,640"
                                                       : "svg size 1000,640 dynamic";
    FILE *gp = s ? NULL : imd_gnuplot_open(err);
    if (gp) {
        /* every name from outside quoted by imd_gnuplot_string: nothing in it runs */
        imd_buf title = {0}; /* a title cut short only when memory is out */
        imd_buf_printf(&title, "%s, t = %g to %g s, %s weighting", source, fs->times[fs->i0],
                       fs->times[fs->i1 - 1],
                       fs->opts->window == IMD_WINDOW_HANN ? "Hann" : "uniform");
        fprintf(gp, "set terminal %s\nset output ", term);
        imd_gnuplot_string(gp, file, NULL);
        fputs("\nset key autotitle columnhead\nset xlabel 'frequency f (Hz)'\n"
              "set ylabel 'normalised amplitude F/F_{max} (1)'\nset title ", gp);
        imd_gnuplot_string(gp, "Normalised amplitude spectra: ", imd_buf_str(&title));
        imd_buf_free(&title);
        fputs(" noenhanced\nset grid\nset yrange [0:*]\nplot ", gp);
        /* every ::1 leaves out f = 0: the mean is no part of a spectrum's shape */
        for (int c = 0; c < fs->ncols; c++) {
            fputs(c ? ", " : "", gp);
            imd_gnuplot_string(gp, path, NULL);
            fprintf(gp, " every ::1 using 1:%d with lines title ", 2 + 5 * c + 4);
            imd_gnuplot_string(gp, imd_fftspec_name(fs, c), NULL);
            fputs(" noenhanced", gp);
        }
        fprintf(gp, "\n");
        s = imd_gnuplot_close(gp, file, err);
    } else if (!s) {
        s = err->status;
    }
    remove(path);
    return s;
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_fftspec_opts o;
    imd_fftspec fs = {0};
    imd_out out = {0};
    imd_buf summary = {0};
    const char *source = args.noperands ? args.operand[0] : "(standard input)";
    const char *plot_file = imd_arg_str(&doc, &args, "plot");
    const char *wisdom = imd_arg_str(&doc, &args, "wisdom");
    imd_fftspec_opts_init(&o);
    if (parse(&args, &o, &err) ||
        imd_fftspec_open(&fs, args.noperands ? args.operand[0] : NULL, &o, &err) ||
        imd_fftspec_compute(&fs, &err) || imd_out_init(&out, stdout, NULL, &err))
        goto fail;
    for (int c = 0; o.mode == IMD_FFTSPEC_SPECTRUM && c < fs.ncols; c++)
        if (fs.c[c].alias_share > o.alias_limit && !imd_arg_given(&doc, &args, "quiet"))
            fprintf(stderr, "fftspec: %s: %.1f%% of its variance lies at 0.8-1.0 of the Nyquist "
                            "frequency (%g Hz): aliasing likely\n",
                    imd_fftspec_name(&fs, c), 100 * fs.c[c].alias_share, fs.rate / 2);
    imd_fftspec_summary(&fs, &summary);
    if (imd_buf_check(&summary, "the summary", &err))
        goto fail;
    imd_out_provenance(&out, &fs.table.in);
    imd_out_history(&out, doc.name, doc.version, args.history, imd_buf_str(&summary));
    imd_fftspec_write_meta(&fs, &out);
    imd_fftspec_write_body(&fs, &out);
    if (imd_out_flush(&out, &err) || (plot_file && plot(&fs, plot_file, source, &err)) ||
        (wisdom && imd_wisdom_save(wisdom, &err)))
        goto fail;
    status = IMD_EXIT_OK;
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    imd_buf_free(&summary);
    imd_out_free(&out);
    imd_fftspec_free(&fs);
    imd_fftspec_opts_free(&o);
    fftw_cleanup();
    imd_args_free(&args);
    return status;
}
