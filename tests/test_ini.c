/* imd_ini: what inih would take silently is refused, naming the file and the line. */
#include <stdlib.h>

#include "imd_ini.h"
#include "imd_test.h"

typedef struct got {
    int calls;
    long *line, lineno; /* the reader keeps lineno at the line; line points at it */
    char last[64];
    long last_line;
    int fail_at; /* the handler fails on this call (1-based); 0: never */
} got;

static int handler(void *user, const char *section, const char *name, const char *value)
{
    got *g = user;
    g->calls++;
    snprintf(g->last, sizeof g->last, "%s/%s=%s", section, name, value);
    g->last_line = *g->line;
    return g->fail_at != g->calls;
}

/* Parse `text` (size bytes: it may hold NULs); the status, *g and err filled. */
static imd_status parse(const char *text, size_t size, got *g, imd_err *err)
{
    const char *path = "./imd_test_ini.ini"; /* the test's folder, as imd_test_file's */
    FILE *fp = fopen(path, "wb");
    if (fp) {
        fwrite(text, 1, size, fp);
        fclose(fp);
    }
    g->lineno = -1;
    g->line = &g->lineno;
    memset(err, 0, sizeof *err);
    return imd_ini_parse(path, "test file", handler, g, &g->lineno, err);
}

#define PARSE(text, g, err) parse(text, sizeof text - 1, g, err)

static void expect_refused(const char *text, size_t size, imd_status want, long line,
                           const char *cause)
{
    got g = {0};
    imd_err err;
    CHECK_INT(parse(text, size, &g, &err), want);
    CHECK_INT(err.status, want);
    CHECK_INT(err.line, line);
    if (!strstr(err.msg, cause))
        fprintf(stderr, "  message was: '%s', want '%s'\n", err.msg, cause);
    CHECK(strstr(err.msg, cause) != NULL);
    CHECK(strstr(err.file, "imd_test_ini.ini") != NULL);
}

#define REFUSED(text, line, cause) expect_refused(text, sizeof text - 1, IMD_EINPUT, line, cause)

static void test_good(void)
{
    got g = {0};
    imd_err err;
    /* comments, an inline comment, spaces before a key, CR LF, a last line without its end */
    CHECK_INT(PARSE("; c\n# c\n[a]\nx = 1 ; one\n  y = 2\r\n[b]\nx = 3", &g, &err), IMD_OK);
    CHECK_INT(g.calls, 3);
    CHECK_STR(g.last, "b/x=3");
    CHECK_INT(g.last_line, 7);
    /* a section given twice, its keys once each; a comment far longer than inih's line */
    char text[1200];
    memset(text, 0, sizeof text);
    strcpy(text, "[a]\nx = 1\n; ");
    memset(text + strlen(text), 'c', 1000);
    strcat(text, "\ny = 2 ; ");
    memset(text + strlen(text), 'd', 150);
    strcat(text, "\n[a]\nz = 3\n");
    g = (got){0};
    CHECK_INT(parse(text, strlen(text), &g, &err), IMD_OK);
    CHECK_INT(g.calls, 3);
    CHECK_STR(g.last, "a/z=3");
    CHECK_INT(g.last_line, 6);
    /* an indented line is a key of its own, never the continuation of the one before */
    g = (got){0};
    CHECK_INT(PARSE("[a]\nx = 1\n    y = 2\n", &g, &err), IMD_OK);
    CHECK_STR(g.last, "a/y=2");
    /* a ':' after the '=' is the value's */
    g = (got){0};
    CHECK_INT(PARSE("[a]\nx = c:/d ; a: b\n", &g, &err), IMD_OK);
    CHECK_STR(g.last, "a/x=c:/d");
    g = (got){0};
    CHECK_INT(PARSE("[a]\nx = 1\n    more\n", &g, &err), IMD_EINPUT);
    CHECK_INT(err.line, 3);
    CHECK(strstr(err.msg, "not a [section] or key = value line") != NULL);
}

static void test_refused(void)
{
    /* a NUL byte cut the value short: a rate of "1\0" "0" read as 1 */
    REFUSED("[scan]\nrate_hz = 1\0" "0\n", 2, "a NUL byte");
    REFUSED("\0", 1, "a NUL byte");
    REFUSED("[a]\nx = 1\nx = 2\n", 3, "[a] x: given twice");
    REFUSED("[a]\nx = 1\n[b]\n[a]\nx = 2\n", 5, "[a] x: given twice");
    REFUSED("[a]\nx = 1\nnot ini\n", 3, "not a [section] or key = value line");
    /* inih's ':' delimiter (Debian's is built with it): "x : 1" was the key x */
    REFUSED("[a]\nx = 1\ny : 2\n", 3, "not a [section] or key = value line: a ':' before any '='");
    REFUSED("[a]\nroot:x:0:0::/root:/bin/sh\n", 2, "a ':' before any '='");
    REFUSED("[a]\nk:v = 1\n", 2, "a ':' before any '='");
    /* the first fault is named: a bad line before a refused key, or before a NUL */
    got g1 = {.fail_at = 2};
    imd_err e1;
    CHECK_INT(PARSE("[a]\nx = 1\nnot ini\ny = 2\n", &g1, &e1), IMD_EINPUT);
    CHECK_INT(e1.line, 3);
    CHECK(strstr(e1.msg, "not a [section] or key = value line") != NULL);
    REFUSED("[a]\nnot ini\nx = 1\0\n", 2, "not a [section] or key = value line");
    REFUSED("[a]\nx = 1\ny = 2\0\nnot ini\n", 3, "a NUL byte");
    char text[5000];
    strcpy(text, "[a]\n;");
    memset(text + 5, 'c', 4200);
    text[4205] = '\n';
    expect_refused(text, 4206, IMD_EINPUT, 2, "a line longer than 4096 characters");
    strcpy(text, "[a]\nx = ");
    memset(text + 8, 'v', 300);
    expect_refused(text, 308, IMD_EINPUT, 2, "a key = value line longer than 198 characters");
    strcpy(text, "[");
    memset(text + 1, 's', 50);
    strcpy(text + 51, "]\nx = 1\n");
    expect_refused(text, strlen(text), IMD_EINPUT, 1, "a section name longer than 49 characters");
    text[50] = ']'; /* 49 characters: taken */
    got g = {0};
    imd_err err;
    CHECK_INT(parse(text, strlen(text), &g, &err), IMD_OK);
    CHECK_INT(g.calls, 1);
}

static void test_handler_fails(void)
{
    got g = {.fail_at = 2};
    imd_err err;
    CHECK_INT(PARSE("[a]\nx = 1\ny = 2\nz = 3\n", &g, &err), IMD_EINPUT);
    CHECK_INT(g.calls, 2); /* reading stops at the first failure */
}

static void test_io(void)
{
    got g = {0};
    imd_err err = {0};
    long line;
    g.line = &g.lineno;
    /* a directory opens, and reading it fails: an I/O error, not a missing key */
    CHECK_INT(imd_ini_parse(IMD_SOURCE_DIR "/tests", "test file", handler, &g, &line, &err),
              IMD_EIO);
    CHECK(strstr(err.msg, "cannot read test file: Is a directory") != NULL);
    CHECK_INT(g.calls, 0);
    CHECK_INT(imd_ini_parse("/nonexistent/x.ini", "test file", handler, &g, &line, &err), IMD_EIO);
    CHECK(strstr(err.msg, "cannot open test file: No such file") != NULL);
    /* err may be NULL */
    CHECK_INT(imd_ini_parse("/nonexistent/x.ini", "test file", handler, &g, &line, NULL), IMD_EIO);
}

/* ---- key tables ---- */

enum { T_NAME, T_RATE, T_POS, T_COLUMN, T_N };
static const imd_ini_key table[T_N] = {
    [T_NAME] = {"a", "name", 0, 0, 0, 0},
    [T_RATE] = {"a", "rate_hz", IMD_INI_REQUIRED | IMD_INI_ABOVE_LO, 1, 0, 100},
    [T_POS] = {"a", "pos_m", 0, 3, -10, 10},
    [T_COLUMN] = {"channel *", "column", 0, 0, 0, 0},
};

typedef struct values {
    double rate, pos[3];
    char name[32], column[32];
    int calls, rate_given_first;
} values;

static imd_status value_fn(imd_ini *ini, int key, const char *value, const double *v, void *user)
{
    values *x = user;
    x->calls++;
    if (key == T_NAME) {
        if (strcmp(value, "bad") == 0)
            return imd_ini_bad(ini, "not a good name");
        snprintf(x->name, sizeof x->name, "%s", value);
        x->rate_given_first = imd_ini_given(ini, T_RATE);
    } else if (key == T_RATE) {
        x->rate = v[0];
    } else if (key == T_POS) {
        memcpy(x->pos, v, sizeof x->pos);
    } else {
        snprintf(x->column, sizeof x->column, "%s/%s", ini->section, value);
    }
    return IMD_OK;
}

static imd_status read_table(const char *text, values *x, imd_err *err)
{
    memset(x, 0, sizeof *x);
    memset(err, 0, sizeof *err);
    return imd_ini_read(imd_test_file("imd_test_ini.ini", text), "test file", table, T_N, value_fn,
                        x, err);
}

static void table_refuses(const char *text, long line, const char *cause)
{
    values x;
    imd_err err;
    CHECK_INT(read_table(text, &x, &err), IMD_EINPUT);
    CHECK_INT(err.line, line);
    if (!strstr(err.msg, cause))
        fprintf(stderr, "  message was: '%s', want '%s'\n", err.msg, cause);
    CHECK(strstr(err.msg, cause) != NULL);
}

static void test_table(void)
{
    values x;
    imd_err err;
    CHECK_INT(read_table("[a]\nrate_hz = 10\nname = n\npos_m = 1 -2 3.5\n[channel p]\ncolumn = p_V\n",
                         &x, &err), IMD_OK);
    CHECK_NEAR(x.rate, 10, 0);
    CHECK_NEAR(x.pos[0] + x.pos[1] + x.pos[2], 2.5, 0);
    CHECK_STR(x.name, "n");
    CHECK_STR(x.column, "channel p/p_V");
    CHECK_INT(x.rate_given_first, 1);
    CHECK_INT(x.calls, 4);
    table_refuses("[a]\nname = n\n", 0, "missing key [a] rate_hz");
    table_refuses("[a]\nrate_hz = 10\nspeed = 3\n", 3, "[a] speed: unknown key");
    table_refuses("[b]\nrate_hz = 10\n", 2, "[b] rate_hz: unknown key");
    table_refuses("[a]\nrate_hz = 0\n", 2, "[a] rate_hz: '0' is out of range (0, 100]");
    table_refuses("[a]\nrate_hz = 100.5\n", 2, "'100.5' is out of range (0, 100]");
    table_refuses("[a]\nrate_hz = 1e999\n", 2, "'1e999' is not a number");
    table_refuses("[a]\nrate_hz = nan\n", 2, "'nan' is not a number");
    table_refuses("[a]\nrate_hz = 10 Hz\n", 2, "'10 Hz' is not a number");
    /* a plain decimal, as a stream's cells: strtod's hex, hex floats and words refused */
    table_refuses("[a]\nrate_hz = 0x10\n", 2, "'0x10' is not a number");
    table_refuses("[a]\nrate_hz = 0x1p3\n", 2, "'0x1p3' is not a number");
    table_refuses("[a]\nrate_hz = infinity\n", 2, "'infinity' is not a number");
    table_refuses("[a]\nrate_hz = 10\npos_m = 1 0x2 3\n", 3, "'1 0x2 3' is not 3 numbers");
    table_refuses("[a]\nrate_hz = 1e1x\n", 2, "'1e1x' is not a number");
    CHECK_INT(read_table("[a]\nrate_hz = +1e1\npos_m = -.5  2.  3e-1\n", &x, &err), IMD_OK);
    CHECK_NEAR(x.rate, 10, 0);
    CHECK_NEAR(x.pos[0] + x.pos[1] + x.pos[2], 1.8, 1e-15);
    /* as a stream's cells (imd_num_read): below the least subnormal 0, a subnormal itself,
     * words between tabs as between spaces */
    CHECK_INT(read_table("[a]\nrate_hz = 10\npos_m = 1e-400\t-4.9e-324 \t 2\n", &x, &err),
              IMD_OK);
    CHECK(x.pos[0] == 0 && x.pos[1] < 0 && x.pos[1] > -1e-323 && x.pos[2] == 2);
    table_refuses("[a]\nrate_hz = 1e-400\n", 2, "'1e-400' is out of range (0, 100]");
    table_refuses("[a]\nrate_hz = 10\npos_m = 1 2 3x\n", 3, "'1 2 3x' is not 3 numbers");
    table_refuses("[a]\nrate_hz = 10\npos_m = 1 2 +\n", 3, "'1 2 +' is not 3 numbers");
    table_refuses("[a]\nrate_hz = 10\npos_m = 1 2\n", 3, "'1 2' is not 3 numbers");
    table_refuses("[a]\nrate_hz = 10\npos_m = 1 2 3 4\n", 3, "'1 2 3 4' is not 3 numbers");
    table_refuses("[a]\nrate_hz = 10\npos_m = 1 2 11\n", 3, "'1 2 11' is out of range [-10, 10]");
    table_refuses("[a]\nrate_hz = 10\nname = bad\n", 3, "[a] name: not a good name");
    table_refuses("[channel]\ncolumn = x\n", 2, "[channel] column: unknown key");
    table_refuses("[channel p]\ncolumn = x\n[channel q]\ncolumn = y\n[channel p]\ncolumn = z\n",
                  6, "[channel p] column: given twice");
}

int main(void)
{
    test_table();
    test_good();
    test_refused();
    test_handler_fails();
    test_io();
    return TEST_REPORT();
}
