/* imd_tape: the tape listing (docs/formats.md) into memory images, one per
 * dump, and their reconciliation into one image of the recorder's memory.
 *
 * The parser is a push parser: feed it the listing in chunks of any size.
 * Its memory is the memory images, not the listing. */
#ifndef IMD_TAPE_H
#define IMD_TAPE_H

#include <stddef.h>
#include <stdint.h>

#include "imd_buf.h"
#include "imd_err.h"
#include "imd_layout.h"

typedef enum imd_line_kind {
    IMD_LINE_BLANK,
    IMD_LINE_NOISE,   /* leader, title, anything that is not data */
    IMD_LINE_PROMPT,  /* the monitor's prompt and command echo: starts a new dump */
    IMD_LINE_DATA,
    IMD_LINE_DAMAGED  /* begins as a data line but breaks the grammar */
} imd_line_kind;

typedef struct imd_line {
    uint64_t addr;     /* data and (where readable) damaged lines */
    int nbytes;
    uint8_t bytes[16];
    char why[64];      /* damaged lines: the cause */
} imd_line;

/* Classify one line: 7-bit characters, tape fill removed, no line end.
 * A data line whose bytes do not all lie in `ram` is damaged. */
imd_line_kind imd_tape_parse_line(const char *s, size_t n, const imd_range *ram, imd_line *out);

/* 1 when a noise line before the first dump is kept as the title: it has a
 * digit or a letter other than the leader's R and X, and at most
 * IMD_TAPE_LINE_MAX characters. */
#define IMD_TAPE_LINE_MAX 512
int imd_tape_is_title(const char *s, size_t n);

typedef struct imd_damaged {
    long line;
    char why[64];
} imd_damaged;

/* Limits of a listing (docs/formats.md).  The procedure made a main dump
 * and a copy (seed Table 3.2 part D); more than IMD_TAPE_MAX_DUMPS dumps is
 * no listing of one recorder, and each dump costs a memory image.  A listing
 * of that many dumps needs at most about 4 characters per byte of memory
 * each ("XX " and each line's address and end): decode reads at most
 * IMD_TAPE_SLACK_BYTES + IMD_TAPE_BYTES_PER_BYTE bytes per byte of memory
 * (17.25 MiB for the F8's 5 KiB), so that an endless input ends.  The damaged
 * lines are all counted; the first IMD_TAPE_DAMAGED_KEPT are kept with their
 * causes (decode reports at most 200). */
#define IMD_TAPE_MAX_DUMPS 16
#define IMD_TAPE_BYTES_PER_BYTE 256
#define IMD_TAPE_SLACK_BYTES (16 << 20)
#define IMD_TAPE_DAMAGED_KEPT 1000

typedef struct imd_tape {
    const imd_layout *layout;
    uint64_t size; /* bytes of ram */
    uint64_t bytes_read, max_bytes;
    int ndumps;
    uint8_t **value; /* [dump][address - ram.first] */
    uint8_t **known; /* bit sets, same index */
    uint8_t *rewritten; /* bit set: a dump wrote one address twice, differently */
    long lines, data_lines, noise_lines, blank_lines, prompt_lines;
    imd_damaged *damaged; /* the first IMD_TAPE_DAMAGED_KEPT */
    size_t ndamaged, damaged_cap; /* ndamaged counts them all */
    char *title; /* the first title-like noise line before the data (NULL: none), whole */
    /* private: the lexer */
    char buf[IMD_TAPE_LINE_MAX];
    size_t len;
    int overlong, after_cr, new_dump_pending, dumps_cap;
    uint64_t prev_addr;
} imd_tape;

imd_status imd_tape_init(imd_tape *tape, const imd_layout *layout, imd_err *err);
/* IMD_EINPUT past IMD_TAPE_MAX_DUMPS dumps or tape->max_bytes bytes. */
imd_status imd_tape_feed(imd_tape *tape, const void *data, size_t n, imd_err *err);
imd_status imd_tape_finish(imd_tape *tape, imd_err *err);
void imd_tape_free(imd_tape *tape);

/* ---- reconciliation --------------------------------------------------------------------- */

enum imd_byte_state {
    IMD_BYTE_OK = 0,      /* seen, and every dump that saw it agrees (0: a state array
                           * calloc'd is all OK, and its pages untouched) */
    IMD_BYTE_MISSING,     /* never seen in any dump */
    IMD_BYTE_VOTED,       /* dumps disagree; a majority decided */
    IMD_BYTE_SUSPECT      /* dumps disagree with no majority: the first dump's value, marked */
};

typedef struct imd_range_list {
    imd_range *r;
    size_t n, cap;
    uint64_t total; /* addresses in all ranges */
} imd_range_list;

typedef struct imd_image {
    uint64_t first, size; /* the data range */
    uint8_t *value;
    uint8_t *value_owned; /* what imd_image_free frees: NULL where value is the tape's */
    uint8_t *state; /* enum imd_byte_state; NULL: every byte OK (no page of it read) */
    imd_range_list missing, suspect, voted; /* data bytes only; reserved regions left out */
} imd_image;

/* Reconcile the dumps address by address over the data range.  The image's values are
 * the tape's first dump, reconciled in place (a memory of tens of MiB is neither copied
 * nor faulted in twice): the image lives no longer than the tape, whose first dump is
 * then the reconciled memory. */
imd_status imd_tape_reconcile(imd_tape *tape, imd_image *image, imd_err *err);
void imd_image_free(imd_image *image);

/* Append "0x00E0-0x00EF 0x0100" (at most `max` ranges, then "and N more") to b. */
void imd_range_list_format(const imd_range_list *list, imd_buf *b, size_t max);

#endif
