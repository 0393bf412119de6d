#include "imd_buf.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void imd_buf_init(imd_buf *b, size_t max)
{
    memset(b, 0, sizeof *b);
    b->max = max;
}

void imd_buf_free(imd_buf *b)
{
    free(b->s);
    size_t max = b->max;
    imd_buf_init(b, max);
}

void imd_buf_reset(imd_buf *b)
{
    b->len = 0;
    b->failed = IMD_BUF_OK;
    if (b->s)
        b->s[0] = '\0';
}

/* Room for `extra` more bytes and the terminator. */
static int grow(imd_buf *b, size_t extra)
{
    if (b->failed)
        return -1;
    if (extra > SIZE_MAX - 1 - b->len || (b->max && b->len + extra > b->max)) {
        b->failed = b->max ? IMD_BUF_TOO_LONG : IMD_BUF_NOMEM;
        return -1;
    }
    size_t need = b->len + extra + 1;
    if (need <= b->cap)
        return 0;
    size_t cap = b->cap ? b->cap : 64;
    while (cap < need)
        cap = cap > SIZE_MAX / 2 ? need : 2 * cap;
    char *s = realloc(b->s, cap);
    if (!s) {
        b->failed = IMD_BUF_NOMEM;
        return -1;
    }
    b->s = s;
    b->s[b->len] = '\0';
    b->cap = cap;
    return 0;
}

int imd_buf_add(imd_buf *b, const void *data, size_t n)
{
    if (grow(b, n) != 0)
        return -1;
    if (n)
        memcpy(b->s + b->len, data, n);
    b->len += n;
    b->s[b->len] = '\0';
    return 0;
}

int imd_buf_puts(imd_buf *b, const char *s)
{
    return imd_buf_add(b, s, strlen(s));
}

int imd_buf_putc(imd_buf *b, char c)
{
    return imd_buf_add(b, &c, 1);
}

int imd_buf_vprintf(imd_buf *b, const char *fmt, va_list ap)
{
    if (grow(b, 0) != 0)
        return -1;
    va_list again;
    va_copy(again, ap);
    int n = vsnprintf(b->s + b->len, b->cap - b->len, fmt, ap);
    if (n < 0) {
        va_end(again);
        b->s[b->len] = '\0';
        b->failed = IMD_BUF_NOMEM; /* an encoding error: nothing sensible to append */
        return -1;
    }
    if ((size_t)n >= b->cap - b->len || (b->max && b->len + (size_t)n > b->max)) {
        /* it did not fit: grow (or fail at the limit) and print again */
        b->s[b->len] = '\0';
        if (grow(b, (size_t)n) != 0) {
            va_end(again);
            return -1;
        }
        vsnprintf(b->s + b->len, b->cap - b->len, fmt, again);
    }
    va_end(again);
    b->len += (size_t)n;
    return 0;
}

int imd_buf_printf(imd_buf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = imd_buf_vprintf(b, fmt, ap);
    va_end(ap);
    return rc;
}

int imd_buf_sep(imd_buf *b, const char *sep)
{
    return b->len ? imd_buf_puts(b, sep) : (b->failed ? -1 : 0);
}

const char *imd_buf_str(const imd_buf *b)
{
    return b->s ? b->s : "";
}

char *imd_buf_take(imd_buf *b)
{
    char *s = NULL;
    if (!b->failed && grow(b, 0) == 0) {
        s = b->s;
        b->s = NULL;
        b->len = b->cap = 0;
    }
    imd_buf_free(b);
    return s;
}

imd_status imd_buf_check(const imd_buf *b, const char *what, imd_err *err)
{
    if (b->failed == IMD_BUF_TOO_LONG)
        return imd_err_set(err, IMD_EINPUT, NULL, 0, "%s: longer than %zu bytes", what, b->max);
    if (b->failed)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "%s: out of memory", what);
    return IMD_OK;
}
