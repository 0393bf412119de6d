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

uint64_t imd_frame_of_address(const imd_layout *L, uint64_t addr)
{
    if (addr < L->data.first)
        return 0;
    uint64_t offset = addr - L->data.first; /* in the byte stream: less the reserved bytes */
    for (int i = 0; i < L->nreserved && L->reserved[i].first <= addr; i++)
        offset -= (addr <= L->reserved[i].last ? addr : L->reserved[i].last + 1) - L->reserved[i].first;
    uint64_t reading = offset / 3 * 2 + (offset % 3 == 2);
    return reading / (uint64_t)L->nchannels;
}

void imd_frame_reader_init(imd_frame_reader *r, const imd_layout *layout, const imd_image *image,
                           int fault_filter)
{
    memset(r, 0, sizeof *r);
    r->layout = layout;
    r->image = image;
    r->fault_filter = fault_filter;
    r->geometry = imd_frame_geometry_of(layout);
    for (int c = 0; c < layout->nchannels; c++)
        if (layout->fault_channel[c])
            r->fault_index[r->nfault++] = c;
}

static const int state_flags[4] = {
    [IMD_BYTE_MISSING] = IMD_FLAG_MISSING, [IMD_BYTE_OK] = 0,
    [IMD_BYTE_VOTED] = IMD_FLAG_VOTED, [IMD_BYTE_SUSPECT] = IMD_FLAG_SUSPECT};

/* The flags of the image's byte i (no state array: every byte OK) */
static inline int byte_flags(const imd_image *img, uint64_t i)
{
    return img->state ? state_flags[img->state[i] & 3] : 0;
}

/* The image's bytes i .. i + n - 1 are all OK (no state array: every byte is) */
static int bytes_ok(const imd_image *img, uint64_t i, uint64_t n)
{
    if (!img->state)
        return 1;
    const uint8_t *st = img->state + i;
    uint64_t k = 0, word, ok_word = 0x0101010101010101ULL * IMD_BYTE_OK;
    for (; k + 8 <= n; k += 8) {
        memcpy(&word, st + k, 8);
        if (word != ok_word)
            return 0;
    }
    for (; k < n; k++)
        if (st[k] != IMD_BYTE_OK)
            return 0;
    return 1;
}

/* The next byte of the data stream. */
static int read_byte(imd_frame_reader *r, int *value, int *flags, int *in_region)
{
    if (!r->in_run || r->run_next > r->run_last) {
        if (!imd_data_run(r->layout, &r->walk, &r->run_next, &r->run_last))
            return 0;
        r->in_run = 1;
    }
    uint64_t a = r->run_next++;
    uint64_t i = a - r->image->first;
    *value = r->image->value[i];
    *flags = byte_flags(r->image, i);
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
    int v0 = 0, v1 = 0, v2 = 0, f0 = IMD_FLAG_MISSING, f1 = IMD_FLAG_MISSING, f2 = 0, r0 = 0,
        r1 = 0, r2 = 0, have2;
    if (r->in_run && r->run_next + 2 <= r->run_last) {
        /* the common case: the pair's three bytes lie in one run */
        uint64_t a = r->run_next, i = a - r->image->first;
        const uint8_t *v = r->image->value + i;
        v0 = v[0], v1 = v[1], v2 = v[2];
        f0 = byte_flags(r->image, i), f1 = byte_flags(r->image, i + 1);
        f2 = byte_flags(r->image, i + 2);
        const imd_range *fr = &r->layout->fault_region;
        r0 = a >= fr->first && a <= fr->last;
        r1 = a + 1 >= fr->first && a + 1 <= fr->last;
        r2 = a + 2 >= fr->first && a + 2 <= fr->last;
        r->run_next += 3;
        have2 = 1;
    } else {
        read_byte(r, &v0, &f0, &r0);
        read_byte(r, &v1, &f1, &r1);
        have2 = read_byte(r, &v2, &f2, &r2);
    }
    if (have2) {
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

/* The common case of a whole frame: its bytes lie in one run, all clean,
 * outside the fault region.  Returns 0 when the frame is not such a one. */
static int clean_frame(imd_frame_reader *r, int *code, int *flags)
{
    const imd_layout *L = r->layout;
    uint64_t nbytes = (uint64_t)L->nchannels / 2 * 3;
    if (r->have_b || L->nchannels % 2 || !r->in_run || r->run_next + nbytes - 1 > r->run_last)
        return 0;
    uint64_t a = r->run_next, i = a - r->image->first;
    if (a + nbytes - 1 >= L->fault_region.first && a <= L->fault_region.last)
        return 0;
    if (!bytes_ok(r->image, i, nbytes))
        return 0;
    const uint8_t *v = r->image->value + i;
    for (int c = 0; c < L->nchannels; c += 2, v += 3) {
        code[c] = v[0] << 4 | v[1] >> 4;
        code[c + 1] = (v[1] & 0xF) << 8 | v[2];
        flags[c] = flags[c + 1] = 0;
    }
    if (r->fault_filter) /* outside the region: every fault channel's reading is a reference */
        for (int f = 0; f < r->nfault; f++) {
            r->reference[r->fault_index[f]] = code[r->fault_index[f]];
            r->have_reference[r->fault_index[f]] = 1;
        }
    r->run_next += nbytes;
    return 1;
}

int imd_frame_next(imd_frame_reader *r, int *code, int *flags)
{
    if (r->frame >= r->geometry.frames)
        return 0;
    if (r->in_run && r->run_next > r->run_last) {
        if (!imd_data_run(r->layout, &r->walk, &r->run_next, &r->run_last))
            r->in_run = 0;
    } else if (!r->in_run) {
        r->in_run = imd_data_run(r->layout, &r->walk, &r->run_next, &r->run_last);
    }
    if ((r->clean = clean_frame(r, code, flags)) != 0) {
        r->frame++;
        return 1;
    }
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
