#include "imd_ini.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "imd_num.h"

/* inih copies a section name into a buffer of this size and cuts a longer one silently */
#define INIH_MAX_SECTION 50

typedef struct reader {
    FILE *fp;
    long *line;
    const char *path, *what;
    imd_err *err;
    int stop;              /* set: the next read ends the parse (an error is in err) */
    imd_status status;
    long stop_line;        /* the line it stopped at */
    ini_handler handler;
    void *user;
    char **seen;           /* "section\nname" of every key so far, for duplicates */
    size_t nseen, capseen;
    char buf[IMD_INI_LINE_MAX + 2];
} reader;

/* Reading stops at the next call: the parse ends with r->status. */
static char *stop(reader *r, imd_status status)
{
    r->status = status;
    r->stop = 1;
    r->stop_line = *r->line;
    return NULL;
}

static char *refuse(reader *r, const char *why, int size)
{
    imd_err_set(r->err, IMD_EINPUT, r->path, *r->line, "%s longer than %d characters", why, size);
    return stop(r, IMD_EINPUT);
}

/* One physical line per call, as inih counts them: bounded, without NUL
 * bytes, comments and leading spaces taken off before inih sees it. */
static char *read_line(char *str, int num, void *stream)
{
    reader *r = stream;
    if (r->stop)
        return NULL;
    size_t n = 0;
    int c = 0;
    while (n < sizeof r->buf - 1 && (c = getc(r->fp)) != EOF) {
        if (c == '\0') {
            imd_err_set(r->err, IMD_EINPUT, r->path, ++*r->line,
                        "a NUL byte: a configuration file is text");
            return stop(r, IMD_EINPUT);
        }
        r->buf[n++] = (char)c;
        if (c == '\n')
            break;
    }
    if (c == EOF && ferror(r->fp)) { /* a directory opens, and fails here */
        imd_err_set(r->err, IMD_EIO, r->path, 0, "cannot read %s: %s", r->what, strerror(errno));
        return stop(r, IMD_EIO);
    }
    if (n == 0)
        return NULL; /* the end */
    (*r->line)++;
    if (r->buf[n - 1] != '\n' && n == sizeof r->buf - 1)
        return refuse(r, "a line", IMD_INI_LINE_MAX);
    r->buf[n] = '\0';
    char *s = r->buf + strspn(r->buf, " \t");
    if (*s == ';' || *s == '#')
        *s = '\0';
    for (char *p = s; *p; p++) /* inih's inline comment: ';' after a space */
        if (*p == ';' && p > s && (p[-1] == ' ' || p[-1] == '\t')) {
            *p = '\0';
            break;
        }
    size_t len = strcspn(s, "\r\n");
    s[len] = '\0';
    if (*s == '[' && strcspn(s, "]") > INIH_MAX_SECTION)
        return refuse(r, "a section name", INIH_MAX_SECTION - 1);
    /* inih (Debian's is built so) takes "key : value" too, at a ':' before any '=' */
    if (*s && *s != '[' && s[strcspn(s, "=:")] == ':') {
        imd_err_set(r->err, IMD_EINPUT, r->path, *r->line,
                    "not a [section] or key = value line: a ':' before any '='");
        return stop(r, IMD_EINPUT);
    }
    if (len + 2 > (size_t)num) /* the line, its newline and the NUL in inih's buffer */
        return refuse(r, "a key = value line", num - 2);
    memcpy(str, s, len);
    str[len] = '\n';
    str[len + 1] = '\0';
    return str;
}

/* Remember section/name; 0 when it was given before. */
static int first_time(reader *r, const char *section, const char *name, imd_status *s)
{
    size_t ls = strlen(section), ln = strlen(name);
    for (size_t i = 0; i < r->nseen; i++)
        if (strncmp(r->seen[i], section, ls) == 0 && r->seen[i][ls] == '\n' &&
            strcmp(r->seen[i] + ls + 1, name) == 0) {
            *s = imd_err_set(r->err, IMD_EINPUT, r->path, *r->line, "[%s] %s: given twice",
                             section, name);
            return 0;
        }
    char *key = malloc(ls + ln + 2);
    if (key && r->nseen == r->capseen) {
        size_t cap = r->capseen ? 2 * r->capseen : 16;
        char **grown = realloc(r->seen, cap * sizeof *grown);
        if (grown) {
            r->seen = grown;
            r->capseen = cap;
        }
    }
    if (!key || r->nseen == r->capseen) {
        free(key);
        *s = imd_err_set(r->err, IMD_ENOMEM, r->path, 0, "out of memory");
        return 0;
    }
    snprintf(key, ls + ln + 2, "%s\n%s", section, name);
    r->seen[r->nseen++] = key;
    return 1;
}

static int handle(void *user, const char *section, const char *name, const char *value)
{
    reader *r = user;
    imd_status s = IMD_EINPUT;
    if (r->stop)
        return 0;
    if (!first_time(r, section, name, &s))
        return stop(r, s), 0;
    if (r->handler(r->user, section, name, value))
        return 1;
    /* the handler filled err itself: an IMD_EINPUT, or IMD_ENOMEM */
    stop(r, r->err && r->err->status ? r->err->status : IMD_EINPUT);
    return 0;
}

imd_status imd_ini_parse(const char *path, const char *what, ini_handler handler, void *user,
                         long *line, imd_err *err)
{
    *line = 0;
    reader *r = calloc(1, sizeof *r);
    if (!r)
        return imd_err_set(err, IMD_ENOMEM, path, 0, "out of memory");
    r->fp = fopen(path, "r");
    if (!r->fp) {
        imd_status s = imd_err_set(err, IMD_EIO, path, 0, "cannot open %s: %s", what,
                                   strerror(errno));
        free(r);
        return s;
    }
    r->line = line;
    r->path = path;
    r->what = what;
    r->err = err;
    r->handler = handler;
    r->user = user;
    int rc = ini_parse_stream(read_line, r, handle, r);
    imd_status s = r->status;
    /* inih reads on past a line it cannot parse: the first fault is the one to name */
    if (rc > 0 && s && rc < r->stop_line)
        s = IMD_OK;
    if (!s && rc != 0)
        s = imd_err_set(err, IMD_EINPUT, path, rc > 0 ? rc : 0,
                        rc > 0 ? "not a [section] or key = value line" : "out of memory");
    fclose(r->fp);
    for (size_t i = 0; i < r->nseen; i++)
        free(r->seen[i]);
    free(r->seen);
    free(r);
    return s;
}

/* ---- key tables ------------------------------------------------------------------------- */

typedef struct table_ctx {
    imd_ini ini;
    imd_ini_value_fn value;
    void *user;
} table_ctx;

static int section_matches(const char *pattern, const char *section)
{
    size_t n = strlen(pattern);
    if (n >= 2 && pattern[n - 1] == '*' && pattern[n - 2] == ' ') /* "channel *" */
        return strncmp(pattern, section, n - 1) == 0 && section[n - 1] != '\0';
    return strcmp(pattern, section) == 0;
}

imd_status imd_ini_fail(const imd_ini *ini, const char *fmt, ...)
{
    char msg[IMD_ERR_MSG];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return imd_err_set(ini->err, IMD_EINPUT, ini->path, ini->line, "%s", msg);
}

imd_status imd_ini_bad(const imd_ini *ini, const char *why)
{
    return imd_ini_fail(ini, "[%s] %s: %s", ini->section, ini->name, why);
}

int imd_ini_given(const imd_ini *ini, int key)
{
    return key >= 0 && key < ini->nkeys && ini->given[key];
}

int imd_ini_decimals(const char *value, int n, double *v)
{
    /* each read as a stream's cell is (imd_num_read, docs/formats.md: not 0x1p3, inf,
     * nan; not 1e3x; below the least subnormal, 0), the words split in a copy */
    char *copy = strdup(value);
    if (!copy)
        return -1;
    char *s = copy;
    int got = 0;
    while (got < n) {
        s += strspn(s, " \t");
        size_t word = strcspn(s, " \t");
        if (!word)
            break;
        int last = !s[word];
        s[word] = '\0';
        if (imd_num_read(s, &v[got]) != IMD_NUM_OK)
            break;
        got++;
        s += word + !last;
    }
    int whole = got == n && !s[strspn(s, " \t")];
    free(copy);
    return whole;
}

imd_status imd_ini_numbers(const imd_ini *ini, const imd_ini_key *k, const char *value, double *v)
{
    int whole = imd_ini_decimals(value, k->n, v);
    if (whole < 0)
        return imd_err_set(ini->err, IMD_ENOMEM, NULL, 0, "out of memory");
    if (whole) {
        for (int j = 0; j < k->n; j++)
            if (!(k->flags & IMD_INI_ABOVE_LO ? v[j] > k->lo : v[j] >= k->lo) || !(v[j] <= k->hi))
                return imd_ini_fail(ini, "[%s] %s: '%s' is out of range %c%g, %g]", ini->section,
                                    ini->name, IMD_QUOTE(value),
                                    k->flags & IMD_INI_ABOVE_LO ? '(' : '[', k->lo, k->hi);
        return IMD_OK;
    }
    if (k->n == 1)
        return imd_ini_fail(ini, "[%s] %s: '%s' is not a number", ini->section, ini->name,
                            IMD_QUOTE(value));
    return imd_ini_fail(ini, "[%s] %s: '%s' is not %d numbers", ini->section, ini->name,
                        IMD_QUOTE(value), k->n);
}

static int table_handle(void *user, const char *section, const char *name, const char *value)
{
    table_ctx *x = user;
    imd_ini *ini = &x->ini;
    ini->section = section;
    ini->name = name;
    int key = -1;
    for (int i = 0; i < ini->nkeys && key < 0; i++)
        if (strcmp(ini->keys[i].name, name) == 0 && section_matches(ini->keys[i].section, section))
            key = i;
    if (key < 0)
        return imd_ini_bad(ini, "unknown key"), 0;
    double v[IMD_INI_NUMBERS_MAX];
    const imd_ini_key *k = &ini->keys[key];
    if (k->n > 0 && imd_ini_numbers(ini, k, value, v) != IMD_OK)
        return 0;
    if (x->value(ini, key, value, v, x->user) != IMD_OK)
        return 0;
    ini->given[key] = 1;
    return 1;
}

imd_status imd_ini_read(const char *path, const char *what, const imd_ini_key *keys, int nkeys,
                        imd_ini_value_fn value, void *user, imd_err *err)
{
    table_ctx x = {{.path = path, .keys = keys, .nkeys = nkeys, .err = err}, value, user};
    x.ini.given = calloc((size_t)nkeys + 1, 1);
    if (!x.ini.given)
        return imd_err_set(err, IMD_ENOMEM, path, 0, "out of memory");
    imd_status s = imd_ini_parse(path, what, table_handle, &x, &x.ini.line, err);
    for (int i = 0; !s && i < nkeys; i++)
        if ((keys[i].flags & IMD_INI_REQUIRED) && !x.ini.given[i])
            s = imd_err_set(err, IMD_EINPUT, path, 0, "missing key [%s] %s", keys[i].section,
                            keys[i].name);
    free(x.ini.given);
    return s;
}

char *imd_ini_beside(const char *config_path, const char *name)
{
    const char *slash = strrchr(config_path, '/');
    size_t dir = name[0] == '/' || !slash ? 0 : (size_t)(slash - config_path + 1);
    size_t n = strlen(name);
    char *p = malloc(dir + n + 1);
    if (p) {
        memcpy(p, config_path, dir);
        memcpy(p + dir, name, n + 1);
    }
    return p;
}
