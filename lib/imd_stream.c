#include "imd_stream.h"

#include <csv.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <libgen.h>
#include <sys/stat.h>
#include <unistd.h>

#include "imd_buf.h"
#include "imd_num.h"

/* ---- writing ---------------------------------------------------------------------------- */

enum { OUT_BUFFER = 1 << 16 };

imd_status imd_out_init(imd_out *out, FILE *fp, const char *name, imd_err *err)
{
    memset(out, 0, sizeof *out);
    out->fp = fp;
    snprintf(out->name, sizeof out->name, "%s", name ? name : "(standard output)");
    out->buf = malloc(OUT_BUFFER);
    if (!out->buf)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    out->cap = OUT_BUFFER;
    return IMD_OK;
}

void imd_out_free(imd_out *out)
{
    free(out->buf);
    out->buf = NULL;
    free(out->code_word); /* (code_len is in the same block) */
    out->code_word = NULL;
    out->code_len = NULL;
}

static void drain(imd_out *out)
{
    if (out->len && !out->refused.status && fwrite(out->buf, 1, out->len, out->fp) != out->len)
        out->failed = 1;
    out->len = 0;
}

static void put(imd_out *out, const char *s, size_t n)
{
    if (out->len + n > out->cap)
        drain(out);
    if (n > out->cap) {
        if (out->refused.status)
            return;
        if (fwrite(s, 1, n, out->fp) != n)
            out->failed = 1;
        return;
    }
    memcpy(out->buf + out->len, s, n);
    out->len += n;
}

static void put_char(imd_out *out, char c)
{
    if (out->len == out->cap)
        drain(out);
    out->buf[out->len++] = c;
}

void imd_out_line(imd_out *out, const char *text)
{
    put(out, text, strlen(text));
    put_char(out, '\n');
}

void imd_out_meta(imd_out *out, const char *key, const char *fmt, ...)
{
    imd_buf value = {0}; /* a value of any length, whole */
    va_list ap;
    va_start(ap, fmt);
    imd_buf_vprintf(&value, fmt, ap);
    va_end(ap);
    if (value.failed)
        out->failed = out->oom = 1;
    put(out, "#@ ", 3);
    put(out, key, strlen(key));
    if (value.len) {
        put_char(out, ' ');
        put(out, value.s, value.len);
    }
    put_char(out, '\n');
    imd_buf_free(&value);
}

void imd_out_history(imd_out *out, const char *tool, const char *version, const char *args,
                     const char *summary)
{
    const char *parts[] = {"# ", tool, " ", version, " | ", args && *args ? args : "-", " | ",
                           summary && *summary ? summary : "-", "\n"};
    for (size_t i = 0; i < sizeof parts / sizeof parts[0]; i++)
        put(out, parts[i], strlen(parts[i]));
}

static void separator(imd_out *out)
{
    if (out->fields_in_row++)
        put_char(out, ',');
}

void imd_out_header(imd_out *out, const char *const *names, size_t n)
{
    int oom;
    const char *twice = imd_names_repeated(names, n, &oom);
    for (size_t i = 0; i < n && !twice; i++)
        if (!names[i][0])
            twice = names[i];
    if (oom) {
        out->failed = out->oom = 1;
    } else if (twice) {
        if (twice[0])
            imd_err_set(&out->refused, IMD_EINPUT, NULL, 0,
                        "the output's header would name column '%s' twice: a stream's names "
                        "are unique",
                        IMD_QUOTE(twice));
        else
            imd_err_set(&out->refused, IMD_EINPUT, NULL, 0,
                        "the output's header would have a column with no name");
        out->len = 0; /* nothing of this stream is written */
    }
    for (size_t i = 0; i < n; i++)
        imd_out_text(out, names[i]);
    imd_out_end_row(out);
}

static const char two_digits[] = "00010203040506070809101112131415161718192021222324252627282930"
                                 "31323334353637383940414243444546474849505152535455565758596061"
                                 "6263646566676869707172737475767778798081828384858687888990919293"
                                 "949596979899";

/* Decimal digits of u into buf (no terminator); returns their count.
 * printf is the bottleneck of a large decode, so the hot path avoids it;
 * two digits at a time. */
static int format_uint(char *buf, uint64_t u)
{
    char tmp[20];
    int n = 20;
    for (; u >= 100; u /= 100)
        memcpy(tmp + (n -= 2), two_digits + 2 * (u % 100), 2);
    if (u >= 10)
        memcpy(tmp + (n -= 2), two_digits + 2 * u, 2);
    else
        tmp[--n] = (char)('0' + u);
    memcpy(buf, tmp + n, (size_t)(20 - n));
    return 20 - n;
}

void imd_out_int(imd_out *out, long value)
{
    if (value >= 0 && value < 10000) { /* codes: straight into the buffer */
        if (out->len + 6 > out->cap)
            drain(out);
        char *b = out->buf + out->len;
        int n = 0;
        if (out->fields_in_row++)
            b[n++] = ',';
        unsigned v = (unsigned)value;
        if (v >= 100) {
            if (v >= 1000)
                b[n++] = two_digits[2 * (v / 100)];
            b[n++] = two_digits[2 * (v / 100) + 1];
            v %= 100;
            b[n++] = two_digits[2 * v];
            b[n++] = two_digits[2 * v + 1];
        } else {
            if (v >= 10)
                b[n++] = two_digits[2 * v];
            b[n++] = two_digits[2 * v + 1];
        }
        out->len += (size_t)n;
        return;
    }
    char tmp[24];
    int n = 0;
    if (value < 0)
        tmp[n++] = '-';
    n += format_uint(tmp + n, value < 0 ? 0UL - (unsigned long)value : (unsigned long)value);
    separator(out);
    put(out, tmp, (size_t)n);
}

int imd_format_double(char *buf, size_t size, double value)
{
    if (value == 0)
        value = 0; /* -0 is written 0: a sign on nothing is noise in a table */
    /* 15 significant digits when they read back to the same double (0.1, not
     * 0.10000000000000001), else 17, which always do; 16 is not tried: it
     * seldom helps.  imd_num writes printf's bytes without printf. */
    if (size >= IMD_NUM_BUF)
        return imd_num_format(buf, value);
    char tmp[IMD_NUM_BUF];
    int n = imd_num_format(tmp, value);
    if (size) { /* snprintf's truncation */
        size_t c = (size_t)n < size ? (size_t)n : size - 1;
        memcpy(buf, tmp, c);
        buf[c] = '\0';
    }
    return n;
}

void imd_out_double(imd_out *out, double value)
{
    if (!isfinite(value)) {
        imd_out_missing(out);
        return;
    }
    char tmp[IMD_NUM_BUF];
    int n = imd_format_double(tmp, sizeof tmp, value);
    separator(out);
    put(out, tmp, (size_t)n);
}

int imd_col_is_text(const char *name)
{
    return !strchr(name, '_');
}

void imd_out_missing(imd_out *out)
{
    separator(out);
}

void imd_out_text(imd_out *out, const char *text)
{
    separator(out);
    size_t n = strlen(text);
    if (strpbrk(text, ",\"\r\n") || (n && (text[0] == ' ' || text[n - 1] == ' '))) {
        drain(out);
        if (!out->refused.status && csv_fwrite(out->fp, text, n) != 0)
            out->failed = 1;
    } else {
        put(out, text, n);
    }
}

void imd_out_end_row(imd_out *out)
{
    put_char(out, '\n');
    out->fields_in_row = 0;
}

imd_status imd_out_flush(imd_out *out, imd_err *err)
{
    drain(out);
    if (out->refused.status)
        return imd_err_set(err, out->refused.status, NULL, 0, "%s", out->refused.msg);
    if (fflush(out->fp) != 0 || ferror(out->fp))
        out->failed = 1;
    if (out->oom)
        return imd_err_set(err, IMD_ENOMEM, out->name, 0, "out of memory");
    if (out->failed)
        return imd_err_set(err, IMD_EIO, out->name, 0, "write failed: %s",
                           errno ? strerror(errno) : "error");
    return IMD_OK;
}

static imd_status writable(const char *path, const char *what, int regular, imd_err *err)
{
    struct stat st;
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return imd_err_set(err, IMD_EIO, path, 0, "%s cannot be written: it is a directory",
                               what);
        if (!S_ISREG(st.st_mode) && regular)
            return imd_err_set(err, IMD_EIO, path, 0,
                               "%s cannot be written: it is not a regular file", what);
        if (access(path, W_OK) != 0)
            return imd_err_set(err, IMD_EIO, path, 0, "%s cannot be written: %s", what,
                               strerror(errno));
        return IMD_OK;
    }
    if (errno != ENOENT)
        return imd_err_set(err, IMD_EIO, path, 0, "%s cannot be written: %s", what,
                           strerror(errno));
    char *copy = strdup(path);
    if (!copy)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    const char *dir = dirname(copy);
    imd_status s = IMD_OK;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        s = imd_err_set(err, IMD_EIO, path, 0, "%s cannot be written: no directory %s", what,
                        dir);
    else if (access(dir, W_OK | X_OK) != 0)
        s = imd_err_set(err, IMD_EIO, path, 0, "%s cannot be written in %s: %s", what, dir,
                        strerror(errno));
    free(copy);
    return s;
}

imd_status imd_writable(const char *path, const char *what, imd_err *err)
{
    return writable(path, what, 1, err);
}

imd_status imd_writable_any(const char *path, const char *what, imd_err *err)
{
    return writable(path, what, 0, err);
}

/* ---- reading ---------------------------------------------------------------------------- */

enum { IN_CHUNK = 1 << 16 };

typedef struct reader {
    struct csv_parser csv;
    char *chunk; /* the input, read a chunk at a time */
    size_t pos, end;
    int eof;
    imd_buf line;    /* the current line, at most IMD_STREAM_LINE_MAX bytes */
    int have_line;   /* `line` is read and not yet used (the header's first line) */
    size_t provenance; /* bytes of the leading '#' lines */
    size_t comments_cap, meta_cap;
    char *arena; /* the current row's cells, each NUL-terminated */
    size_t arena_len, arena_cap;
    size_t *offsets;
    size_t noffsets, offsets_cap;
    int row_done;
    int oom;
} reader;

static void on_cell(void *s, size_t len, void *data)
{
    reader *r = data;
    if (r->noffsets == r->offsets_cap) {
        size_t cap = r->offsets_cap ? 2 * r->offsets_cap : 16;
        size_t *o = realloc(r->offsets, cap * sizeof *o);
        if (!o) {
            r->oom = 1;
            return;
        }
        r->offsets = o;
        r->offsets_cap = cap;
    }
    if (r->arena_len + len + 1 > r->arena_cap) {
        size_t cap = r->arena_cap ? r->arena_cap : 256;
        while (cap < r->arena_len + len + 1)
            cap *= 2;
        char *a = realloc(r->arena, cap);
        if (!a) {
            r->oom = 1;
            return;
        }
        r->arena = a;
        r->arena_cap = cap;
    }
    r->offsets[r->noffsets++] = r->arena_len;
    if (len)
        memcpy(r->arena + r->arena_len, s, len);
    r->arena[r->arena_len + len] = '\0';
    r->arena_len += len + 1;
}

static void on_row(int c, void *data)
{
    (void)c;
    ((reader *)data)->row_done = 1;
}

static char *dup_string(const char *s, size_t n)
{
    char *d = n < SIZE_MAX ? malloc(n + 1) : NULL;
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

/* Append one item to a growing array (geometric, so that many '#' lines
 * cost linear time). */
static int push(void *array_ptr, size_t *n, size_t *cap, size_t elem, const void *item)
{
    char **array = array_ptr;
    if (*n == *cap) {
        size_t c = *cap ? 2 * *cap : 16;
        char *grown = realloc(*array, c * elem);
        if (!grown)
            return -1;
        *array = grown;
        *cap = c;
    }
    memcpy(*array + *n * elem, item, elem);
    (*n)++;
    return 0;
}

static void strip_eol(char *s, ssize_t *n)
{
    while (*n > 0 && (s[*n - 1] == '\n' || s[*n - 1] == '\r'))
        s[--*n] = '\0';
}

static int add_comment(imd_in *in, const char *text, size_t n)
{
    reader *r = in->priv;
    char *copy = dup_string(text, n);
    if (!copy || push(&in->comments, &in->ncomments, &r->comments_cap, sizeof copy, &copy) != 0) {
        free(copy);
        return -1;
    }
    if (n >= 2 && text[1] == '@') {
        const char *k = copy + 2;
        k += strspn(k, " \t");
        size_t klen = strcspn(k, " \t");
        const char *v = k + klen;
        v += strspn(v, " \t");
        size_t vlen = strlen(v);
        while (vlen && (v[vlen - 1] == ' ' || v[vlen - 1] == '\t'))
            vlen--;
        imd_meta m = {dup_string(k, klen), dup_string(v, vlen), in->line};
        if (!m.key || !m.value || push(&in->meta, &in->nmeta, &r->meta_cap, sizeof m, &m) != 0) {
            free(m.key);
            free(m.value);
            return -1;
        }
    }
    return 0;
}

/* The next line into r->line, its LF kept: 1, 0 at the end of the input, -1
 * on error.  A line is refused as soon as it holds a NUL byte or grows past
 * IMD_STREAM_LINE_MAX, so that an endless input (/dev/zero, a file with no
 * newline) costs at most that much memory. */
static int next_line(imd_in *in, imd_err *err)
{
    reader *r = in->priv;
    if (r->have_line) {
        r->have_line = 0;
        return 1;
    }
    imd_buf_reset(&r->line);
    for (;;) {
        if (r->pos == r->end) {
            if (r->eof)
                break;
            r->pos = 0;
            r->end = fread(r->chunk, 1, IN_CHUNK, in->fp);
            if (r->end == 0) {
                if (ferror(in->fp))
                    return imd_err_set(err, IMD_EIO, in->name, in->line + 1, "read failed: %s",
                                       strerror(errno)), -1;
                r->eof = 1;
                break;
            }
        }
        const char *p = r->chunk + r->pos;
        const char *nl = memchr(p, '\n', r->end - r->pos);
        size_t n = nl ? (size_t)(nl - p) + 1 : r->end - r->pos;
        if (memchr(p, '\0', n))
            return imd_err_set(err, IMD_EINPUT, in->name, in->line + 1,
                               "NUL byte: this is not a text stream"), -1;
        if (imd_buf_add(&r->line, p, n) != 0)
            return r->line.failed == IMD_BUF_TOO_LONG
                       ? imd_err_set(err, IMD_EINPUT, in->name, in->line + 1,
                                     "line longer than %d MiB: not a stream line (the limit "
                                     "is in docs/formats.md)",
                                     IMD_STREAM_LINE_MAX >> 20)
                       : imd_err_set(err, IMD_ENOMEM, in->name, in->line + 1, "out of memory"),
                   -1;
        r->pos += n;
        if (nl)
            break;
    }
    if (r->line.len == 0)
        return 0;
    in->line++;
    return 1;
}

/* The cells of a row's first line when it holds no quote, and no CR but at its end: cut at
 * the commas, spaces and tabs about each cell left out, as libcsv does (the differential
 * check in test_stream holds them to its cells).  Nearly every row of a stream is such a
 * line, and libcsv took 50 instructions a byte over them; it reads the others.  1: the row
 * is done; 0: not such a line. */
static int split_plain(reader *r, const char *line, size_t n)
{
    size_t end = n;
    if (end && line[end - 1] == '\n')
        end--;
    while (end && line[end - 1] == '\r')
        end--;
    if (memchr(line, '"', end) || memchr(line, '\r', end))
        return 0;
    const char *p = line, *stop = line + end;
    for (;;) {
        const char *comma = memchr(p, ',', (size_t)(stop - p));
        const char *a = p, *b = comma ? comma : stop;
        while (a < b && (*a == ' ' || *a == '\t'))
            a++;
        while (b > a && (b[-1] == ' ' || b[-1] == '\t'))
            b--;
        on_cell((void *)a, (size_t)(b - a), r);
        if (!comma)
            break;
        p = comma + 1;
    }
    r->row_done = 1;
    return 1;
}

/* Collect the cells of one CSV row, reading as many lines as it spans.
 * 1: a row; 0: end of input; -1: error. */
static int read_row(imd_in *in, imd_err *err)
{
    reader *r = in->priv;
    r->arena_len = 0;
    r->noffsets = 0;
    r->row_done = 0;
    in->row_line = 0;
    size_t row_bytes = 0;
    for (;;) {
        int got = next_line(in, err);
        if (got < 0)
            return -1;
        if (got == 0) {
            if (csv_fini(&r->csv, on_cell, on_row, r) != 0)
                return imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                                   "unterminated quoted cell"), -1;
            break;
        }
        const char *line = r->line.s;
        size_t n = r->line.len;
        if (!in->row_line) {
            /* between rows: a '#' line is a comment, a blank line is nothing */
            if (line[0] == '#')
                continue;
            if (strspn(line, " \t\r\n") == n)
                continue;
            in->row_line = in->line;
            if (split_plain(r, line, n))
                break;
        }
        row_bytes += n; /* a quoted cell may span lines: the row has the line's limit */
        if (row_bytes > IMD_STREAM_LINE_MAX)
            return imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                               "row longer than %d MiB: not a stream row (the limit is in "
                               "docs/formats.md)",
                               IMD_STREAM_LINE_MAX >> 20), -1;
        if (csv_parse(&r->csv, line, n, on_cell, on_row, r) != n)
            return imd_err_set(err, IMD_EINPUT, in->name, in->line, "malformed CSV: %s",
                               csv_strerror(csv_error(&r->csv))), -1;
        if (r->oom)
            return imd_err_set(err, IMD_ENOMEM, in->name, in->line, "out of memory"), -1;
        if (r->row_done)
            break;
    }
    if (r->oom)
        return imd_err_set(err, IMD_ENOMEM, in->name, in->line, "out of memory"), -1;
    if (!r->row_done || r->noffsets == 0)
        return 0;
    return 1;
}

static imd_status in_start(imd_in *in, imd_err *err);

imd_status imd_in_open(imd_in *in, const char *path, imd_err *err)
{
    int use_stdin = !path || strcmp(path, "-") == 0;
    FILE *fp = use_stdin ? stdin : fopen(path, "rb");
    if (!fp) {
        memset(in, 0, sizeof *in);
        return imd_err_set(err, IMD_EIO, path, 0, "cannot open: %s", strerror(errno));
    }
    imd_status s = imd_in_open_file(in, fp, use_stdin ? "(standard input)" : path, err);
    if (!use_stdin) {
        if (s)
            fclose(fp);
        else
            in->own_fp = 1;
    }
    return s;
}

imd_status imd_in_open_file(imd_in *in, FILE *fp, const char *name, imd_err *err)
{
    memset(in, 0, sizeof *in);
    snprintf(in->name, sizeof in->name, "%s", name);
    reader *r = calloc(1, sizeof *r);
    if (r)
        r->chunk = malloc(IN_CHUNK);
    if (!r || !r->chunk) {
        free(r);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    imd_buf_init(&r->line, IMD_STREAM_LINE_MAX);
    in->priv = r;
    if (csv_init(&r->csv, CSV_APPEND_NULL | CSV_STRICT | CSV_STRICT_FINI) != 0) {
        imd_in_close(in);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    /* libcsv grows a cell's buffer by one block at a time (128 bytes by default): a cell of
     * megabytes would be copied over and over (quadratic) */
    csv_set_blk_size(&r->csv, 1 << 16);
    in->fp = fp;
    return in_start(in, err);
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

const char *imd_names_repeated(const char *const *names, size_t n, int *oom)
{
    *oom = 0;
    if (n < 2)
        return NULL;
    const char **sorted = malloc(n * sizeof *sorted);
    if (!sorted) {
        *oom = 1;
        return NULL;
    }
    memcpy(sorted, names, n * sizeof *sorted);
    qsort(sorted, n, sizeof *sorted, by_name); /* n log n: a header may have 100,000 names */
    const char *twice = NULL;
    for (size_t i = 1; i < n && !twice; i++)
        if (strcmp(sorted[i - 1], sorted[i]) == 0)
            twice = sorted[i];
    free(sorted);
    return twice;
}

static imd_status in_start(imd_in *in, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    reader *r = in->priv;
    /* the leading '#' lines: provenance and metadata */
    int got;
    while ((got = next_line(in, err)) > 0) {
        if (r->line.s[0] != '#') {
            r->have_line = 1; /* the header's first line: read_row takes it */
            break;
        }
        ssize_t n = (ssize_t)r->line.len;
        strip_eol(r->line.s, &n);
        r->provenance += (size_t)n;
        if (r->provenance > IMD_STREAM_PROVENANCE_MAX) {
            imd_status s = imd_err_set(err, IMD_EINPUT, in->name, in->line,
                                       "more than %d MiB of '#' lines: not a stream's "
                                       "provenance (the limit is in docs/formats.md)",
                                       IMD_STREAM_PROVENANCE_MAX >> 20);
            imd_in_close(in);
            return s;
        }
        if (add_comment(in, r->line.s, (size_t)n) != 0) {
            imd_in_close(in);
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        }
    }
    if (got >= 0)
        got = read_row(in, err);
    if (got <= 0) {
        imd_status s = got < 0 ? err->status
                               : imd_err_set(err, IMD_EINPUT, in->name, in->line,
                                             "no header row: the stream is empty");
        imd_in_close(in);
        return s;
    }
    in->cols = calloc(r->noffsets, sizeof *in->cols);
    if (!in->cols) {
        imd_in_close(in);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    in->ncols = r->noffsets;
    for (size_t i = 0; i < in->ncols; i++) {
        const char *name = r->arena + r->offsets[i];
        for (const unsigned char *b = (const unsigned char *)name; *b; b++)
            if (*b < 0x20 || *b > 0x7E) {
                imd_status s = imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                                           "header row: byte 0x%02X in column %zu: this is not "
                                           "a text stream",
                                           *b, i + 1);
                imd_in_close(in);
                return s;
            }
        if (!name[0]) {
            imd_status s = imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                                       "header row: column %zu has no name", i + 1);
            imd_in_close(in);
            return s;
        }
        in->cols[i] = dup_string(name, strlen(name));
        if (!in->cols[i]) {
            imd_in_close(in);
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        }
    }
    int oom;
    const char *twice = imd_names_repeated((const char *const *)in->cols, in->ncols, &oom);
    if (twice || oom) {
        imd_status s = oom ? imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory")
                           : imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                                         "header row: column '%s' appears twice",
                                         IMD_QUOTE(twice));
        imd_in_close(in);
        return s;
    }
    in->fields = calloc(in->ncols, sizeof *in->fields);
    if (!in->fields) {
        imd_in_close(in);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    return IMD_OK;
}

int imd_in_row(imd_in *in, imd_err *err)
{
    reader *r = in->priv;
    int got = read_row(in, err);
    if (got <= 0)
        return got;
    if (r->noffsets != in->ncols) {
        imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                    "row has %zu cells, the header has %zu", r->noffsets, in->ncols);
        return -1;
    }
    for (size_t i = 0; i < in->ncols; i++)
        in->fields[i] = r->arena + r->offsets[i];
    in->nfields = in->ncols;
    return 1;
}

void imd_in_close(imd_in *in)
{
    reader *r = in->priv;
    if (r) {
        csv_free(&r->csv);
        free(r->chunk);
        imd_buf_free(&r->line);
        free(r->arena);
        free(r->offsets);
        free(r);
    }
    if (in->own_fp && in->fp)
        fclose(in->fp);
    for (size_t i = 0; i < in->ncomments; i++)
        free(in->comments[i]);
    free(in->comments);
    for (size_t i = 0; i < in->nmeta; i++) {
        free(in->meta[i].key);
        free(in->meta[i].value);
    }
    free(in->meta);
    for (size_t i = 0; in->cols && i < in->ncols; i++)
        free(in->cols[i]);
    free(in->cols);
    free(in->fields);
    memset(in, 0, sizeof *in);
}

int imd_in_col(const imd_in *in, const char *name)
{
    for (size_t i = 0; i < in->ncols; i++)
        if (strcmp(in->cols[i], name) == 0)
            return (int)i;
    return -1;
}

/* The last "#@ key" line, or NULL. */
static const imd_meta *find_meta(const imd_in *in, const char *key)
{
    for (size_t i = in->nmeta; i-- > 0;)
        if (strcmp(in->meta[i].key, key) == 0)
            return &in->meta[i];
    return NULL;
}

const char *imd_in_meta(const imd_in *in, const char *key)
{
    const imd_meta *m = find_meta(in, key);
    return m ? m->value : NULL;
}

imd_status imd_cell_double(const char *s, const char *file, long line, const char *col,
                           double *value, int *missing, imd_err *err)
{
    *missing = !s[0]; /* written on every path, errors included */
    *value = NAN;
    if (!s[0])
        return IMD_OK;
    double x;
    imd_num_cause why = imd_num_read(s, &x);
    if (why != IMD_NUM_OK)
        return imd_err_set(err, IMD_EINPUT, file, line, "column '%s': '%s' %s", IMD_QUOTE(col),
                           IMD_QUOTE(s), imd_num_cause_text(why));
    *value = x;
    return IMD_OK;
}

imd_status imd_in_meta_double(const imd_in *in, const char *key, double *value, long *line,
                              imd_err *err)
{
    *value = NAN;
    *line = 0;
    const imd_meta *m = find_meta(in, key);
    if (!m)
        return IMD_OK;
    double x;
    imd_num_cause why = imd_num_read(m->value, &x);
    if (why != IMD_NUM_OK)
        return imd_err_set(err, IMD_EINPUT, in->name, m->line, "#@ %s: '%s' %s", key,
                           IMD_QUOTE(m->value), imd_num_cause_text(why));
    *value = x;
    *line = m->line;
    return IMD_OK;
}

imd_status imd_in_double(const imd_in *in, size_t col, double *value, int *missing,
                         imd_err *err)
{
    return imd_cell_double(in->fields[col], in->name, in->row_line, in->cols[col], value,
                           missing, err);
}

int imd_code_cell(const imd_in *in, int col, int *code, imd_err *err)
{
    /* the common case, 1 to 4 digits */
    const char *s = in->fields[col];
    int v = 0, n = 0;
    while (n < 5 && s[n] >= '0' && s[n] <= '9')
        v = v * 10 + (s[n++] - '0');
    if (n >= 1 && n <= 4 && !s[n] && v <= 4095) {
        *code = v;
        return 1;
    }
    if (!s[0])
        return 0;
    /* digits, with leading zeros (00002048) or a fraction of zeros (2048.000) */
    size_t digits = strspn(s, "0123456789"), lead = strspn(s, "0");
    const char *rest = s + digits;
    if (*rest == '.')
        rest += 1 + strspn(rest + 1, "0");
    if (digits && !*rest && digits - lead <= 4) {
        for (v = 0; lead < digits; lead++)
            v = v * 10 + (s[lead] - '0');
        if (v <= 4095) {
            *code = v;
            return 1;
        }
    }
    double x;
    imd_num_cause why = imd_num_read(s, &x);
    if (why == IMD_NUM_NOT_NUMBER || why == IMD_NUM_NOT_FINITE) {
        int missing;
        imd_in_double(in, (size_t)col, &x, &missing, err); /* its cause */
    } else { /* a number, or hex: not a code */
        imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                    "column '%s': '%s' is not a code 0-4095 in decimal digits",
                    IMD_QUOTE(in->cols[col]), IMD_QUOTE(s));
    }
    return -1;
}

imd_status imd_in_time_order(const imd_in *in, int col, double *previous, int *have,
                             imd_err *err)
{
    double t;
    int missing;
    imd_status s = imd_in_double(in, (size_t)col, &t, &missing, err);
    if (s)
        return s;
    if (missing)
        return imd_err_set(err, IMD_EINPUT, in->name, in->row_line, "t_s is missing");
    if (*have && !(t > *previous)) {
        char a[32], b[32];
        imd_format_double(a, sizeof a, t);
        imd_format_double(b, sizeof b, *previous);
        return imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                           "t_s %s does not follow %s: times must increase", a, b);
    }
    *previous = t;
    *have = 1;
    return IMD_OK;
}

void imd_out_provenance(imd_out *out, const imd_in *in)
{
    for (size_t i = 0; i < in->ncomments; i++)
        imd_out_line(out, in->comments[i]);
}

void imd_out_time(imd_out *out, uint64_t k, double rate_hz)
{
    if (rate_hz != out->time_rate || out->time_scale == 0 || k != out->time_k + 1) {
        /* the period as a decimal fraction: step / 10^digits */
        uint64_t rate = (uint64_t)rate_hz, scale = 1;
        if ((double)rate == rate_hz && rate > 0)
            while (scale < 1000000000 && scale % rate)
                scale *= 10;
        if ((double)rate != rate_hz || rate == 0 || scale % rate || k > UINT64_MAX / scale) {
            out->time_scale = 0;
            imd_out_double(out, (double)k / rate_hz);
            return;
        }
        out->time_rate = rate_hz;
        out->time_scale = scale;
        out->time_step = scale / rate;
        out->time_whole = k * out->time_step / scale;
        out->time_frac = k * out->time_step % scale;
    } else { /* the next frame */
        out->time_frac += out->time_step;
        while (out->time_frac >= out->time_scale) {
            out->time_frac -= out->time_scale;
            out->time_whole++;
        }
    }
    out->time_k = k;
    char tmp[48];
    int n = format_uint(tmp, out->time_whole);
    if (out->time_frac) {
        /* the fraction's digits, zero-padded: those of scale + frac after its leading 1 */
        char f[24];
        int len = format_uint(f, out->time_scale + out->time_frac);
        while (len > 1 && f[len - 1] == '0') /* f[0] is the 1 of scale */
            len--;
        tmp[n++] = '.';
        memcpy(tmp + n, f + 1, (size_t)len - 1);
        n += len - 1;
    }
    separator(out);
    put(out, tmp, (size_t)n);
}

/* Four digits of v < 10000 with leading zeros in one little-endian word (the SWAR
 * division of imd_num: two 16-bit lanes of v / 100 and v % 100, then tens and units), the
 * leading zeros shifted out; *digits their count. */
static uint32_t code_digits(unsigned v, unsigned *digits)
{
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    unsigned hi = v / 100;
    uint32_t word = hi | (v - 100 * hi) << 16, tens = (word * 103 >> 10) & 0x000F000FU;
    word = (word - tens * 10) << 8 | tens;
    unsigned zeros = (unsigned)__builtin_ctz(word | 1U << 24) >> 3;
    *digits = 4 - zeros;
    return (word | 0x30303030U) >> (8 * zeros);
#else
    char d[4];
    unsigned hi = v / 100;
    memcpy(d, two_digits + 2 * hi, 2);
    memcpy(d + 2, two_digits + 2 * (v - 100 * hi), 2);
    *digits = 1 + (v >= 10) + (v >= 100) + (v >= 1000);
    uint32_t word;
    memcpy(&word, d, 4);
    return word << 8 * (4 - *digits);
#endif
}

/* The table of the 4096 codes' words, past 16384 codes written (20 KB: a drop's 3264
 * codes would not pay for it); without memory, the division goes on. */
static void make_code_table(imd_out *out)
{
    out->code_word = malloc(4096 * (sizeof *out->code_word + 1));
    if (!out->code_word)
        return;
    out->code_len = (unsigned char *)(out->code_word + 4096);
    for (unsigned v = 0; v < 4096; v++) {
        unsigned digits;
        out->code_word[v] = code_digits(v, &digits);
        out->code_len[v] = (unsigned char)digits;
    }
}

void imd_out_codes(imd_out *out, const int *codes, size_t n)
{
    if (out->len + 12 * n + 4 > out->cap) /* a comma, up to 10 digits, a word's slack */
        drain(out);
    if (out->len + 12 * n + 4 > out->cap) { /* a tiny buffer: cell by cell */
        for (size_t i = 0; i < n; i++)
            codes[i] < 0 ? imd_out_missing(out) : imd_out_int(out, codes[i]);
        return;
    }
    /* (once, where the count passes 16384: without memory then, never again) */
    if (out->codes_written <= 16384 && (out->codes_written += n) > 16384)
        make_code_table(out);
    char *b = out->buf + out->len;
    size_t sep = out->fields_in_row != 0; /* a comma before the first cell too? */
    for (size_t i = 0; i < n; i++, sep = 1) {
        *b = ',';
        b += sep;
        unsigned v = (unsigned)codes[i], digits;
        uint32_t word;
        if (v < 4096 && out->code_word) {
            word = out->code_word[v];
            digits = out->code_len[v];
        } else if (v <= 9999) {
            word = code_digits(v, &digits);
        } else { /* missing (negative), or too long for a word */
            if (codes[i] >= 0)
                b += format_uint(b, v);
            continue;
        }
        memcpy(b, &word, 4); /* the word stored whole: the bytes past the digits are
                              * overwritten or unused */
        b += digits;
    }
    out->fields_in_row += (int)n;
    out->len = (size_t)(b - out->buf);
}
