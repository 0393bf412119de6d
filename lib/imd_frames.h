/* imd_frames: the reconciled memory image into frames of 12-bit readings,
 * and the binary fault filter (seed 3.8.1).
 *
 * The data bytes, in ascending address order with the reserved regions left
 * out, form one byte stream; each pair of readings a, b packs into 3 bytes
 * [a11..a4] [a3..a0 b11..b8] [b7..b0] (seed Fig. C3.4, READ macros 1 and 2).
 * A frame is one scan of the layout's channels, in scan order. */
#ifndef IMD_FRAMES_H
#define IMD_FRAMES_H

#include <stdint.h>

#include "imd_layout.h"
#include "imd_tape.h"

/* Per-reading flags; their letters in the flags column are in docs/formats.md. */
enum {
    IMD_FLAG_MISSING = 1 << 0, /* M: built from a byte no dump showed; no value */
    IMD_FLAG_SUSPECT = 1 << 1, /* S: built from a byte the dumps disagree on */
    IMD_FLAG_VOTED = 1 << 2,   /* V: built from a byte a majority of dumps decided */
    IMD_FLAG_FAULT = 1 << 3    /* F: corrected by the binary fault filter */
};

/* Pack two codes into 3 bytes, and back. */
void imd_pack_pair(int a, int b, uint8_t out[3]);
void imd_unpack_pair(const uint8_t in[3], int *a, int *b);

typedef struct imd_frame_geometry {
    uint64_t data_bytes; /* the byte stream's length */
    uint64_t readings;   /* complete readings in it */
    uint64_t frames;     /* complete frames */
    uint64_t trailing_bytes; /* bytes after the last complete frame */
} imd_frame_geometry;

imd_frame_geometry imd_frame_geometry_of(const imd_layout *layout);

/* The frame that holds the reading built from the data byte at `addr` (its
 * first reading, when two share the byte).  A reserved address gives the
 * frame of the next data byte. */
uint64_t imd_frame_of_address(const imd_layout *layout, uint64_t addr);

typedef struct imd_fault_stats {
    long corrected[IMD_MAX_CHANNELS]; /* readings corrected, per channel */
    long unchecked; /* readings in the region with no reference yet: left as read */
} imd_fault_stats;

typedef struct imd_frame_reader {
    const imd_layout *layout;
    const imd_image *image;
    int fault_filter;
    imd_frame_geometry geometry;
    uint64_t frame;        /* the next frame's index */
    imd_data_walk walk;    /* through the data stream, a run at a time */
    uint64_t run_next, run_last; /* the current run: next address to read, its last */
    int in_run;
    int clean;             /* the last frame had no flag at all */
    int nfault;            /* the fault channels, by index */
    int fault_index[IMD_MAX_CHANNELS];
    int have_b;            /* the second reading of the current triple is pending */
    int b_code, b_flags, b_in_region;
    int reference[IMD_MAX_CHANNELS]; /* the fault filter's last good reading */
    int have_reference[IMD_MAX_CHANNELS];
    imd_fault_stats stats;
} imd_frame_reader;

void imd_frame_reader_init(imd_frame_reader *reader, const imd_layout *layout,
                           const imd_image *image, int fault_filter);

/* The next frame: code[c] (-1 when missing) and flags[c] per channel.
 * Returns 1, or 0 after the last complete frame. */
int imd_frame_next(imd_frame_reader *reader, int *code, int *flags);

/* The fault filter for one reading of a fault channel (seed 3.8.1): a reading
 * in the fault region that stands more than the threshold above the last good
 * reading of its channel had the fault's counts added; take them off.
 * Returns the code; *outcome is 1 when corrected, -1 when the reading is in
 * the region with no reference yet (left as read), else 0. */
int imd_fault_check(const imd_layout *layout, int *reference, int *have_reference, int code,
                    int in_region, int *outcome);

#endif
