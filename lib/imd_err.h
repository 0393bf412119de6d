/* imd_err: the one error convention of the library.
 *
 * Library code never prints, exits or aborts.  A function that can fail
 * returns an imd_status and, on failure, fills a caller-owned imd_err with
 * the file, the line (0 when none applies) and a one-line cause.  Tools turn
 * the status into their documented exit code and print imd_err_format(). */
#ifndef IMD_ERR_H
#define IMD_ERR_H

#include <stddef.h>

typedef enum imd_status {
    IMD_OK = 0,
    IMD_EUSAGE,   /* bad option or argument */
    IMD_EINPUT,   /* input or configuration unusable: malformed, empty, inconsistent */
    IMD_EIO,      /* a file cannot be opened, read or written */
    IMD_ENOMEM    /* out of memory */
} imd_status;

/* Exit statuses shared by every tool (docs/exit-status.md). */
enum {
    IMD_EXIT_OK = 0,      /* everything recovered */
    IMD_EXIT_PARTIAL = 1, /* output complete, but some readings missing or suspect (flagged) */
    IMD_EXIT_USAGE = 2,   /* bad command line */
    IMD_EXIT_INPUT = 3,   /* unusable input or configuration */
    IMD_EXIT_IO = 4       /* I/O failure or out of memory */
};

#define IMD_ERR_MSG 320

typedef struct imd_err {
    imd_status status;
    char file[256];
    long line;             /* 1-based; 0 when the cause has no line */
    char msg[IMD_ERR_MSG];
} imd_err;

/* Record a failure and return its status, so that callers can write
 * `return imd_err_set(err, IMD_EINPUT, path, line, "fmt", ...);`.
 * err may be NULL, file may be NULL.  A control character that reaches the
 * file or the message all the same (text not quoted by imd_err_quote) is
 * written '?': the message is one line whatever it holds.
 *
 * "err may be NULL" holds for every function of the library that takes an
 * imd_err: one that reads err->status after a failed call begins with
 * IMD_ERR_NONNULL(err), which puts one of its own in place of a NULL. */
imd_status imd_err_set(imd_err *err, imd_status status, const char *file, long line,
                       const char *fmt, ...) __attribute__((format(printf, 5, 6)));

#define IMD_ERR_NONNULL(err)                                                                   \
    imd_err err##_own;                                                                         \
    if (!(err))                                                                                \
    (err) = &err##_own

/* Input text (a cell, a column's name, a value) as a message quotes it, so that
 * the message stays one line and keeps its cause: a control character (below
 * 0x20, and 0x7f) written as C writes it (\n, \r, \t, else \xHH), and text
 * past its first IMD_QUOTE_MAX bytes cut, at a character's start, and marked
 * "...".  Into buf (size bytes, IMD_QUOTE_BUF hold any text), returned.
 * IMD_QUOTE(text) gives it a buffer of its own, which lives to the end of the
 * enclosing block: `imd_err_set(err, ..., "'%s' is not ...", IMD_QUOTE(s))`. */
#define IMD_QUOTE_MAX 60
#define IMD_QUOTE_BUF (4 * IMD_QUOTE_MAX + 4)
const char *imd_err_quote(char *buf, size_t size, const char *text);
#define IMD_QUOTE(text) imd_err_quote((char[IMD_QUOTE_BUF]){0}, IMD_QUOTE_BUF, (text))

/* "FILE:LINE: cause", "FILE: cause" or "cause", into buf. */
const char *imd_err_format(const imd_err *err, char *buf, size_t size);

/* The exit code a tool returns for a failed status. */
int imd_exit_code(imd_status status);

#endif
