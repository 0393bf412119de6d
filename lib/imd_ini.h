/* imd_ini: inih with line numbers, for every configuration file, refusing
 * what inih would take silently.  inih does not tell its handler which line
 * it is on, and every configuration error must name it: the reader counts
 * physical lines into *line as inih reads them.
 *
 * The dialect (docs/formats.md, "Configuration files"): `[section]` and
 * `key = value` lines, `;` or `#` comment lines and `;` comments after a
 * space; spaces at the start of a line are insignificant (no continuation
 * lines).  Refused, naming the file and the line (IMD_EINPUT): a NUL byte,
 * a line of more than IMD_INI_LINE_MAX characters, a key line or section
 * name longer than inih takes, a key given twice in one section, a line that
 * is neither (inih's `key : value` among them).  A file that cannot be opened or read (a directory) is IMD_EIO. */
#ifndef IMD_INI_H
#define IMD_INI_H

#include <ini.h>

#include "imd_err.h"

#define IMD_INI_LINE_MAX 4096

/* Parse `path` (`what` names it in messages: "cannot open layout: ...").
 * The handler sees each key as inih gives it, *line the line it is on; it
 * returns 0 after filling err itself (an IMD_EINPUT), and reading stops. */
imd_status imd_ini_parse(const char *path, const char *what, ini_handler handler, void *user,
                         long *line, imd_err *err);

/* ---- key tables: what every configuration reader shares ------------------------------- */

#define IMD_INI_NUMBERS_MAX 3

enum {
    IMD_INI_REQUIRED = 1, /* "missing key [section] name" when absent */
    IMD_INI_ABOVE_LO = 2  /* the range is (lo, hi]: lo itself is refused */
};

/* One key a file may hold.  `section` "channel *" matches every section
 * "channel NAME".  A key of n numbers (1 to IMD_INI_NUMBERS_MAX, separated
 * by spaces) is parsed here, each finite and within its range, and refused
 * otherwise ("[pitot] F1: '0' is out of range (0, 10]"); n = 0: the reader
 * takes the text as it is. */
typedef struct imd_ini_key {
    const char *section, *name;
    unsigned flags;
    int n;
    double lo, hi;
} imd_ini_key;

/* The key being read, for the reader's value function and its messages. */
typedef struct imd_ini {
    const char *path;
    long line;
    const char *section, *name;
    const imd_ini_key *keys;
    int nkeys;
    unsigned char *given; /* per key: given in the file */
    imd_err *err;
} imd_ini;

/* Called for every key of the table that the file gives: `key` is its index,
 * v its numbers (n > 0).  Returns IMD_OK, or the status of imd_ini_fail. */
typedef imd_status (*imd_ini_value_fn)(imd_ini *ini, int key, const char *value,
                                       const double *v, void *user);

/* Read `path` against the table: an unknown key ("[s] k: unknown key"), a
 * key given twice, a bad number and a missing required key are refused with
 * the file and the line, as imd_ini_parse's causes. */
imd_status imd_ini_read(const char *path, const char *what, const imd_ini_key *keys, int nkeys,
                        imd_ini_value_fn value, void *user, imd_err *err);

/* IMD_EINPUT "FILE:LINE: cause" at the key being read. */
imd_status imd_ini_fail(const imd_ini *ini, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* IMD_EINPUT "FILE:LINE: [section] name: why". */
imd_status imd_ini_bad(const imd_ini *ini, const char *why);
/* Whether `value` is n plain decimals and nothing else, between spaces or tabs, each read as
 * a stream's cell is (imd_num_read: no hex, no inf or nan; below the least subnormal, 0): 1
 * and v, 0 when it is not, -1 out of memory.  Every configuration file's numbers. */
int imd_ini_decimals(const char *value, int n, double *v);
/* The n numbers of `value` by k's rule, as a table's are read (a value that is
 * a number or a word, say). */
imd_status imd_ini_numbers(const imd_ini *ini, const imd_ini_key *k, const char *value,
                           double *v);
/* Whether the file gave keys[key] (so far, during the reading). */
int imd_ini_given(const imd_ini *ini, int key);

/* A file a configuration names, relative to that configuration's folder
 * unless absolute; malloc'd, NULL when out of memory. */
char *imd_ini_beside(const char *config_path, const char *name);

#endif
