/* imd_flags: the flags cell, "r:F az:MX" (docs/formats.md), read, added to
 * and written back by every tool that passes a stream on. */
#ifndef IMD_FLAGS_H
#define IMD_FLAGS_H

#include <stddef.h>

#include "imd_layout.h"

/* The flag letters (docs/formats.md): one table for every tool, so that a
 * letter has one meaning everywhere and a reader can tell one it cannot know. */
#define IMD_LETTER_MISSING 'M'   /* decode: built from a byte no dump showed; the cell is empty */
#define IMD_LETTER_SUSPECT 'S'   /* decode: built from a byte the dumps disagree on */
#define IMD_LETTER_VOTED 'V'     /* decode: built from a byte a majority of dumps decided */
#define IMD_LETTER_FAULT 'F'     /* decode: corrected by the binary fault filter */
#define IMD_LETTER_SATURATED 'X' /* calib: the converter saturated; the cell is empty */
#define IMD_LETTER_RANGE 'R'     /* calib: outside the curve's range; the cell is empty */
#define IMD_LETTER_FILLED 'I'    /* fftspec: bridged by linear interpolation */
#define IMD_LETTER_PITOT 'W'     /* kin (kin:W): the Pitot airspeed replaced the integrated w_O */
#define IMD_LETTER_NO_PITOT 'N'  /* kin (kin:N): w_N wanted, dp not positive */

typedef struct imd_flag_letter {
    char letter;
    const char *tool;    /* the tool that sets it */
    const char *meaning; /* as docs/formats.md says */
} imd_flag_letter;

extern const imd_flag_letter imd_flag_letters[];
extern const int imd_nflag_letters;

/* The table's entry of a letter, or NULL for one no tool sets. */
const imd_flag_letter *imd_flag_letter_find(char letter);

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
