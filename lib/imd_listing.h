/* imd_listing: the inverse of decode.  Codes are packed into a memory image
 * by the layout, and the image is written as a tape listing in any of the
 * variants docs/formats.md admits (line ends, parity, fill, leader, title,
 * prompt, copy dumps, damaged lines).  Tests and the synthetic drop
 * generator build on it. */
#ifndef IMD_LISTING_H
#define IMD_LISTING_H

#include <stdint.h>
#include <stdio.h>

#include "imd_err.h"
#include "imd_layout.h"

/* Pack nframes frames of codes (frame-major, layout->nchannels each, 0..4095)
 * into `ram` (ram.last - ram.first + 1 bytes).  Data bytes past the last
 * frame are set to 0; bytes outside the data stream are left as they are. */
imd_status imd_pack_frames(const imd_layout *layout, const int *codes, uint64_t nframes,
                           uint8_t *ram, imd_err *err);

typedef enum imd_eol { IMD_EOL_CRLF_NUL, IMD_EOL_CRLF, IMD_EOL_LF, IMD_EOL_CR, IMD_EOL_LFCR } imd_eol;
typedef enum imd_parity { IMD_PARITY_NONE, IMD_PARITY_EVEN, IMD_PARITY_ODD, IMD_PARITY_MARK } imd_parity;

typedef enum imd_damage_kind {
    IMD_DAMAGE_NONHEX,   /* a byte field with a non-hex character */
    IMD_DAMAGE_SHORT,    /* a byte field of 1 digit */
    IMD_DAMAGE_LONG,     /* a byte field of 3 digits */
    IMD_DAMAGE_CUT,      /* the line cut short in the middle of a byte */
    IMD_DAMAGE_TOO_MANY  /* a 17th byte */
} imd_damage_kind;

typedef struct imd_damage {
    int dump;      /* 1-based */
    uint64_t addr; /* the address of the line to damage */
    imd_damage_kind kind;
} imd_damage;

typedef struct imd_listing_style {
    int copies;           /* dumps of the same memory, 1 or more */
    const uint8_t *const *images; /* copies images (ram-sized); NULL: all dumps from `ram` */
    imd_range range;      /* what is dumped; 0-0 means the data range */
    imd_eol eol;
    imd_parity parity;
    int leader;           /* characters of leader ('R') before and after */
    int fill;             /* NUL and DEL fill characters after the leader */
    const char *title;    /* NULL: none */
    int prompt;           /* write the monitor's command echo before each dump */
    int addr_digits;      /* 3 to 8 */
    int colon;            /* "ADDR: BYTES" instead of "ADDR BYTES" */
    int lower;            /* lower-case hex digits */
    const imd_damage *damage;
    int ndamage;
} imd_listing_style;

/* The style of the F8 listings: CR LF NUL, 4-digit addresses, one copy dump. */
imd_listing_style imd_listing_style_f8(void);

/* Refused (IMD_EUSAGE, before anything is written): a title that decode would
 * not read back as the title (one that reads as a data line, a damaged one,
 * the prompt, leader or a blank line, or holds a control character or more
 * than IMD_TAPE_LINE_MAX characters), a damage entry that matches no line
 * (a dump beyond the copies, an address where no line starts) or the line of
 * another, address digits that cannot show the range. */
imd_status imd_listing_style_check(const imd_layout *layout, const imd_listing_style *style,
                                   imd_err *err);

/* Write the listing (after imd_listing_style_check). */
imd_status imd_listing_write(FILE *out, const imd_layout *layout, const uint8_t *ram,
                             const imd_listing_style *style, imd_err *err);

/* "DUMP:ADDR:KIND,..." (as encode's --damage), of any length, into
 * damage[0..max); *n set; more than max entries is IMD_EUSAGE. */
imd_status imd_damage_parse(const char *list, imd_damage *damage, int max, int *n, imd_err *err);

/* Words of the --eol, --parity and --damage choices, for tools' option tables. */
extern const char imd_eol_words[];
extern const char imd_parity_words[];
extern const char imd_damage_words[];

#endif
