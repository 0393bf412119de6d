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
 * is neither.  A file that cannot be opened or read (a directory) is IMD_EIO. */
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

#endif
