/* The stream convention: writing strictly, reading leniently, provenance. */
#include <stdlib.h>

#include <csv.h>

#include "imd_stream.h"
#include "imd_table.h"
#include "imd_test.h"

static char *write_to_string(void (*fill)(imd_out *), size_t *len)
{
    char *buf = NULL;
    FILE *fp = open_memstream(&buf, len);
    imd_out out;
    imd_out_init(&out, fp, "memory", NULL);
    fill(&out);
    imd_out_flush(&out, NULL);
    imd_out_free(&out);
    fclose(fp);
    return buf;
}

static void fill_example(imd_out *out)
{
    imd_out_line(out, "# synth 0.1.0 | --seed=1 | made up");
    imd_out_history(out, "decode", "0.1.0", "--layout=x.ini in.lst", "408 frames");
    imd_out_meta(out, "rate_hz", "%d", 10);
    const char *cols[] = {"t_s", "p_code", "flags"};
    imd_out_header(out, cols, 3);
    imd_out_time(out, 0, 10);
    imd_out_int(out, 2085);
    imd_out_missing(out);
    imd_out_end_row(out);
    imd_out_time(out, 3, 10);
    imd_out_missing(out);
    imd_out_text(out, "p:M");
    imd_out_end_row(out);
    imd_out_double(out, 0.1 + 0.2);
    imd_out_int(out, -7);
    imd_out_text(out, "a,b \"c\"");
    imd_out_end_row(out);
}

static void test_write(void)
{
    size_t len;
    char *s = write_to_string(fill_example, &len);
    CHECK_STR(s, "# synth 0.1.0 | --seed=1 | made up\n"
                 "# decode 0.1.0 | --layout=x.ini in.lst | 408 frames\n"
                 "#@ rate_hz 10\n"
                 "t_s,p_code,flags\n"
                 "0,2085,\n"
                 "0.3,,p:M\n"
                 "0.30000000000000004,-7,\"a,b \"\"c\"\"\"\n");
    free(s);
}

static void test_format_double(void)
{
    char buf[32];
    const double values[] = {0.1, 1.0 / 3.0, 2.5e-300, 1e22, -0.0, 123456789.123, 5e-324,
                             1.7976931348623157e308};
    for (size_t i = 0; i < sizeof values / sizeof values[0]; i++) {
        imd_format_double(buf, sizeof buf, values[i]);
        CHECK(strtod(buf, NULL) == values[i]);
    }
    imd_format_double(buf, sizeof buf, 0.1);
    CHECK_STR(buf, "0.1");
    imd_format_double(buf, sizeof buf, 1.0 / 3.0);
    CHECK_STR(buf, "0.33333333333333331"); /* 15 digits do not read back: 17 */
}

static void fill_times(imd_out *out)
{
    /* every k at several rates: the exact path must equal the division */
    const double rates[] = {10, 20, 8, 3, 7.5, 1000};
    for (size_t r = 0; r < 6; r++)
        for (uint64_t k = 0; k < 2000; k += 7) {
            imd_out_time(out, k, rates[r]);
            imd_out_end_row(out);
        }
}

static void test_time_round_trip(void)
{
    size_t len;
    char *s = write_to_string(fill_times, &len);
    const double rates[] = {10, 20, 8, 3, 7.5, 1000};
    char *p = s;
    int bad = 0;
    for (size_t r = 0; r < 6; r++)
        for (uint64_t k = 0; k < 2000; k += 7) {
            char *end;
            double t = strtod(p, &end);
            bad += t != (double)k / rates[r];
            p = end + 1;
        }
    CHECK_INT(bad, 0);
    CHECK(strncmp(s, "0\n0.7\n1.4\n", 10) == 0);
    free(s);
}

static const char *write_file(const char *name, const char *text)
{
    return imd_test_file(name, text);
}

static void test_read(void)
{
    const char *path = write_file("imd_test_stream.csv",
                                  "# decode 0.1.0 | a | b\r\n"
                                  "#@ rate_hz  10 \r\n"
                                  "#@ channels p q\r\n"
                                  "#@ rate_hz 20\r\n"
                                  "\r\n"
                                  " t_s , p_code,\"flags\"\r\n"
                                  "0, 2085 ,\r\n"
                                  "\r\n"
                                  "# a comment among the rows\r\n"
                                  "0.1,,\"p:M\r\nsecond line\"\r\n"
                                  "0.2,7,x");
    imd_in in;
    imd_err err = {0};
    CHECK_INT(imd_in_open(&in, path, &err), IMD_OK);
    CHECK_INT(in.ncomments, 4);
    CHECK_STR(in.comments[0], "# decode 0.1.0 | a | b");
    CHECK_STR(imd_in_meta(&in, "rate_hz"), "20"); /* the later line wins */
    CHECK_STR(imd_in_meta(&in, "channels"), "p q");
    CHECK(imd_in_meta(&in, "nothing") == NULL);
    /* a metadata number: the later line's, with its line; "p q" is not one, and names line 3 */
    double z;
    long zline;
    CHECK_INT(imd_in_meta_double(&in, "rate_hz", &z, &zline, &err), IMD_OK);
    CHECK(z == 20 && zline == 4);
    CHECK_INT(imd_in_meta_double(&in, "nothing", &z, &zline, &err), IMD_OK);
    CHECK(zline == 0 && isnan(z));
    CHECK_INT(imd_in_meta_double(&in, "channels", &z, &zline, &err), IMD_EINPUT);
    CHECK_INT(err.line, 3);
    CHECK_STR(err.msg, "#@ channels: 'p q' is not a number");
    memset(&err, 0, sizeof err);
    CHECK_INT(in.ncols, 3);
    CHECK_STR(in.cols[0], "t_s");
    CHECK_INT(imd_in_col(&in, "flags"), 2);
    CHECK_INT(imd_in_col(&in, "q_code"), -1);

    double x;
    int missing;
    CHECK_INT(imd_in_row(&in, &err), 1);
    CHECK_INT(in.row_line, 7);
    CHECK_INT(imd_in_double(&in, 1, &x, &missing, &err), IMD_OK);
    CHECK(!missing && x == 2085);
    CHECK_INT(imd_in_row(&in, &err), 1);
    CHECK_INT(in.row_line, 10);
    CHECK_INT(imd_in_double(&in, 1, &x, &missing, &err), IMD_OK);
    CHECK(missing);
    CHECK_STR(in.fields[2], "p:M\r\nsecond line");
    CHECK_INT(imd_in_row(&in, &err), 1);
    CHECK_STR(in.fields[2], "x"); /* the last line lacks its end */
    CHECK_INT(imd_in_row(&in, &err), 0);

    /* provenance copied verbatim, in order */
    char *buf = NULL;
    size_t len;
    FILE *fp = open_memstream(&buf, &len);
    imd_out out;
    imd_out_init(&out, fp, "memory", NULL);
    imd_out_provenance(&out, &in);
    imd_out_flush(&out, NULL);
    imd_out_free(&out);
    fclose(fp);
    CHECK_STR(buf, "# decode 0.1.0 | a | b\n#@ rate_hz  10 \n#@ channels p q\n#@ rate_hz 20\n");
    free(buf);
    imd_in_close(&in);
}

static void expect_error(const char *text, long line, const char *cause, int at_open)
{
    const char *path = write_file("imd_test_bad.csv", text);
    imd_in in;
    imd_err err = {0};
    imd_status s = imd_in_open(&in, path, &err);
    if (!at_open && s == IMD_OK) {
        int r;
        while ((r = imd_in_row(&in, &err)) > 0) {
            double x;
            int missing;
            for (size_t c = 0; c < in.ncols; c++)
                if (imd_in_double(&in, c, &x, &missing, &err) != IMD_OK) {
                    r = -1;
                    break;
                }
            if (r < 0)
                break;
        }
        s = r < 0 ? err.status : IMD_OK;
        imd_in_close(&in);
    }
    CHECK_INT(s, IMD_EINPUT);
    CHECK_INT(err.line, line);
    if (!strstr(err.msg, cause))
        fprintf(stderr, "  message was: %s\n", err.msg);
    CHECK(strstr(err.msg, cause) != NULL);
}

static void test_read_errors(void)
{
    expect_error("", 0, "no header row", 1);
    expect_error("# only comments\n#@ a b\n", 2, "no header row", 1);
    expect_error("a,b,a\n1,2,3\n", 1, "appears twice", 1);
    expect_error("a,,b\n", 1, "no name", 1);
    expect_error("a,b\n1,2\n1,2,3\n", 3, "3 cells", 0);
    expect_error("a,b\n1,2\n1\n", 3, "1 cells", 0);
    expect_error("a,b\n1,x2\n", 2, "'x2' is not a number", 0);
    expect_error("a,b\n1,nan\n", 2, "not a finite number", 0);
    expect_error("a,b\n1,inf\n", 2, "not a finite number", 0);
    expect_error("a,b\n1,1e999\n", 2, "not a finite number", 0);
    expect_error("a,b\n1,0x10\n", 2, "column 'b': '0x10' is hex, not a decimal number", 0);
    expect_error("a,b\n0x1p-3,1\n", 2, "column 'a': '0x1p-3' is hex, not a decimal number", 0);
    expect_error("a,b\n1,\" 2\"\n", 2, "' 2' is not a number", 0); /* strtod skipped the space */
    /* a cell quoted on one line (it was echoed raw: two lines) */
    expect_error("a,b\n1,\"3\n\"\n", 2, "column 'b': '3\\n' is not a number", 0);
    expect_error("a,b\n1,\"2\n", 2, "unterminated", 0);
    expect_error("a,b\n1,x\"y\n", 2, "malformed CSV", 0);
}

/* imd_out_codes writes what imd_out_int and imd_out_missing write, cell for
 * cell, for every code and a missing one, in rows that cross the buffer */
/* three passes: imd_out_codes takes its table after 16384 codes, so the third is all its */
static void fill_codes(imd_out *out)
{
    for (int k = 0; k < 3 * 1252; k++) {
        int v = -1 + 8 * (k % 1252);
        int row[8];
        for (int c = 0; c < 8; c++)
            row[c] = v + c == 10001 ? 123456 : v + c;
        imd_out_int(out, 1);
        imd_out_codes(out, row, 8);
        imd_out_end_row(out);
    }
}

static void fill_ints(imd_out *out)
{
    for (int k = 0; k < 3 * 1252; k++) {
        int v = -1 + 8 * (k % 1252);
        imd_out_int(out, 1);
        for (int c = 0; c < 8; c++) {
            int x = v + c == 10001 ? 123456 : v + c;
            if (x < 0)
                imd_out_missing(out);
            else
                imd_out_int(out, x);
        }
        imd_out_end_row(out);
    }
}

static void test_codes(void)
{
    size_t n1, n2;
    char *a = write_to_string(fill_codes, &n1), *b = write_to_string(fill_ints, &n2);
    CHECK(n1 == n2 && n1 > 50000 && memcmp(a, b, n1) == 0);
    CHECK(strncmp(a, "1,,0,1,2,3,4,5,6\n1,7,8,9,10,", 28) == 0);
    free(a);
    free(b);
}

/* A file of `n` bytes: `head`, then `fill` repeated. */
static const char *write_big(const char *name, const char *head, char fill, size_t n)
{
    const char *path = write_file(name, "");
    FILE *fp = fopen(path, "wb");
    fputs(head, fp);
    for (size_t i = strlen(head); i < n; i++)
        putc(fill, fp);
    fclose(fp);
    return path;
}

static imd_status open_status(const char *path, imd_err *err)
{
    imd_in in;
    imd_status s = imd_in_open(&in, path, err);
    if (!s) {
        int r;
        while ((r = imd_in_row(&in, err)) > 0)
            ;
        s = r < 0 ? err->status : IMD_OK;
        imd_in_close(&in);
    }
    return s;
}

/* Endless and enormous inputs are refused at once, within the stated limits
 * (docs/formats.md), not read on into memory. */
static void test_limits(void)
{
    imd_err err = {0};
    /* /dev/zero: the first NUL byte, line 1 (getline grew without end) */
    CHECK_INT(open_status("/dev/zero", &err), IMD_EINPUT);
    CHECK_INT(err.line, 1);
    CHECK(strstr(err.msg, "NUL byte") != NULL);
    /* a line one byte over the limit, and no newline */
    const char *path = write_big("imd_test_long.csv", "t_s,", 'a', IMD_STREAM_LINE_MAX + 1);
    CHECK_INT(open_status(path, &err), IMD_EINPUT);
    CHECK_INT(err.line, 1);
    CHECK(strstr(err.msg, "line longer than 4 MiB") != NULL);
    /* exactly at the limit (its newline included) it is a line */
    path = write_big("imd_test_long.csv", "t_s,", 'a', IMD_STREAM_LINE_MAX - 1);
    FILE *fp = fopen(path, "ab");
    fputs("\n1,2\n", fp);
    fclose(fp);
    CHECK_INT(open_status(path, &err), IMD_OK);
    /* a quoted cell spanning lines: the row has the same limit */
    path = write_big("imd_test_long.csv", "t_s,a\n1,\"", '\n', IMD_STREAM_LINE_MAX + 100);
    CHECK_INT(open_status(path, &err), IMD_EINPUT);
    CHECK_INT(err.line, 2);
    CHECK(strstr(err.msg, "row longer than 4 MiB") != NULL);
    /* the provenance */
    path = write_big("imd_test_long.csv", "", '#', 0);
    fp = fopen(path, "wb");
    for (size_t n = 0; n <= IMD_STREAM_PROVENANCE_MAX; n += 98) /* 98 bytes without the LF */
        fprintf(fp, "#@ key %091d\n", 0);
    fputs("t_s,a\n0,1\n", fp);
    fclose(fp);
    CHECK_INT(open_status(path, &err), IMD_EINPUT);
    CHECK(strstr(err.msg, "more than 16 MiB of '#' lines") != NULL);
    remove(path);
}

/* 100,000 columns open in n log n (the pairwise check of the names took
 * 27 s), and a name repeated among them is still found. */
static void test_wide(void)
{
    const char *path = write_file("imd_test_wide.csv", "");
    FILE *fp = fopen(path, "wb");
    fputs("t_s", fp);
    for (int i = 0; i < 100000; i++)
        fprintf(fp, ",c%d_m", i);
    fputs("\n0", fp);
    for (int i = 0; i < 100000; i++)
        fputs(",1", fp);
    fputs("\n", fp);
    fclose(fp);
    imd_in in;
    imd_err err = {0};
    CHECK_INT(imd_in_open(&in, path, &err), IMD_OK);
    CHECK_INT(in.ncols, 100001);
    CHECK_INT(imd_in_col(&in, "c99999_m"), 100000);
    CHECK_INT(imd_in_row(&in, &err), 1);
    imd_in_close(&in);
    fp = fopen(path, "wb");
    fputs("t_s", fp);
    for (int i = 0; i < 100000; i++)
        fprintf(fp, ",c%d_m", i == 99999 ? 17 : i);
    fputs("\n", fp);
    fclose(fp);
    CHECK_INT(imd_in_open(&in, path, &err), IMD_EINPUT);
    CHECK_STR(err.msg, "header row: column 'c17_m' appears twice");
    remove(path);
}

static char long_text[20001];

static void fill_long(imd_out *out)
{
    imd_out_meta(out, "title", "%s", long_text);
    imd_out_history(out, "tool", "1", long_text, "summary");
    const char *cols[] = {"t_s", long_text};
    imd_out_header(out, cols, 2);
}

static void fill_repeated(imd_out *out)
{
    imd_out_line(out, "# provenance");
    const char *cols[] = {"t_s", "p_rad_s", "q_rad_s", "p_rad_s"};
    imd_out_header(out, cols, 4);
    imd_out_int(out, 1);
    imd_out_end_row(out);
}

/* Metadata, history and names of any length are written whole (metadata
 * and history were cut at 4095 characters); a header that repeats a name is
 * refused, and nothing of that stream is written. */
static void test_write_strict(void)
{
    memset(long_text, 'x', sizeof long_text - 1);
    size_t len;
    char *s = write_to_string(fill_long, &len);
    /* "#@ title X\n", "# tool 1 | X | summary\n", "t_s,X\n" */
    CHECK_INT(len, 3 * (sizeof long_text - 1) + 10 + 22 + 5);
    CHECK(strncmp(s, "#@ title xxx", 12) == 0);
    free(s);

    char *buf = NULL;
    FILE *fp = open_memstream(&buf, &len);
    imd_out out;
    imd_err err = {0};
    imd_out_init(&out, fp, "memory", NULL);
    fill_repeated(&out);
    CHECK_INT(imd_out_flush(&out, &err), IMD_EINPUT);
    CHECK(strstr(err.msg, "column 'p_rad_s' twice") != NULL);
    imd_out_free(&out);
    fclose(fp);
    CHECK_INT(len, 0);
    free(buf);
}

/* libcsv's cells of one line, with the reader's options */
typedef struct cells {
    int n, rows;
    char text[16][64];
} cells;

static void lib_cell(void *s, size_t len, void *data)
{
    cells *c = data;
    if (c->n < 16 && len < 64) {
        memcpy(c->text[c->n], s, len);
        c->text[c->n][len] = '\0';
    }
    c->n++;
}

static void lib_row(int ch, void *data)
{
    (void)ch;
    ((cells *)data)->rows++;
}

/* The reader cuts plain lines itself (no quote, no CR but at the end) and gives libcsv the
 * rest: random lines of digits, signs, letters, spaces, tabs, commas, quotes and CRs, each
 * read as a stream's one row, must give libcsv's cells, or be refused where libcsv refuses. */
static void test_plain_rows(void)
{
    const char alphabet[] = "0123456789.-e x\t,,,  \t\"\r#";
    srand(15);
    int compared = 0, refused = 0, plain = 0;
    for (int k = 0; k < 20000; k++) {
        char line[48];
        int len = 1 + rand() % 40;
        for (int i = 0; i < len; i++)
            line[i] = alphabet[rand() % (int)(sizeof alphabet - 1)];
        while (rand() % 3 == 0 && len < 44)
            line[len++] = '\r'; /* CR LF line ends, and CR CR LF */
        line[len] = '\0';
        if (line[0] == '#' || strspn(line, " \t\r") == (size_t)len)
            continue; /* a comment, a blank line: no row */
        const char *cr = strchr(line, '\r');
        if (cr && cr[strspn(cr, "\r")])
            continue; /* a CR inside the line ends a row there for libcsv: two rows */
        struct csv_parser p;
        cells want = {0};
        csv_init(&p, CSV_APPEND_NULL | CSV_STRICT | CSV_STRICT_FINI);
        int ok = csv_parse(&p, line, (size_t)len, lib_cell, lib_row, &want) == (size_t)len &&
                 csv_parse(&p, "\n", 1, lib_cell, lib_row, &want) == 1 &&
                 csv_fini(&p, lib_cell, lib_row, &want) == 0;
        csv_free(&p);
        if (ok && want.n > 16)
            continue;
        char path[] = "./plain-row.csv", text[160];
        int n = ok ? want.n : 1;
        size_t at = 0;
        for (int i = 0; i < n; i++)
            at += (size_t)snprintf(text + at, sizeof text - at, "%sc%d", i ? "," : "", i);
        snprintf(text + at, sizeof text - at, "\n%s\n", line);
        FILE *fp = fopen(path, "w");
        fputs(text, fp);
        fclose(fp);
        imd_in in;
        imd_err err = {0};
        int got = -2;
        if (imd_in_open(&in, path, &err) == IMD_OK) {
            got = imd_in_row(&in, &err);
            if (ok && got == 1) {
                int same = in.nfields == (size_t)want.n;
                for (int i = 0; same && i < want.n; i++)
                    same = strcmp(in.fields[i], want.text[i]) == 0;
                if (!same)
                    printf("plain row differs from libcsv's: '%s'\n", line);
                CHECK(same);
                compared++;
                plain += !strpbrk(line, "\"\r");
            }
            imd_in_close(&in);
        }
        if (ok)
            CHECK_INT(got, 1);
        else {
            CHECK(got < 0); /* refused, as libcsv refuses it */
            refused++;
        }
        remove(path);
    }
    printf("plain rows: %d lines read as libcsv reads them (%d of them plain), %d refused as "
           "libcsv refuses them\n", compared, plain, refused);
    CHECK(compared > 5000 && plain > 1000 && refused > 1000);
}

/* a t_s column of `n` rows, 0.1 s apart, the rows `skip` (a bit mask) left out and row
 * `bent` moved by `by` s, into a table; imd_table_times's status, line and message */
static imd_status times_of(int n, unsigned long skip, int bent, double by, imd_err *err,
                           double *rate)
{
    char text[4096] = "t_s,x_V\n";
    size_t at = strlen(text);
    for (int i = 0; i < n; i++)
        if (!(skip >> i & 1))
            at += (size_t)snprintf(text + at, sizeof text - at, "%.17g,%d\n",
                                   i / 10.0 + (i == bent ? by : 0), i);
    const char *path = write_file("imd_test_times.csv", text);
    imd_table t;
    imd_status s = imd_table_read(&t, path, err);
    if (s)
        return s;
    double times[64];
    s = imd_table_times(&t, times, rate, err);
    imd_table_free(&t);
    return s;
}

static void expect_step(int n, unsigned long skip, int bent, double by, long line,
                        const char *cause)
{
    imd_err err = {0};
    double rate;
    CHECK_INT(times_of(n, skip, bent, by, &err, &rate), IMD_EINPUT);
    CHECK_INT(err.line, line);
    if (!strstr(err.msg, cause))
        fprintf(stderr, "  message was: %s\n", err.msg);
    CHECK(strstr(err.msg, cause) != NULL);
}

/* the row where the uniform step breaks, not the first to drift past the tolerance
 * (0.7 missing of 0..2 s was blamed on line 3, t_s 0.1) */
static void test_time_steps(void)
{
    expect_step(21, 1ul << 7, -1, 0, 9,
                "t_s 0.8 is off the uniform step of 0.1 s: a row is missing between t_s 0.6 "
                "and 0.8");
    expect_step(21, 7ul << 15, -1, 0, 17,
                "t_s 1.8 is off the uniform step of 0.1 s: 3 rows are missing between t_s "
                "1.4 and 1.8");
    expect_step(21, 1ul << 1, -1, 0, 3, "t_s 0.2 is off the uniform step of 0.1 s: a row is "
                                        "missing between t_s 0 and 0.2");
    expect_step(21, 0, 2, 0.01, 4,
                "t_s 0.21000000000000002 is off the uniform step of 0.1 s: a step of 0.11 s "
                "after t_s 0.1");
    expect_step(21, 0, 20, 0.03, 22, "t_s 2.03 is off the uniform step of 0.1 s: a step of "
                                     "0.13 s after t_s 1.9");
    /* a clean column: the rate and the tolerance as they were (1e-6 of a step) */
    imd_err err = {0};
    double rate = 0;
    CHECK_INT(times_of(21, 0, 5, 0.9e-7, &err, &rate), IMD_OK);
    CHECK(imd_test_same_bits(rate, 1 / (2.0 / 20)));
    CHECK_INT(times_of(21, 0, 5, 1.1e-7, &err, &rate), IMD_EINPUT);
    CHECK_INT(err.line, 7); /* no step broken: the row off the line, and by how much */
    CHECK_STR(err.msg, "t_s 0.50000011 is off the uniform step of 0.1 s by 1.1e-07 s (more "
                       "than a millionth of a step)");
}

/* a numeric column's cells are read once, by imd_table_read: the numbers it kept are the
 * cells' (imd_table_numbers and fftspec's pass-through take them), a blank one NAN, and
 * their text is not kept (imd_table_cell: NULL); a text column's cells are kept as read
 * (a second one, between the numeric columns, to place each in its own kind's row), read
 * as numbers from their text and refused as imd_cell_double refuses them */
static void test_table_numbers(void)
{
    const char *path = write_file("imd_test_table.csv", "t_s,note,x_V,flags\n"
                                                         "0,a b,0.40000000000000002,p:M\n"
                                                         "0.1,,,\n"
                                                         "2.0e-1,\"c,d\",-1.5E3,x:F\n");
    const char *number[3][2] = {{"0", "0.40000000000000002"}, {"0.1", ""}, {"2.0e-1", "-1.5E3"}};
    const char *text[3][2] = {{"a b", "p:M"}, {"", ""}, {"c,d", "x:F"}};
    imd_table t;
    imd_err err = {0};
    CHECK_INT(imd_table_read(&t, path, &err), IMD_OK);
    CHECK_INT(t.nrows, 3);
    CHECK(t.nnum == 2 && t.ntext == 2);
    for (size_t r = 0; r < 3; r++) {
        for (size_t k = 0; k < 2; k++) {
            size_t c = 2 * k; /* t_s, x_V */
            double x = imd_table_number(&t, r, c);
            CHECK(number[r][k][0] ? imd_test_same_bits(x, strtod(number[r][k], NULL)) : isnan(x));
            CHECK(imd_table_cell(&t, r, c) == NULL);
            CHECK(isnan(imd_table_number(&t, r, c + 1))); /* note, flags: text */
            CHECK_STR(imd_table_cell(&t, r, c + 1), text[r][k]);
        }
    }
    double x[3];
    size_t missing;
    CHECK_INT(imd_table_numbers(&t, 2, x, &missing, &err), IMD_OK);
    CHECK_INT(missing, 1);
    CHECK(x[0] == 0.4 && isnan(x[1]) && x[2] == -1500);
    CHECK_INT(imd_table_numbers(&t, 0, x, &missing, &err), IMD_OK);
    CHECK(missing == 0 && x[0] == 0 && x[1] == 0.1 && x[2] == 0.2);
    CHECK_INT(imd_table_numbers(&t, 3, x, &missing, &err), IMD_EINPUT);
    CHECK_INT(err.line, 2);
    CHECK_STR(err.msg, "column 'flags': 'p:M' is not a number");
    imd_table_free(&t);
}

int main(void)
{
    test_time_steps();
    test_table_numbers();
    test_write();
    test_codes();
    test_format_double();
    test_time_round_trip();
    test_read();
    test_read_errors();
    test_limits();
    test_wide();
    test_write_strict();
    test_plain_rows();
    return TEST_REPORT();
}
