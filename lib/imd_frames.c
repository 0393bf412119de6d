#include "imd_frames.h"

#include <string.h>

void imd_pack_pair(int a, int b, uint8_t out[3])
{
    out[0] = (uint8_t)(a >> 4);
    out[1] = (uint8_t)((a & 0xF) << 4 | (b >> 8 & 0xF));
    out[2] = (uint8_t)(b & 0xFF);
}

void imd_unpack_pair(const uint8_t in[3], int *a, int *b)
{
    *a = in[0] << 4 | in[1] >> 4;
    *b = (in[1] & 0xF) << 8 | in[2];
}

imd_frame_geometry imd_frame_geometry_of(const imd_layout *layout)
{
    imd_frame_geometry g;
    g.data_bytes = imd_layout_data_bytes(layout);
    /* two readings per 3 bytes; 2 bytes left over still hold a whole first reading */
    g.readings = g.data_bytes / 3 * 2 + (g.data_bytes % 3 == 2);
    g.frames = g.readings / (uint64_t)layout->nchannels;
    uint64_t used = g.frames * (uint64_t)layout->nchannels;
    uint64_t used_bytes = used / 2 * 3 + (used % 2 ? 2 : 0);
    g.trailing_bytes = g.data_bytes - used_bytes;
    return g;
}

void imd_frame_reader_init(imd_frame_reader *r, const imd_layout *layout, const imd_image *image,
                           int fault_filter)
{
    memset(r, 0, sizeof *r);
    r->layout = layout;
    r->image = image;
    r->fault_filter = fault_filter;
    r->geometry = imd_frame_geometry_of(layout);
}

static int state_flags(int state)
{
    switch (state) {
    case IMD_BYTE_MISSING: return IMD_FLAG_MISSING;
    case IMD_BYTE_SUSPECT: return IMD_FLAG_SUSPECT;
    case IMD_BYTE_VOTED: return IMD_FLAG_VOTED;
    default: return 0;
    }
}

/* The next byte of the data stream. */
static int read_byte(imd_frame_reader *r, int *value, int *flags, int *in_region)
{
    uint64_t a;
    if (!imd_data_next(r->layout, &r->walk, &a))
        return 0;
    uint64_t i = a - r->image->first;
    *value = r->image->value[i];
    *flags = state_flags(r->image->state[i]);
    *in_region = a >= r->layout->fault_region.first && a <= r->layout->fault_region.last;
    return 1;
}

static void next_reading(imd_frame_reader *r, int *code, int *flags, int *in_region)
{
    if (r->have_b) {
        r->have_b = 0;
        *code = r->b_code;
        *flags = r->b_flags;
        *in_region = r->b_in_region;
        return;
    }
    int v0 = 0, v1 = 0, v2 = 0, f0 = IMD_FLAG_MISSING, f1 = IMD_FLAG_MISSING, f2, r0 = 0, r1 = 0,
        r2;
    read_byte(r, &v0, &f0, &r0);
    read_byte(r, &v1, &f1, &r1);
    if (read_byte(r, &v2, &f2, &r2)) {
        r->have_b = 1;
        r->b_flags = f1 | f2;
        r->b_code = r->b_flags & IMD_FLAG_MISSING ? -1 : (v1 & 0xF) << 8 | v2;
        r->b_in_region = r1 || r2;
    }
    *flags = f0 | f1;
    *code = *flags & IMD_FLAG_MISSING ? -1 : v0 << 4 | v1 >> 4;
    *in_region = r0 || r1;
}

int imd_fault_check(const imd_layout *L, int *reference, int *have_reference, int code,
                    int in_region, int *outcome)
{
    *outcome = 0;
    if (code < 0)
        return code;
    if (in_region && !*have_reference) {
        *outcome = -1; /* nothing to compare with: left as read */
    } else if (in_region && code - *reference > L->fault_threshold &&
               code - L->fault_added >= 0) {
        *outcome = 1;
        return code - L->fault_added; /* a corrected reading is no reference */
    }
    *reference = code;
    *have_reference = 1;
    return code;
}

int imd_frame_next(imd_frame_reader *r, int *code, int *flags)
{
    if (r->frame >= r->geometry.frames)
        return 0;
    const imd_layout *L = r->layout;
    for (int c = 0; c < L->nchannels; c++) {
        int in_region;
        next_reading(r, &code[c], &flags[c], &in_region);
        if (!r->fault_filter || !L->fault_channel[c])
            continue;
        int outcome;
        code[c] = imd_fault_check(L, &r->reference[c], &r->have_reference[c], code[c], in_region,
                                  &outcome);
        if (outcome > 0) {
            flags[c] |= IMD_FLAG_FAULT;
            r->stats.corrected[c]++;
        } else if (outcome < 0) {
            r->stats.unchecked++;
        }
    }
    r->frame++;
    return 1;
}
