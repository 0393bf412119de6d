/* imd_ini: inih with line numbers.  inih does not tell its handler which
 * line it is on, and every configuration error must name it: the reader
 * counts lines into *line as inih reads them. */
#ifndef IMD_INI_H
#define IMD_INI_H

#include <ini.h>

/* ini_parse for `path`, keeping *line at the line the handler is called for.
 * Returns inih's result (0, or the first bad line), or -1 when the file
 * cannot be opened (errno tells why). */
int imd_ini_parse(const char *path, ini_handler handler, void *user, long *line);

#endif
