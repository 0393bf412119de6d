#include "imd_layout.h"

#include "imd_frames.h"
#include "imd_ini.h"
#include "imd_num.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int imd_parse_range(const char *s, imd_range *range)
{
    char *end;
    errno = 0;
    unsigned long long a = strtoull(s, &end, 0);
    if (end == s || errno)
        return -1;
    unsigned long long b = a;
    if (*end == '-') {
        const char *t = end + 1;
        b = strtoull(t, &end, 0);
        if (end == t || errno)
            return -1;
    }
    if (*end || b < a)
        return -1;
    range->first = a;
    range->last = b;
    return 0;
}

/* The layout's keys (docs/formats.md): every one required but `reserved`. */
enum { L_RAM, L_DATA, L_RATE, L_BITS, L_CHANNELS, L_MUX, L_FAULT_REGION, L_FAULT_CHANNELS,
       L_THRESHOLD, L_ADDED, L_RESERVED, L_N };
static const imd_ini_key layout_keys[L_N] = {
    [L_RAM] = {"memory", "ram", IMD_INI_REQUIRED, 0, 0, 0},
    [L_DATA] = {"memory", "data", IMD_INI_REQUIRED, 0, 0, 0},
    [L_RATE] = {"scan", "rate_hz", IMD_INI_REQUIRED, 0, 0, 0},
    [L_BITS] = {"scan", "adc_bits", IMD_INI_REQUIRED, 0, 0, 0},
    [L_CHANNELS] = {"scan", "channels", IMD_INI_REQUIRED, 0, 0, 0},
    [L_MUX] = {"scan", "mux", IMD_INI_REQUIRED, 0, 0, 0},
    [L_FAULT_REGION] = {"fault", "region", IMD_INI_REQUIRED, 0, 0, 0},
    [L_FAULT_CHANNELS] = {"fault", "channels", IMD_INI_REQUIRED, 0, 0, 0},
    [L_THRESHOLD] = {"fault", "threshold_counts", IMD_INI_REQUIRED, 0, 0, 0},
    [L_ADDED] = {"fault", "added_counts", IMD_INI_REQUIRED, 0, 0, 0},
    [L_RESERVED] = {"memory", "reserved", 0, 0, 0, 0},
};

typedef struct parse_ctx {
    imd_layout *layout;
    int nmux;
} parse_ctx;

static imd_status fail(const imd_ini *ini, const char *fmt, const char *a, const char *b)
{
    char msg[IMD_ERR_MSG];
    snprintf(msg, sizeof msg, fmt, a, IMD_QUOTE(b)); /* a value of any length: its start */
    return imd_ini_fail(ini, "%s", msg);
}

static int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long x = strtol(s, &end, 0);
    if (end == s || *end || errno || x < lo || x > hi)
        return -1;
    *out = x;
    return 0;
}

/* Split a list of words separated by spaces or commas; returns the count,
 * or -1 when there are more than max or a word is too long. */
static int split_words(const char *s, char *words, size_t width, int max)
{
    int n = 0;
    while (*s) {
        s += strspn(s, " ,\t");
        size_t len = strcspn(s, " ,\t");
        if (!len)
            break;
        if (n == max || len >= width)
            return -1;
        memcpy(words + (size_t)n * width, s, len);
        words[(size_t)n * width + len] = '\0';
        n++;
        s += len;
    }
    return n;
}

static int valid_name(const char *s)
{
    if (!*s)
        return 0;
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') || *s == '_'))
            return 0;
    return 1;
}

static imd_status value_of(imd_ini *ini, int k, const char *value, const double *v, void *user)
{
    (void)v;
    parse_ctx *ctx = user;
    imd_layout *L = ctx->layout;
    char key[96];
    snprintf(key, sizeof key, "%s.%s", ini->section, ini->name);
    char words[IMD_MAX_CHANNELS][IMD_NAME_MAX];
    char ranges[IMD_MAX_RANGES][48];
    long x;

    if (k == L_RAM || k == L_DATA || k == L_FAULT_REGION) {
        imd_range r;
        if (imd_parse_range(value, &r) != 0)
            return fail(ini, "%s: '%s' is not an address range FIRST-LAST", key, value);
        if (r.last > IMD_ADDR_MAX)
            return fail(ini, "%s: '%s': a listing's addresses have at most 8 hex digits", key,
                        value);
        if (r.last - r.first >= IMD_RAM_MAX)
            return fail(ini, "%s: '%s' spans more than 64 MiB: no recorder's memory does (the "
                        "limit is in docs/formats.md)", key, value);
        *(k == L_RAM ? &L->ram : k == L_DATA ? &L->data : &L->fault_region) = r;
    } else if (k == L_RESERVED) {
        int n = split_words(value, ranges[0], sizeof ranges[0], IMD_MAX_RANGES);
        if (n < 0)
            return fail(ini, "%s: more than 32 ranges, or a range too long%s", key, "");
        L->nreserved = 0;
        for (int i = 0; i < n; i++)
            if (imd_parse_range(ranges[i], &L->reserved[L->nreserved++]) != 0)
                return fail(ini, "%s: '%s' is not an address range FIRST-LAST", key, ranges[i]);
    } else if (k == L_RATE) {
        /* a plain decimal, as every number of a configuration (docs/formats.md) */
        if (imd_num_read(value, &L->rate_hz) != IMD_NUM_OK ||
            !(L->rate_hz > 0 && L->rate_hz < 1e9))
            return fail(ini, "%s: '%s' is not a positive rate in Hz", key, value);
    } else if (k == L_BITS) {
        if (parse_long(value, 12, 12, &x) != 0)
            return fail(ini, "%s: '%s': the packing is defined for 12-bit codes only", key, value);
        L->adc_bits = (int)x;
    } else if (k == L_CHANNELS) {
        int n = split_words(value, L->channel[0], IMD_NAME_MAX, IMD_MAX_CHANNELS);
        if (n <= 0)
            return fail(ini, "%s: give 1 to 16 channel names of at most 15 characters%s", key, "");
        for (int i = 0; i < n; i++) {
            if (!valid_name(L->channel[i]))
                return fail(ini, "%s: '%s' is not a name of a-z, 0-9 and _", key, L->channel[i]);
            for (int j = 0; j < i; j++)
                if (strcmp(L->channel[i], L->channel[j]) == 0)
                    return fail(ini, "%s: channel '%s' is named twice", key, L->channel[i]);
        }
        L->nchannels = n;
    } else if (k == L_MUX) {
        int n = split_words(value, words[0], IMD_NAME_MAX, IMD_MAX_CHANNELS);
        if (n <= 0)
            return fail(ini, "%s: '%s' is not a list of multiplexer numbers", key, value);
        for (int i = 0; i < n; i++) {
            if (parse_long(words[i], 0, 255, &x) != 0)
                return fail(ini, "%s: '%s' is not a multiplexer number 0-255", key, words[i]);
            L->mux[i] = (int)x;
        }
        ctx->nmux = n; /* checked against the channels at the end */
    } else if (k == L_FAULT_CHANNELS) {
        int n = split_words(value, words[0], IMD_NAME_MAX, IMD_MAX_CHANNELS);
        if (n < 0)
            return fail(ini, "%s: '%s' is not a list of channel names", key, value);
        if (!imd_ini_given(ini, L_CHANNELS))
            return fail(ini, "%s: give [scan] channels before [fault] channels%s", key, "");
        for (int i = 0; i < n; i++) {
            int c = imd_layout_channel(L, words[i]);
            if (c < 0)
                return fail(ini, "%s: '%s' is not one of the scanned channels", key, words[i]);
            L->fault_channel[c] = 1;
        }
    } else { /* L_THRESHOLD, L_ADDED */
        if (parse_long(value, 1, IMD_CODE_MAX, &x) != 0)
            return fail(ini, "%s: '%s' is not a count 1-" IMD_CODE_MAX_TEXT, key, value);
        *(k == L_THRESHOLD ? &L->fault_threshold : &L->fault_added) = (int)x;
    }
    return IMD_OK;
}

static int by_first(const void *a, const void *b)
{
    const imd_range *x = a, *y = b;
    return x->first < y->first ? -1 : x->first > y->first;
}

static imd_status check(imd_layout *L, const parse_ctx *ctx, const char *path, imd_err *err)
{
    int nmux = ctx->nmux;
    if (nmux != L->nchannels)
        return imd_err_set(err, IMD_EINPUT, path, 0,
                           "[scan] mux lists %d numbers for %d channels", nmux, L->nchannels);
    return imd_layout_check(L, path, err);
}

imd_status imd_layout_check(imd_layout *L, const char *path, imd_err *err)
{
    if (L->data.first < L->ram.first || L->data.last > L->ram.last)
        return imd_err_set(err, IMD_EINPUT, path, 0, "[memory] data lies outside ram");
    qsort(L->reserved, (size_t)L->nreserved, sizeof L->reserved[0], by_first);
    for (int i = 0; i < L->nreserved; i++) {
        if (L->reserved[i].first < L->data.first || L->reserved[i].last > L->data.last)
            return imd_err_set(err, IMD_EINPUT, path, 0,
                               "[memory] reserved 0x%llX-0x%llX lies outside data",
                               (unsigned long long)L->reserved[i].first,
                               (unsigned long long)L->reserved[i].last);
        if (i && L->reserved[i].first <= L->reserved[i - 1].last)
            return imd_err_set(err, IMD_EINPUT, path, 0, "[memory] reserved ranges overlap");
    }
    if (L->fault_region.last > L->ram.last || L->fault_region.first < L->ram.first)
        return imd_err_set(err, IMD_EINPUT, path, 0, "[fault] region lies outside ram");
    imd_frame_geometry g = imd_frame_geometry_of(L);
    if (g.frames == 0)
        return imd_err_set(err, IMD_EINPUT, path, 0,
                           "%llu data bytes outside the reserved regions hold no whole "
                           "frame of %d channels: this is no recorder",
                           (unsigned long long)g.data_bytes, L->nchannels);
    return IMD_OK;
}

imd_status imd_layout_read(imd_layout *layout, const char *path, imd_err *err)
{
    IMD_ERR_NONNULL(err);
    memset(layout, 0, sizeof *layout);
    /* a device (/dev/zero, /dev/urandom) is no layout and would be read for ever */
    struct stat st;
    if (stat(path, &st) == 0 && (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)))
        return imd_err_set(err, IMD_EINPUT, path, 0, "a device, not a layout file");
    parse_ctx ctx = {.layout = layout};
    imd_status s = imd_ini_read(path, "layout", layout_keys, L_N, value_of, &ctx, err);
    return s ? s : check(layout, &ctx, path, err);
}

int imd_layout_channel(const imd_layout *layout, const char *name)
{
    for (int i = 0; i < layout->nchannels; i++)
        if (strcmp(layout->channel[i], name) == 0)
            return i;
    return -1;
}

int imd_layout_reserved(const imd_layout *layout, uint64_t addr)
{
    for (int i = 0; i < layout->nreserved; i++)
        if (addr >= layout->reserved[i].first && addr <= layout->reserved[i].last)
            return 1;
    return 0;
}

uint64_t imd_layout_data_bytes(const imd_layout *layout)
{
    uint64_t n = layout->data.last - layout->data.first + 1;
    for (int i = 0; i < layout->nreserved; i++)
        n -= layout->reserved[i].last - layout->reserved[i].first + 1;
    return n;
}

int imd_data_next(const imd_layout *L, imd_data_walk *w, uint64_t *addr)
{
    if (!w->started) {
        w->started = 1;
        w->addr = L->data.first;
    }
    while (w->addr <= L->data.last && w->addr >= L->data.first) {
        uint64_t a = w->addr++;
        while (w->next_reserved < L->nreserved && L->reserved[w->next_reserved].last < a)
            w->next_reserved++;
        if (w->next_reserved < L->nreserved && L->reserved[w->next_reserved].first <= a) {
            w->addr = L->reserved[w->next_reserved].last + 1;
            continue;
        }
        *addr = a;
        return 1;
    }
    return 0;
}

int imd_data_run(const imd_layout *L, imd_data_walk *w, uint64_t *first, uint64_t *last)
{
    if (!imd_data_next(L, w, first))
        return 0;
    /* the run ends before the next reserved region, or at the end of the data */
    *last = L->data.last;
    if (w->next_reserved < L->nreserved && L->reserved[w->next_reserved].first - 1 < *last)
        *last = L->reserved[w->next_reserved].first - 1;
    w->addr = *last + 1; /* addresses have at most 8 hex digits: no overflow */
    return 1;
}
