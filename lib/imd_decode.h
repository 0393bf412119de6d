/* imd_decode: a tape listing to frames of raw codes, whole: parse the
 * listing, reconcile its dumps, unpack the frames, filter the fault, and
 * write the stream with its summary as metadata. */
#ifndef IMD_DECODE_H
#define IMD_DECODE_H

#include <stdio.h>

#include "imd_frames.h"
#include "imd_layout.h"
#include "imd_stream.h"
#include "imd_tape.h"

typedef struct imd_decode {
    const imd_layout *layout;
    int fault_filter;
    imd_tape tape;
    imd_image image;
    imd_frame_geometry geometry;
    imd_fault_stats fault;
    long readings_missing, readings_suspect, readings_voted;
} imd_decode;

/* Read a whole listing from `in` (named `name` in messages).  A listing with
 * no data line at all is IMD_EINPUT. */
imd_status imd_decode_read(imd_decode *dec, const imd_layout *layout, int fault_filter, FILE *in,
                           const char *name, imd_err *err);
void imd_decode_free(imd_decode *dec);

/* 1 when some reading is missing or suspect. */
int imd_decode_partial(const imd_decode *dec);

/* The one-line summary for the history line. */
void imd_decode_summary(const imd_decode *dec, char *buf, size_t size);

/* The "#@" metadata (what calib needs, and the summary), the header row and
 * the frames. */
void imd_decode_write(const imd_decode *dec, imd_out *out, const char *source);

/* The flags cell of a frame: "r:F az:M", empty when nothing is flagged. */
void imd_flags_format(const imd_layout *layout, const int *flags, char *buf, size_t size);

#endif
