/* imd_buf: a growable string, the one way the library and the tools build
 * text whose length they cannot know beforehand (lists of names, summaries,
 * the history line, metadata values).  After curl's dynbuf and redis' sds.
 *
 * The text is always NUL-terminated: imd_buf_str() is "" before the first
 * append.  An allocation that fails, or growth past `max`, makes the buffer
 * failed: later appends do nothing and imd_buf_check() reports it, so that a
 * run of appends is checked once, at its end.  Nothing is ever cut short
 * silently. */
#ifndef IMD_BUF_H
#define IMD_BUF_H

#include <stdarg.h>
#include <stddef.h>

#include "imd_err.h"

enum { IMD_BUF_OK = 0, IMD_BUF_NOMEM = 1, IMD_BUF_TOO_LONG = 2 };

typedef struct imd_buf {
    char *s;       /* NULL until the first append */
    size_t len;    /* bytes of text, without the terminator */
    size_t cap;    /* bytes allocated */
    size_t max;    /* the longest text allowed; 0: no limit but memory */
    int failed;    /* IMD_BUF_NOMEM or IMD_BUF_TOO_LONG: sticky */
} imd_buf;

/* An empty buffer; max 0 for no limit.  (A zeroed imd_buf is one too.) */
void imd_buf_init(imd_buf *b, size_t max);
void imd_buf_free(imd_buf *b);
/* Empty again (the memory is kept; a failure is cleared). */
void imd_buf_reset(imd_buf *b);

/* Append; 0, or -1 when the buffer is (now) failed. */
int imd_buf_add(imd_buf *b, const void *data, size_t n);
int imd_buf_puts(imd_buf *b, const char *s);
int imd_buf_putc(imd_buf *b, char c);
int imd_buf_printf(imd_buf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
int imd_buf_vprintf(imd_buf *b, const char *fmt, va_list ap) __attribute__((format(printf, 2, 0)));
/* Append `sep` unless the buffer is empty: for "a b c" and "a, b" lists. */
int imd_buf_sep(imd_buf *b, const char *sep);

/* The text ("" when empty; what was appended before a failure). */
const char *imd_buf_str(const imd_buf *b);
/* Hand the text over (the caller frees it; NULL when failed or out of
 * memory); the buffer is empty after. */
char *imd_buf_take(imd_buf *b);

/* IMD_OK, or IMD_ENOMEM / IMD_EINPUT ("longer than MAX bytes") with err set
 * (`what` names the text in the message, e.g. "header row"). */
imd_status imd_buf_check(const imd_buf *b, const char *what, imd_err *err);

#endif
