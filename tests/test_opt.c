/* The option table: parsing, values, and the help and man page made from it. */
#include <stdarg.h>
#include <stdlib.h>

#include "imd_opt.h"
#include "imd_test.h"

static const imd_opt opts[] = {
    {"layout", 'l', "FILE", "calib/f8-layout.ini", "recorder layout"},
    {"rate", 'r', "HZ", NULL, "frame rate"},
    {"quiet", 'q', NULL, NULL, "no summary"},
    {"eol", 0, "END", "lf", "line end"},
};
static const imd_tool_doc doc = {
    .name = "tool", .version = "9.9", .purpose = "tool - does things",
    .synopsis = "[OPTION]... [FILE]", .description = "First paragraph.\n\nSecond one.",
    .exit_status = "0 fine\n2 usage", .examples = "$ tool x", .see_also = "other(1)",
    .opts = opts, .nopts = 4,
};

/* Parse into `a`, freeing what its last parse left. */
static imd_status parse(imd_args *a, imd_err *err, int argc, ...)
{
    imd_args_free(a);
    char *argv[16] = {"tool"};
    va_list ap;
    va_start(ap, argc);
    for (int i = 1; i < argc; i++)
        argv[i] = va_arg(ap, char *);
    va_end(ap);
    return imd_args_parse(&doc, argc, argv, a, err);
}

static void test_parse(void)
{
    imd_args a = {0};
    imd_err err = {0};
    CHECK_INT(parse(&a, &err, 8, "--layout=x.ini", "-r", "20", "-q", "in.lst", "--", "-odd"),
              IMD_OK);
    CHECK_STR(imd_arg_str(&doc, &a, "layout"), "x.ini");
    CHECK_STR(imd_arg_str(&doc, &a, "rate"), "20");
    CHECK(imd_arg_given(&doc, &a, "quiet"));
    CHECK_INT(a.noperands, 2);
    CHECK_STR(a.operand[0], "in.lst");
    CHECK_STR(a.operand[1], "-odd");
    CHECK_STR(a.history, "--layout=x.ini --rate=20 --quiet in.lst -- -odd");
    CHECK_STR(imd_arg_str(&doc, &a, "eol"), "lf"); /* the default */

    CHECK_INT(parse(&a, &err, 4, "-qr20", "-", "-lfile"), IMD_OK);
    CHECK_STR(imd_arg_str(&doc, &a, "rate"), "20");
    CHECK_STR(imd_arg_str(&doc, &a, "layout"), "file");
    CHECK_STR(a.operand[0], "-");
    CHECK_INT(parse(&a, &err, 2, "--help"), IMD_OK);
    CHECK(a.help);
    CHECK_INT(parse(&a, &err, 2, "-h"), IMD_OK);
    CHECK(a.help);
    CHECK_INT(parse(&a, &err, 3, "--version", "--man"), IMD_OK);
    CHECK(a.version && a.man);

    CHECK_INT(parse(&a, &err, 2, "--nope"), IMD_EUSAGE);
    CHECK_STR(err.msg, "unknown option '--nope'");
    CHECK_INT(parse(&a, &err, 2, "-x"), IMD_EUSAGE);
    CHECK_STR(err.msg, "unknown option '-x'");
    CHECK_INT(parse(&a, &err, 2, "--rate"), IMD_EUSAGE);
    CHECK_STR(err.msg, "option '--rate' needs a value HZ");
    CHECK_INT(parse(&a, &err, 2, "--quiet=1"), IMD_EUSAGE);
    CHECK_INT(parse(&a, &err, 2, "--lay"), IMD_EUSAGE); /* no abbreviations */
    /* an empty value, however given, is no value ("" named no file: "cannot open") */
    CHECK_INT(parse(&a, &err, 2, "--layout="), IMD_EUSAGE);
    CHECK_STR(err.msg, "option '--layout': the value FILE is empty");
    CHECK_INT(parse(&a, &err, 3, "--rate", ""), IMD_EUSAGE);
    CHECK_STR(err.msg, "option '--rate': the value HZ is empty");
    CHECK_INT(parse(&a, &err, 3, "-l", ""), IMD_EUSAGE);
    CHECK_STR(err.msg, "option '--layout': the value FILE is empty");
    CHECK_INT(parse(&a, &err, 3, "-ql", ""), IMD_EUSAGE);
    CHECK_INT(parse(&a, &err, 2, "--help=x"), IMD_EUSAGE);
    CHECK_STR(err.msg, "option '--help' takes no value");
    CHECK_INT(parse(&a, &err, 2, "--man="), IMD_EUSAGE);
    CHECK_STR(err.msg, "option '--man' takes no value");
    /* a value given twice, however given, is refused (the second replaced the first);
     * a flag twice is the same flag */
    CHECK_INT(parse(&a, &err, 5, "--rate", "10", "-r", "20"), IMD_EUSAGE);
    CHECK_STR(err.msg, "option '--rate' given twice ('10', then '20')");
    CHECK_INT(parse(&a, &err, 3, "--layout=a.ini", "-lb.ini"), IMD_EUSAGE);
    CHECK_STR(err.msg, "option '--layout' given twice ('a.ini', then 'b.ini')");
    CHECK_INT(parse(&a, &err, 4, "-q", "--quiet", "-qq"), IMD_OK);
    CHECK(imd_arg_given(&doc, &a, "quiet"));
    imd_args_free(&a);
}

/* The history line is whole, however long the command: it must re-run it
 * (it was cut at 1023 characters). */
static void test_long_history(void)
{
    imd_args a = {0};
    imd_err err = {0};
    size_t n = 100000;
    char *operand = malloc(n + 1), *layout = malloc(n + 10);
    memset(operand, 'x', n);
    operand[n] = '\0';
    snprintf(layout, n + 10, "--layout=%s", operand);
    char *want = malloc(2 * n + 32);
    snprintf(want, 2 * n + 32, "%s --quiet %s", layout, operand);
    CHECK_INT(parse(&a, &err, 4, layout, "-q", operand), IMD_OK);
    CHECK_INT(strlen(a.history), strlen(want));
    CHECK(strcmp(a.history, want) == 0);
    free(want);
    CHECK_INT(parse(&a, &err, 1), IMD_OK);
    CHECK_STR(a.history, ""); /* nothing given */
    imd_args_free(&a);
    CHECK(a.history == NULL);
    free(operand);
    free(layout);
}

/* --rate TEXT read by imd_arg_double and imd_arg_long over [0, 100] */
static imd_status rate_double(imd_args *a, imd_err *err, const char *text, double *x)
{
    parse(a, err, 3, "--rate", text);
    return imd_arg_double(&doc, a, "rate", 0, 100, x, err);
}

static imd_status rate_long(imd_args *a, imd_err *err, const char *text, long *n)
{
    parse(a, err, 3, "--rate", text);
    return imd_arg_long(&doc, a, "rate", 0, 100, n, err);
}

static void test_values(void)
{
    imd_args a = {0};
    imd_err err = {0};
    double x = -1;
    long n = -1;
    int k = -1;
    parse(&a, &err, 3, "--rate", "12.5");
    CHECK_INT(imd_arg_double(&doc, &a, "rate", 0, 100, &x, &err), IMD_OK);
    CHECK_NEAR(x, 12.5, 0);
    CHECK_INT(imd_arg_double(&doc, &a, "rate", 0, 10, &x, &err), IMD_EUSAGE);
    parse(&a, &err, 3, "--rate", "12x");
    CHECK_INT(imd_arg_double(&doc, &a, "rate", 0, 100, &x, &err), IMD_EUSAGE);
    CHECK(strstr(err.msg, "'12x' is not a number") != NULL);
    /* plain decimals, as a stream's cells: not strtod's hex or leading spaces, not strtol's
     * hex or octal */
    CHECK_INT(rate_double(&a, &err, "0x1p3", &x), IMD_EUSAGE);
    CHECK_INT(rate_double(&a, &err, " 8", &x), IMD_EUSAGE);
    CHECK_INT(rate_double(&a, &err, "1e-400", &x), IMD_OK);
    CHECK_NEAR(x, 0, 0);
    CHECK_INT(rate_long(&a, &err, "0x10", &n), IMD_EUSAGE);
    CHECK(strstr(err.msg, "'0x10' is not a whole number in [0, 100]") != NULL);
    CHECK_INT(rate_long(&a, &err, "010", &n), IMD_OK);
    CHECK_INT(n, 10);
    CHECK_INT(rate_long(&a, &err, "+7", &n), IMD_OK);
    CHECK_INT(n, 7);
    CHECK_INT(rate_long(&a, &err, " 7", &n), IMD_EUSAGE);
    CHECK_INT(rate_long(&a, &err, "-", &n), IMD_EUSAGE);
    CHECK_INT(rate_long(&a, &err, "1.5", &n), IMD_EUSAGE);
    parse(&a, &err, 3, "--eol", "crlf");
    CHECK_INT(imd_arg_choice(&doc, &a, "eol", "lf crlf cr", &k, &err), IMD_OK);
    CHECK_INT(k, 1);
    parse(&a, &err, 3, "--eol", "cr");
    CHECK_INT(imd_arg_choice(&doc, &a, "eol", "lf crlf cr", &k, &err), IMD_OK);
    CHECK_INT(k, 2);
    parse(&a, &err, 3, "--eol", "c");
    CHECK_INT(imd_arg_choice(&doc, &a, "eol", "lf crlf cr", &k, &err), IMD_EUSAGE);
    /* absent with no default: the output is left alone */
    parse(&a, &err, 1);
    x = 7;
    CHECK_INT(imd_arg_double(&doc, &a, "rate", 0, 100, &x, &err), IMD_OK);
    CHECK_NEAR(x, 7, 0);
    imd_args_free(&a);
}

static char *render(void (*write)(FILE *, const imd_tool_doc *))
{
    char *buf = NULL;
    size_t len;
    FILE *fp = open_memstream(&buf, &len);
    write(fp, &doc);
    fclose(fp);
    return buf;
}

static void test_help_and_man(void)
{
    char *help = render(imd_help_write);
    CHECK(strstr(help, "Usage: tool [OPTION]... [FILE]\n") != NULL);
    CHECK(strstr(help, "First paragraph.") != NULL);
    CHECK(strstr(help, "Second one.") == NULL); /* --help shows the first paragraph */
    CHECK(strstr(help, "-l, --layout FILE") != NULL);
    CHECK(strstr(help, "[default: calib/f8-layout.ini]") != NULL);
    CHECK(strstr(help, "  2 usage\n") != NULL);
    free(help);
    char *man = render(imd_man_write);
    CHECK(strncmp(man, ".TH tool 1", 10) == 0);
    CHECK(strstr(man, "Second one.") != NULL);
    CHECK(strstr(man, "\\fB\\-l\\fR, \\fB\\-\\-layout\\fR \\fIFILE\\fR") != NULL);
    CHECK(strstr(man, ".SH EXIT STATUS\n.TP\n.B 0\nfine\n") != NULL);
    CHECK(strstr(man, "other(1)") != NULL);
    /* every option of the table is in both */
    help = render(imd_help_write);
    for (int i = 0; i < doc.nopts; i++) {
        char want[64];
        snprintf(want, sizeof want, "--%s", opts[i].name);
        CHECK(strstr(help, want) != NULL);
        snprintf(want, sizeof want, "\\-\\-%s", opts[i].name);
        CHECK(strstr(man, want) != NULL);
    }
    free(help);
    free(man);
}

int main(void)
{
    test_parse();
    test_values();
    test_long_history();
    test_help_and_man();
    return TEST_REPORT();
}
