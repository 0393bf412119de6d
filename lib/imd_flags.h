/* imd_flags: the flags cell, "r:F az:MX" (docs/formats.md), read, added to
 * and written back by every tool that passes a stream on. */
#ifndef IMD_FLAGS_H
#define IMD_FLAGS_H

#include <stddef.h>

#include "imd_layout.h"

typedef struct imd_flagset {
    int n;
    char channel[IMD_MAX_CHANNELS][IMD_NAME_MAX];
    char letters[IMD_MAX_CHANNELS][16];
} imd_flagset;

/* Read a flags cell; unknown channels are kept as they are.  Returns -1
 * when the cell is malformed (a token without "name:" or too many). */
int imd_flags_parse(imd_flagset *f, const char *cell);
/* Add a letter for a channel (once). */
void imd_flags_add(imd_flagset *f, const char *channel, char letter);
/* "name:LETTERS ..." in the order of `order` (n names), then any others. */
void imd_flags_write(const imd_flagset *f, char order[][IMD_NAME_MAX], int n, char *buf,
                     size_t size);

#endif
