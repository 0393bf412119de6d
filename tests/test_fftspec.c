/* fftspec's library half: options refused before any input, windows checked
 * against the record and named by their options, numbers that overflow a
 * double refused instead of written as empty cells. */
#include <stdlib.h>

#include "imd_fftspec.h"
#include "imd_test.h"

#define TONES IMD_SOURCE_DIR "/tests/data/tones.csv"

static int says(imd_status got, imd_status want, const imd_err *err, const char *cause)
{
    int ok = got == want && (want == IMD_OK || strstr(err->msg, cause) != NULL);
    if (!ok)
        fprintf(stderr, "  status %d, message: %s\n", got, err->msg);
    return ok;
}

static void test_parse(void)
{
    imd_fftspec_opts o;
    imd_err err = {0};
    imd_fftspec_opts_init(&o);
    /* --columns= was a heap overflow in imd_fftspec_spectra */
    CHECK(says(imd_fftspec_parse_columns("columns", "", &o, &err), IMD_EUSAGE, &err,
               "option '--columns' names none"));
    CHECK(says(imd_fftspec_parse_columns("columns", "a_m,,b_V", &o, &err), IMD_EUSAGE, &err,
               "has an empty item"));
    CHECK(says(imd_fftspec_parse_columns("columns", "a_m,", &o, &err), IMD_EUSAGE, &err,
               "has an empty item"));
    CHECK(says(imd_fftspec_parse_columns("columns", "t_s", &o, &err), IMD_EUSAGE, &err,
               "'t_s' is the time"));
    CHECK(says(imd_fftspec_parse_columns("columns", "a_m,flags", &o, &err), IMD_EUSAGE, &err,
               "'flags' is text"));
    CHECK(says(imd_fftspec_parse_columns("columns", "a_m,b_V,a_m", &o, &err), IMD_EUSAGE, &err,
               "'a_m' is named twice"));
    CHECK_INT(o.ncolumns, 0);
    CHECK_INT(imd_fftspec_parse_columns("columns", "b_V,a_m", &o, &err), IMD_OK);
    CHECK_INT(o.ncolumns, 2);
    CHECK_STR(o.columns[1], "a_m");

    imd_assignments a = {0};
    CHECK(says(imd_fftspec_parse_assignments("lowpass", "a_m", &a, &err), IMD_EUSAGE, &err,
               "'a_m' is not COL=VALUE"));
    CHECK(says(imd_fftspec_parse_assignments("lowpass", "=2", &a, &err), IMD_EUSAGE, &err,
               "not COL=VALUE"));
    CHECK(says(imd_fftspec_parse_assignments("lowpass", "a_m=x", &a, &err), IMD_EUSAGE, &err,
               "'x' is not a finite number"));
    CHECK(says(imd_fftspec_parse_assignments("lowpass", "a_m=1e999", &a, &err), IMD_EUSAGE,
               &err, "not a finite number"));
    CHECK(says(imd_fftspec_parse_assignments("lowpass", "a_m=1,a_m=2", &a, &err), IMD_EUSAGE,
               &err, "'a_m' is named twice"));
    CHECK(says(imd_fftspec_parse_assignments("bias-to", "t_s=0", &a, &err), IMD_EUSAGE, &err,
               "option '--bias-to': 't_s' is the time"));
    CHECK_INT(a.n, 0);
    CHECK_INT(imd_fftspec_parse_assignments("lowpass", "a_m=2.5,b_V=1", &o.lowpass, &err), IMD_OK);
    CHECK_INT(o.lowpass.n, 2);
    CHECK_NEAR(o.lowpass.a[0].value, 2.5, 0);

    unsigned q;
    CHECK(says(imd_fftspec_parse_quantities("quantities", "", &q, &err), IMD_EUSAGE, &err,
               "names none"));
    CHECK(says(imd_fftspec_parse_quantities("quantities", "A,X", &q, &err), IMD_EUSAGE, &err,
               "'X' is not one of"));
    CHECK_INT(imd_fftspec_parse_quantities("quantities", "A,psd", &q, &err), IMD_OK);
    CHECK_INT(q, IMD_Q_A | IMD_Q_PSD);
    double len, step;
    CHECK_INT(imd_fftspec_parse_partition("partition", "12.5", &len, &step, &err), IMD_EUSAGE);
    CHECK_INT(imd_fftspec_parse_partition("partition", "1:0", &len, &step, &err), IMD_EUSAGE);
    CHECK_INT(imd_fftspec_parse_partition("partition", "-1:1", &len, &step, &err), IMD_EUSAGE);
    CHECK_INT(imd_fftspec_parse_partition("partition", "3.2:1.6", &len, &step, &err), IMD_OK);
    CHECK_NEAR(len, 3.2, 0);
    imd_fftspec_opts_free(&o);
}

static imd_status check(const char *columns, const char *lowpass, const char *bias_to,
                        const char *bias_add, int mode, double t0, double t1, double bt0,
                        double bt1, double taper, imd_err *err)
{
    imd_fftspec_opts o;
    imd_fftspec_opts_init(&o);
    o.mode = mode;
    o.t0 = t0;
    o.t1 = t1;
    o.bias_t0 = bt0;
    o.bias_t1 = bt1;
    o.taper = taper;
    imd_status s;
    if (!(s = imd_fftspec_parse_columns("columns", columns, &o, err)) &&
        !(s = imd_fftspec_parse_assignments("lowpass", lowpass, &o.lowpass, err)) &&
        !(s = imd_fftspec_parse_assignments("bias-to", bias_to, &o.bias_to, err)) &&
        !(s = imd_fftspec_parse_assignments("bias-add", bias_add, &o.bias_add, err)))
        s = imd_fftspec_opts_check(&o, err);
    imd_fftspec_opts_free(&o);
    return s;
}

static void test_check(void)
{
    imd_err err = {0};
    const int F = IMD_FFTSPEC_FILTER, S = IMD_FFTSPEC_SPECTRUM;
    CHECK(says(check(NULL, NULL, NULL, NULL, S, 3, 1, NAN, NAN, 0, &err), IMD_EUSAGE, &err,
               "option '--t1': 1 s lies before --t0 (3 s)"));
    /* --bias-t0 3 --bias-t1 1 was accepted */
    CHECK(says(check(NULL, NULL, NULL, "a_m=1", F, NAN, NAN, 3, 1, 0, &err), IMD_EUSAGE, &err,
               "option '--bias-t1': 1 s lies before --bias-t0 (3 s)"));
    CHECK(says(check(NULL, NULL, NULL, NULL, F, NAN, NAN, NAN, NAN, 0, &err), IMD_EUSAGE, &err,
               "filter mode needs"));
    CHECK(says(check(NULL, "a_m=1", NULL, NULL, S, NAN, NAN, NAN, NAN, 0, &err), IMD_EUSAGE,
               &err, "need --mode filter"));
    CHECK(says(check(NULL, "a_m=-1", NULL, NULL, F, NAN, NAN, NAN, NAN, 0, &err), IMD_EUSAGE,
               &err, "the cut-off of 'a_m' is -1 Hz: it must be above 0"));
    CHECK(says(check(NULL, "a_m=0", NULL, NULL, F, NAN, NAN, NAN, NAN, 0, &err), IMD_EUSAGE,
               &err, "must be above 0"));
    CHECK(says(check(NULL, "a_m=1", NULL, NULL, F, NAN, NAN, NAN, NAN, 2, &err), IMD_EUSAGE,
               &err, "option '--taper': 2 Hz is wider than the cut-off of 'a_m'"));
    CHECK(says(check(NULL, NULL, "a_m=1", NULL, F, NAN, NAN, NAN, NAN, 1, &err), IMD_EUSAGE,
               &err, "'--taper' needs --lowpass"));
    CHECK(says(check(NULL, "a_m=1", NULL, NULL, F, NAN, NAN, 1, NAN, 0, &err), IMD_EUSAGE,
               &err, "need --bias-to or --bias-add"));
    CHECK(says(check(NULL, NULL, "a_m=1", "a_m=2", F, NAN, NAN, NAN, NAN, 0, &err), IMD_EUSAGE,
               &err, "'a_m' is given both --bias-to and --bias-add"));
    CHECK(says(check("b_V", "a_m=1", NULL, NULL, F, NAN, NAN, NAN, NAN, 0, &err), IMD_EUSAGE,
               &err, "option '--lowpass': column 'a_m' is not among --columns"));
    CHECK_INT(check("b_V,a_m", "a_m=1", "b_V=0", NULL, F, 1, 3, 1, 2, 0.5, &err), IMD_OK);
}

/* Open tones.csv with the options of one case. */
static imd_status open_tones(imd_fftspec *fs, imd_fftspec_opts *o, const char *path,
                             imd_err *err)
{
    imd_status s = imd_fftspec_open(fs, path, o, err);
    if (!s)
        s = imd_fftspec_compute(fs, err);
    return s;
}

static void test_windows(void)
{
    imd_fftspec fs;
    imd_fftspec_opts o;
    imd_err err = {0};
    imd_fftspec_opts_init(&o);
    o.t0 = 100;
    CHECK(says(open_tones(&fs, &o, TONES, &err), IMD_EUSAGE, &err,
               "option '--t0': 100 s lies after the record's end (6.3 s)"));
    imd_fftspec_free(&fs);
    o.t0 = NAN;
    o.t1 = -1;
    CHECK(says(open_tones(&fs, &o, TONES, &err), IMD_EUSAGE, &err,
               "option '--t1': -1 s lies before the record's start (0 s)"));
    imd_fftspec_free(&fs);
    o.t0 = 1;
    o.t1 = 1.05;
    CHECK(says(open_tones(&fs, &o, TONES, &err), IMD_EUSAGE, &err,
               "the window [1, 1.05] s (--t0, --t1) holds 1 samples: too few"));
    imd_fftspec_free(&fs);

    /* the bias window: --bias-t0 100 read one past the time array and wrote mean=nan */
    o.t0 = o.t1 = NAN;
    o.mode = IMD_FFTSPEC_FILTER;
    CHECK_INT(imd_fftspec_parse_assignments("bias-add", "a_m=1", &o.bias_add, &err), IMD_OK);
    o.bias_t0 = 100;
    CHECK(says(open_tones(&fs, &o, TONES, &err), IMD_EUSAGE, &err,
               "option '--bias-t0': 100 s lies after the record's end (6.3 s)"));
    imd_fftspec_free(&fs);
    o.bias_t0 = 2.01;
    o.bias_t1 = 2.09;
    CHECK(says(open_tones(&fs, &o, TONES, &err), IMD_EUSAGE, &err,
               "the bias window [2.01, 2.09] s (--bias-t0, --bias-t1) holds 0 samples"));
    imd_fftspec_free(&fs);
    /* before the record window it is honoured, not moved to the window's start */
    o.t0 = 3;
    o.bias_t0 = 1;
    o.bias_t1 = 2;
    CHECK_INT(open_tones(&fs, &o, TONES, &err), IMD_OK);
    CHECK_NEAR(fs.times[fs.b0], 1, 1e-12);
    CHECK_NEAR(fs.times[fs.b1 - 1], 2, 1e-12);
    imd_fftspec_free(&fs);
    imd_fftspec_opts_free(&o);

    imd_fftspec_opts_init(&o);
    o.mode = IMD_FFTSPEC_PARTITIONS;
    o.part_len = 100;
    CHECK(says(open_tones(&fs, &o, TONES, &err), IMD_EUSAGE, &err,
               "option '--partition': partitions of 100 s do not fit the window of 64 samples"));
    imd_fftspec_free(&fs);
    o.part_len = 1e12;
    CHECK(says(open_tones(&fs, &o, TONES, &err), IMD_EUSAGE, &err, "do not fit"));
    imd_fftspec_free(&fs);
    o.part_len = 3.2;
    o.part_step = 0.01;
    CHECK(says(open_tones(&fs, &o, TONES, &err), IMD_EUSAGE, &err,
               "a step of 0.01 s is less than a sample"));
    imd_fftspec_free(&fs);
    o.part_step = 1.6;
    CHECK_INT(open_tones(&fs, &o, TONES, &err), IMD_OK);
    CHECK_INT(fs.nparts, 3);
    imd_fftspec_free(&fs);
    imd_fftspec_opts_free(&o);
}

/* tones.csv with a_m scaled by `scale` (and, with `mix`, every other sample of b_V 1e-300). */
static const char *scaled(double scale, int mix)
{
    FILE *in = fopen(TONES, "r");
    const char *path = imd_test_file("imd_test_fftspec.csv", "");
    FILE *out = fopen(path, "w");
    char line[256];
    int row = 0;
    while (fgets(line, sizeof line, in)) {
        /* a row: three numbers, each ended by a comma (the header is none) */
        double v[3];
        char *p = line, *end = line;
        int k = 0;
        for (; k < 3; k++, p = end + 1) {
            v[k] = strtod(p, &end);
            if (end == p || *end != ',')
                break;
        }
        if (k == 3) {
            fprintf(out, "%.17g,%.17g,%.17g,\n", v[0], v[1] * scale, mix && row % 2 ? 1e-300 : v[2]);
            row++;
        } else {
            fputs(line, out);
        }
    }
    fclose(in);
    fclose(out);
    return path;
}

static void test_overflow(void)
{
    imd_fftspec fs;
    imd_fftspec_opts o;
    imd_err err = {0};
    const int modes[] = {IMD_FFTSPEC_SPECTRUM, IMD_FFTSPEC_PEAKS, IMD_FFTSPEC_PARTITIONS,
                         IMD_FFTSPEC_FILTER};
    for (int m = 0; m < 4; m++) {
        imd_fftspec_opts_init(&o);
        o.mode = modes[m];
        o.part_len = 3.2;
        o.part_step = 1.6;
        if (o.mode == IMD_FFTSPEC_FILTER)
            imd_fftspec_parse_assignments("lowpass", "a_m=1", &o.lowpass, &err);
        /* values near 1e308: every mode wrote empty cells with status 0 */
        CHECK(says(open_tones(&fs, &o, scaled(1e307, 0), &err), IMD_EINPUT, &err,
                   "column 'a_m': "));
        CHECK(strstr(err.msg, "overflows a double (its samples reach 2.99e+307)") != NULL);
        imd_fftspec_free(&fs);
        /* 1e200: the amplitudes are doubles, their squares (the PSD) are not */
        imd_status s = open_tones(&fs, &o, scaled(1e200, 0), &err);
        if (o.mode == IMD_FFTSPEC_FILTER)
            CHECK_INT(s, IMD_OK); /* a low-pass needs no squares */
        else
            CHECK(says(s, IMD_EINPUT, &err, "its power spectral density overflows"));
        imd_fftspec_free(&fs);
        /* the same record at a sane scale is fine */
        CHECK_INT(open_tones(&fs, &o, scaled(1e100, 1), &err), IMD_OK);
        imd_fftspec_free(&fs);
        imd_fftspec_opts_free(&o);
    }
    /* a bias mean that overflows */
    imd_fftspec_opts_init(&o);
    o.mode = IMD_FFTSPEC_FILTER;
    imd_fftspec_parse_assignments("bias-to", "a_m=0", &o.bias_to, &err);
    CHECK(says(open_tones(&fs, &o, scaled(1e307, 0), &err), IMD_EINPUT, &err,
               "column 'a_m': its mean overflows a double"));
    imd_fftspec_free(&fs);
    imd_fftspec_opts_free(&o);

    /* a denormal time step gave an infinite rate and empty frequency cells */
    const char *path = imd_test_file("imd_test_fftspec.csv",
                                     "t_s,a_m\n0,1\n5e-324,2\n1e-323,1\n1.5e-323,2\n");
    imd_fftspec_opts_init(&o);
    CHECK(says(open_tones(&fs, &o, path, &err), IMD_EINPUT, &err,
               "t_s steps by 4.94065645841247e-324 s: too small a step for a rate"));
    CHECK_INT(err.line, 3);
    imd_fftspec_free(&fs);
    imd_fftspec_opts_free(&o);
}

/* Columns beyond the old 32 and names beyond the old 95 characters. */
static void test_wide_and_long(void)
{
    const char *path = imd_test_file("imd_test_fftspec.csv", "");
    FILE *fp = fopen(path, "w");
    char name[1600];
    memset(name, 'n', sizeof name - 1);
    name[sizeof name - 1] = '\0';
    fputs("t_s", fp);
    for (int c = 0; c < 40; c++)
        fprintf(fp, ",%02d%s_m", c, name);
    fputs("\n", fp);
    for (int r = 0; r < 8; r++) {
        fprintf(fp, "%g", r / 10.0);
        for (int c = 0; c < 40; c++)
            fprintf(fp, ",%d", (r * c) % 5);
        fputs("\n", fp);
    }
    fclose(fp);
    imd_fftspec fs;
    imd_fftspec_opts o;
    imd_err err = {0};
    imd_fftspec_opts_init(&o);
    CHECK_INT(open_tones(&fs, &o, path, &err), IMD_OK);
    CHECK_INT(fs.ncols, 40);
    char *buf = NULL;
    size_t len;
    FILE *mem = open_memstream(&buf, &len);
    imd_out out;
    imd_out_init(&out, mem, "memory", NULL);
    imd_fftspec_write_body(&fs, &out);
    CHECK_INT(imd_out_flush(&out, &err), IMD_OK);
    imd_out_free(&out);
    fclose(mem);
    /* "f_Hz" and 5 quantities of 40 columns, each name whole */
    size_t header = strcspn(buf, "\n");
    /* per column A_ B_ F_ psd__sq_per_Hz Fnorm__ratio (32) and 5 commas, 5 names NN...N_m */
    CHECK_INT(header, 4 + 40 * (32 + 5 + 5 * (2 + strlen(name) + 2)));
    free(buf);
    imd_fftspec_free(&fs);
    imd_fftspec_opts_free(&o);
}

int main(void)
{
    test_parse();
    test_check();
    test_windows();
    test_overflow();
    test_wide_and_long();
    return TEST_REPORT();
}
