#include "imd_opt.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "imd_buf.h"
#include "imd_num.h"

int imd_opt_index(const imd_tool_doc *doc, const char *name)
{
    for (int i = 0; i < doc->nopts; i++)
        if (strcmp(doc->opts[i].name, name) == 0)
            return i;
    return -1;
}

static int find_long(const imd_tool_doc *doc, const char *name, size_t len)
{
    for (int i = 0; i < doc->nopts; i++)
        if (strlen(doc->opts[i].name) == len && strncmp(doc->opts[i].name, name, len) == 0)
            return i;
    return -1;
}

static int find_letter(const imd_tool_doc *doc, char letter)
{
    for (int i = 0; i < doc->nopts; i++)
        if (doc->opts[i].letter == letter)
            return i;
    return -1;
}

/* The history as parsed so far: its failure (out of memory) is checked once, at the end. */
static void history_append(imd_buf *history, const char *a)
{
    imd_buf_sep(history, " ");
    imd_buf_puts(history, a);
}

static void take(const imd_tool_doc *doc, imd_args *args, imd_buf *history, int i,
                 const char *value)
{
    args->value[i] = value ? value : "";
    args->count[i]++;
    imd_buf_sep(history, " ");
    imd_buf_printf(history, "--%s%s%s", doc->opts[i].name, value ? "=" : "", value ? value : "");
}

/* An option's value is never empty: "" names no file, no number, no list (and would be
 * taken for one: "cannot open layout", "--columns names none"). */
static imd_status take_value(const imd_tool_doc *doc, imd_args *args, imd_buf *history, int i,
                             const char *value, imd_err *err)
{
    if (!value[0])
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s': the value %s is empty",
                           doc->opts[i].name, doc->opts[i].arg);
    /* one value an option: a second would silently replace the first (a flag given
     * twice is the same flag) */
    if (args->count[i])
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s' given twice ('%s', then '%s')",
                           doc->opts[i].name, IMD_QUOTE(args->value[i]), IMD_QUOTE(value));
    take(doc, args, history, i, value);
    return IMD_OK;
}

void imd_args_free(imd_args *args)
{
    free(args->history);
    args->history = NULL;
}

static imd_status parse(const imd_tool_doc *doc, int argc, char **argv, imd_args *args,
                        imd_buf *history, imd_err *err);

imd_status imd_args_parse(const imd_tool_doc *doc, int argc, char **argv, imd_args *args,
                          imd_err *err)
{
    memset(args, 0, sizeof *args);
    imd_buf history = {0};
    imd_status s = parse(doc, argc, argv, args, &history, err);
    if (!s)
        s = imd_buf_check(&history, "the history line", err);
    if (!s && !(args->history = imd_buf_take(&history)))
        s = imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    imd_buf_free(&history);
    return s;
}

static imd_status parse(const imd_tool_doc *doc, int argc, char **argv, imd_args *args,
                        imd_buf *history, imd_err *err)
{
    if (doc->nopts > IMD_OPT_MAX)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option table too large");
    int only_operands = 0;
    for (int k = 1; k < argc; k++) {
        const char *a = argv[k];
        if (only_operands || a[0] != '-' || a[1] == '\0') {
            if (args->noperands == IMD_OPERAND_MAX)
                return imd_err_set(err, IMD_EUSAGE, NULL, 0, "too many operands");
            args->operand[args->noperands++] = a;
            history_append(history, a);
            continue;
        }
        if (strcmp(a, "--") == 0) {
            only_operands = 1;
            history_append(history, "--"); /* the history must re-run as given */
            continue;
        }
        if (a[1] == '-') {
            const char *name = a + 2;
            const char *eq = strchr(name, '=');
            size_t len = eq ? (size_t)(eq - name) : strlen(name);
            if (!eq && strcmp(name, "help") == 0) { args->help = 1; continue; }
            if (!eq && strcmp(name, "version") == 0) { args->version = 1; continue; }
            if (!eq && strcmp(name, "man") == 0) { args->man = 1; continue; }
            if (eq && imd_word_index("help version man", name, len) >= 0)
                return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%.*s' takes no value",
                                   (int)len, name);
            int i = find_long(doc, name, len);
            if (i < 0)
                return imd_err_set(err, IMD_EUSAGE, NULL, 0, "unknown option '--%.*s'", (int)len,
                                   name);
            if (!doc->opts[i].arg) {
                if (eq)
                    return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s' takes no value",
                                       doc->opts[i].name);
                take(doc, args, history, i, NULL);
            } else if (eq || k + 1 < argc) {
                if (take_value(doc, args, history, i, eq ? eq + 1 : argv[++k], err))
                    return IMD_EUSAGE;
            } else {
                return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s' needs a value %s",
                                   doc->opts[i].name, doc->opts[i].arg);
            }
            continue;
        }
        /* a cluster of short options: -ab, or -xVALUE / -x VALUE for the last */
        for (const char *c = a + 1; *c; c++) {
            if (*c == 'h') { args->help = 1; continue; }
            int i = find_letter(doc, *c);
            if (i < 0)
                return imd_err_set(err, IMD_EUSAGE, NULL, 0, "unknown option '-%c'", *c);
            if (!doc->opts[i].arg) {
                take(doc, args, history, i, NULL);
            } else if (c[1] || k + 1 < argc) {
                if (take_value(doc, args, history, i, c[1] ? c + 1 : argv[++k], err))
                    return IMD_EUSAGE;
                break;
            } else {
                return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '-%c' needs a value %s",
                                   *c, doc->opts[i].arg);
            }
        }
    }
    return IMD_OK;
}

const char *imd_arg_str(const imd_tool_doc *doc, const imd_args *args, const char *name)
{
    int i = imd_opt_index(doc, name);
    if (i < 0)
        return NULL;
    return args->value[i] ? args->value[i] : doc->opts[i].deflt;
}

int imd_arg_given(const imd_tool_doc *doc, const imd_args *args, const char *name)
{
    int i = imd_opt_index(doc, name);
    return i >= 0 && args->count[i] > 0;
}

imd_status imd_arg_double(const imd_tool_doc *doc, const imd_args *args, const char *name,
                          double lo, double hi, double *out, imd_err *err)
{
    const char *s = imd_arg_str(doc, args, name);
    if (!s)
        return IMD_OK;
    double x; /* a plain decimal, as a stream's cells (docs/formats.md): no hex, no spaces */
    if (imd_num_read(s, &x) != IMD_NUM_OK || !(x >= lo && x <= hi))
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "option '--%s': '%s' is not a number in [%g, %g]", name,
                           IMD_QUOTE(s), lo, hi);
    *out = x;
    return IMD_OK;
}

imd_status imd_arg_long(const imd_tool_doc *doc, const imd_args *args, const char *name,
                        long lo, long hi, long *out, imd_err *err)
{
    const char *s = imd_arg_str(doc, args, name);
    if (!s)
        return IMD_OK;
    /* decimal digits, a sign before them at most: not strtol's octal (010) or hex (0x10),
     * nor its leading spaces (end stays at s where no digit follows the sign) */
    char *end = (char *)s;
    errno = 0;
    const char *digits = s + (*s == '-' || *s == '+');
    long x = *digits >= '0' && *digits <= '9' ? strtol(s, &end, 10) : 0;
    if (end == s || *end || errno == ERANGE || x < lo || x > hi)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "option '--%s': '%s' is not a whole number in [%ld, %ld]", name,
                           IMD_QUOTE(s),
                           lo, hi);
    *out = x;
    return IMD_OK;
}

int imd_word_index(const char *words, const char *w, size_t len)
{
    int index = 0;
    for (const char *c = words; *c; index++) {
        size_t n = strcspn(c, " ");
        if (n == len && strncmp(c, w, len) == 0)
            return index;
        c += n;
        c += strspn(c, " ");
    }
    return -1;
}

imd_status imd_arg_choice(const imd_tool_doc *doc, const imd_args *args, const char *name,
                          const char *choices, int *out, imd_err *err)
{
    const char *s = imd_arg_str(doc, args, name);
    if (!s)
        return IMD_OK;
    int index = imd_word_index(choices, s, strlen(s));
    if (index < 0)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--%s': '%s' is not one of: %s",
                           name, IMD_QUOTE(s), choices);
    *out = index;
    return IMD_OK;
}

/* ---- help and man page ---------------------------------------------------------------- */

static void option_label(const imd_opt *o, char *buf, size_t size)
{
    if (o->letter)
        snprintf(buf, size, "-%c, --%s%s%s", o->letter, o->name, o->arg ? " " : "",
                 o->arg ? o->arg : "");
    else
        snprintf(buf, size, "    --%s%s%s", o->name, o->arg ? " " : "", o->arg ? o->arg : "");
}

/* Write words of text[0..n) filling lines to `width`, continuation lines
 * indented by `indent`; the first line starts at column `col`. */
static void wrap(FILE *out, const char *text, size_t n, int col, int indent, int width)
{
    size_t i = 0;
    while (i < n) {
        while (i < n && text[i] == ' ')
            i++;
        size_t w = i;
        while (w < n && text[w] != ' ')
            w++;
        int len = (int)(w - i);
        if (len == 0)
            break;
        if (col > indent && col + 1 + len > width) {
            fprintf(out, "\n%*s", indent, "");
            col = indent;
        } else if (col > indent) {
            fputc(' ', out);
            col++;
        }
        fprintf(out, "%.*s", len, text + i);
        col += len;
        i = w;
    }
}

void imd_help_write(FILE *out, const imd_tool_doc *doc)
{
    fprintf(out, "Usage: %s %s\n%s\n\n", doc->name, doc->synopsis, doc->purpose);
    /* --help shows the first paragraph of the description; the man page has it all */
    const char *para_end = strstr(doc->description, "\n\n");
    int first = para_end ? (int)(para_end - doc->description) : (int)strlen(doc->description);
    wrap(out, doc->description, (size_t)first, 0, 0, 79);
    fputs("\n\nOptions:\n", out);
    char label[96], text[512];
    for (int i = 0; i < doc->nopts; i++) {
        const imd_opt *o = &doc->opts[i];
        option_label(o, label, sizeof label);
        int col = fprintf(out, "  %-28s ", label);
        snprintf(text, sizeof text, "%s%s%s%s", o->help, o->deflt ? " [default: " : "",
                 o->deflt ? o->deflt : "", o->deflt ? "]" : "");
        wrap(out, text, strlen(text), col, 31, 79);
        fputc('\n', out);
    }
    fprintf(out, "  %-28s %s\n  %-28s %s\n  %-28s %s\n", "-h, --help", "print this help and exit",
            "    --version", "print the version and exit", "    --man",
            "print the man page (roff) and exit");
    fprintf(out, "\nExit status:\n");
    for (const char *l = doc->exit_status; *l;) {
        size_t n = strcspn(l, "\n");
        fprintf(out, "  %.*s\n", (int)n, l);
        l += n + (l[n] == '\n');
    }
    fprintf(out, "\nFull documentation: man %s, docs/%s.md\n", doc->name, doc->name);
}

/* roff: escape backslashes and hyphens, and keep a line from starting with a
 * control character. */
static void roff_text(FILE *out, const char *s, size_t n)
{
    int bol = 1;
    for (size_t i = 0; i < n && s[i]; i++) {
        char c = s[i];
        if (bol && (c == '.' || c == '\''))
            fputs("\\&", out);
        if (c == '\\')
            fputs("\\e", out);
        else if (c == '-')
            fputs("\\-", out);
        else
            fputc(c, out);
        bol = c == '\n';
    }
}

static void roff_paragraphs(FILE *out, const char *text)
{
    while (*text) {
        const char *end = strstr(text, "\n\n");
        size_t n = end ? (size_t)(end - text) : strlen(text);
        fputs(".PP\n", out);
        roff_text(out, text, n);
        fputc('\n', out);
        text += n;
        while (*text == '\n')
            text++;
    }
}

void imd_man_write(FILE *out, const imd_tool_doc *doc)
{
    fprintf(out, ".TH %s 1 \"\" \"imudrop %s\" \"imudrop manual\"\n.SH NAME\n", doc->name,
            doc->version);
    roff_text(out, doc->purpose, strlen(doc->purpose));
    fprintf(out, "\n.SH SYNOPSIS\n.B %s\n", doc->name);
    roff_text(out, doc->synopsis, strlen(doc->synopsis));
    fputs("\n.SH DESCRIPTION\n", out);
    roff_paragraphs(out, doc->description);
    fputs(".SH OPTIONS\n", out);
    for (int i = 0; i < doc->nopts; i++) {
        const imd_opt *o = &doc->opts[i];
        fputs(".TP\n", out);
        if (o->letter)
            fprintf(out, "\\fB\\-%c\\fR, ", o->letter);
        fprintf(out, "\\fB\\-\\-");
        roff_text(out, o->name, strlen(o->name));
        fputs("\\fR", out);
        if (o->arg)
            fprintf(out, " \\fI%s\\fR", o->arg);
        fputc('\n', out);
        roff_text(out, o->help, strlen(o->help));
        if (o->deflt) {
            fputs(". Default: ", out);
            roff_text(out, o->deflt, strlen(o->deflt));
            fputc('.', out);
        }
        fputc('\n', out);
    }
    fputs(".TP\n\\fB\\-h\\fR, \\fB\\-\\-help\\fR\nPrint a short help and exit.\n"
          ".TP\n\\fB\\-\\-version\\fR\nPrint the version and exit.\n"
          ".TP\n\\fB\\-\\-man\\fR\nPrint this manual page in roff and exit.\n",
          out);
    fputs(".SH EXIT STATUS\n", out);
    for (const char *l = doc->exit_status; *l;) {
        size_t n = strcspn(l, "\n");
        size_t code = strcspn(l, " ");
        fprintf(out, ".TP\n.B %.*s\n", (int)code, l);
        roff_text(out, l + code + 1, n > code ? n - code - 1 : 0);
        fputc('\n', out);
        l += n + (l[n] == '\n');
    }
    if (doc->examples && *doc->examples) {
        fputs(".SH EXAMPLES\n.nf\n", out);
        roff_text(out, doc->examples, strlen(doc->examples));
        fputs("\n.fi\n", out);
    }
    if (doc->see_also && *doc->see_also) {
        fputs(".SH SEE ALSO\n", out);
        roff_text(out, doc->see_also, strlen(doc->see_also));
        fputc('\n', out);
    }
}
