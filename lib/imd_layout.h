/* imd_layout: the recorder's memory layout and scan, read from a layout file
 * (calib/f8-layout.ini; format in docs/formats.md).  Nothing here has a
 * built-in default: every number comes from the file, so that another
 * program configuration of the logger is read by editing a file. */
#ifndef IMD_LAYOUT_H
#define IMD_LAYOUT_H

#include <stdint.h>

#include "imd_err.h"

#define IMD_MAX_CHANNELS 16
#define IMD_MAX_RANGES 32
#define IMD_NAME_MAX 16

/* What can be a recorder (docs/formats.md): a listing's addresses have at
 * most 8 hex digits, and a memory holds at most IMD_RAM_MAX bytes (the F8
 * logger had 5 KiB; decode keeps an image of it per dump). */
#define IMD_ADDR_MAX 0xFFFFFFFFu
#define IMD_RAM_MAX (64u << 20)

/* The largest code of the 12-bit converter: codes are 0 to 4095 (seed App. C3). */
#define IMD_CODE_MAX 4095
#define IMD_CODE_STR_(x) #x
#define IMD_CODE_STR(x) IMD_CODE_STR_(x)
#define IMD_CODE_MAX_TEXT IMD_CODE_STR(IMD_CODE_MAX) /* "4095", for messages */

typedef struct imd_range {
    uint64_t first, last; /* inclusive addresses */
} imd_range;

typedef struct imd_layout {
    imd_range ram;  /* the whole memory that a listing may show */
    imd_range data; /* where the readings are */
    imd_range reserved[IMD_MAX_RANGES]; /* housekeeping inside data: skipped */
    int nreserved;                      /* sorted, disjoint */

    double rate_hz; /* frames per second */
    int adc_bits;   /* 12: the packing of docs/formats.md is defined for 12-bit codes */
    int nchannels;  /* in scan order */
    char channel[IMD_MAX_CHANNELS][IMD_NAME_MAX];
    int mux[IMD_MAX_CHANNELS]; /* multiplexer channel numbers */

    imd_range fault_region;        /* the binary fault (seed 3.8.1) */
    int fault_channel[IMD_MAX_CHANNELS]; /* 1 for the channels the fault hits */
    int fault_threshold;           /* counts above the reference that mark a fault */
    int fault_added;               /* counts the fault adds (256: bit 8) */
} imd_layout;

/* Read and check a layout file. */
imd_status imd_layout_read(imd_layout *layout, const char *path, imd_err *err);

/* The checks of a layout that every change of it (decode's --reserved) must
 * pass again: data inside ram, the reserved regions sorted, disjoint and in
 * data, the fault region in ram, at least one whole frame of data.
 * IMD_EINPUT naming `path`. */
imd_status imd_layout_check(imd_layout *layout, const char *path, imd_err *err);

/* Index of a channel by name, or -1. */
int imd_layout_channel(const imd_layout *layout, const char *name);

/* 1 when addr lies in a reserved region. */
int imd_layout_reserved(const imd_layout *layout, uint64_t addr);

/* Number of data bytes (the data range less the reserved regions). */
uint64_t imd_layout_data_bytes(const imd_layout *layout);

/* Walk the data stream: the data range in ascending order, reserved regions
 * left out.  Start with a zeroed walk; imd_data_next gives 0 at the end. */
typedef struct imd_data_walk {
    uint64_t addr;
    int started, next_reserved;
} imd_data_walk;

int imd_data_next(const imd_layout *layout, imd_data_walk *walk, uint64_t *addr);

/* The same walk a run at a time: the next contiguous data addresses
 * [*first, *last].  Returns 0 at the end. */
int imd_data_run(const imd_layout *layout, imd_data_walk *walk, uint64_t *first, uint64_t *last);

/* Parse "0x0800-0x09FF" (or decimal, or a single address). */
int imd_parse_range(const char *s, imd_range *range);

#endif
