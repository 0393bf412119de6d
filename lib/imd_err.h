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
 * err may be NULL, file may be NULL.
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

/* "FILE:LINE: cause", "FILE: cause" or "cause", into buf. */
const char *imd_err_format(const imd_err *err, char *buf, size_t size);

/* The exit code a tool returns for a failed status. */
int imd_exit_code(imd_status status);

#endif
