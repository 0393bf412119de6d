#include "imd_layout.h"

#include "imd_frames.h"
#include "imd_ini.h"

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

/* The parse state; imd_ini_parse keeps `line` at the line being handled. */
typedef struct parse_ctx {
    imd_layout *layout;
    const char *path;
    long line;
    imd_err *err;
    int failed;
    unsigned seen; /* bit per required key */
    int nmux;
} parse_ctx;

enum {
    SEEN_RAM = 1 << 0, SEEN_DATA = 1 << 1, SEEN_RATE = 1 << 2, SEEN_BITS = 1 << 3,
    SEEN_CHANNELS = 1 << 4, SEEN_MUX = 1 << 5, SEEN_FAULT_REGION = 1 << 6,
    SEEN_FAULT_CHANNELS = 1 << 7, SEEN_THRESHOLD = 1 << 8, SEEN_ADDED = 1 << 9,
    SEEN_RESERVED = 1 << 10
};


static int fail(parse_ctx *ctx, const char *fmt, const char *a, const char *b)
{
    if (!ctx->failed) {
        char msg[IMD_ERR_MSG], qa[100], qb[100];
        snprintf(qa, sizeof qa, "%s", a); /* a value of any length: quote its start */
        snprintf(qb, sizeof qb, "%s", b);
        snprintf(msg, sizeof msg, fmt, qa, qb);
        imd_err_set(ctx->err, IMD_EINPUT, ctx->path, ctx->line, "%s", msg);
        ctx->failed = 1;
    }
    return 0;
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

static int handle(void *user, const char *section, const char *name, const char *value)
{
    parse_ctx *ctx = user;
    imd_layout *L = ctx->layout;
    if (ctx->failed)
        return 0;
    char key[96];
    snprintf(key, sizeof key, "%s.%s", section, name);
    unsigned bit = 0;
    char words[IMD_MAX_CHANNELS][IMD_NAME_MAX];
    char ranges[IMD_MAX_RANGES][48];
    long x;

    if (strcmp(key, "memory.ram") == 0 || strcmp(key, "memory.data") == 0 ||
        strcmp(key, "fault.region") == 0) {
        imd_range r;
        if (imd_parse_range(value, &r) != 0)
            return fail(ctx, "%s: '%s' is not an address range FIRST-LAST", key, value);
        if (r.last > IMD_ADDR_MAX)
            return fail(ctx, "%s: '%s': a listing's addresses have at most 8 hex digits", key,
                        value);
        if (r.last - r.first >= IMD_RAM_MAX)
            return fail(ctx, "%s: '%s' spans more than 64 MiB: no recorder's memory does (the "
                        "limit is in docs/formats.md)", key, value);
        if (key[0] == 'f') {
            L->fault_region = r;
            bit = SEEN_FAULT_REGION;
        } else if (key[7] == 'r') {
            L->ram = r;
            bit = SEEN_RAM;
        } else {
            L->data = r;
            bit = SEEN_DATA;
        }
    } else if (strcmp(key, "memory.reserved") == 0) {
        int n = split_words(value, ranges[0], sizeof ranges[0], IMD_MAX_RANGES);
        if (n < 0)
            return fail(ctx, "%s: more than 32 ranges, or a range too long%s", key, "");
        L->nreserved = 0;
        for (int i = 0; i < n; i++)
            if (imd_parse_range(ranges[i], &L->reserved[L->nreserved++]) != 0)
                return fail(ctx, "%s: '%s' is not an address range FIRST-LAST", key, ranges[i]);
        bit = SEEN_RESERVED;
    } else if (strcmp(key, "scan.rate_hz") == 0) {
        char *end;
        L->rate_hz = strtod(value, &end);
        if (end == value || *end || !(L->rate_hz > 0 && L->rate_hz < 1e9))
            return fail(ctx, "%s: '%s' is not a positive rate in Hz", key, value);
        bit = SEEN_RATE;
    } else if (strcmp(key, "scan.adc_bits") == 0) {
        if (parse_long(value, 12, 12, &x) != 0)
            return fail(ctx, "%s: '%s': the packing is defined for 12-bit codes only", key, value);
        L->adc_bits = (int)x;
        bit = SEEN_BITS;
    } else if (strcmp(key, "scan.channels") == 0) {
        int n = split_words(value, L->channel[0], IMD_NAME_MAX, IMD_MAX_CHANNELS);
        if (n <= 0)
            return fail(ctx, "%s: give 1 to 16 channel names of at most 15 characters%s", key, "");
        for (int i = 0; i < n; i++) {
            if (!valid_name(L->channel[i]))
                return fail(ctx, "%s: '%s' is not a name of a-z, 0-9 and _", key, L->channel[i]);
            for (int j = 0; j < i; j++)
                if (strcmp(L->channel[i], L->channel[j]) == 0)
                    return fail(ctx, "%s: channel '%s' is named twice", key, L->channel[i]);
        }
        L->nchannels = n;
        bit = SEEN_CHANNELS;
    } else if (strcmp(key, "scan.mux") == 0) {
        int n = split_words(value, words[0], IMD_NAME_MAX, IMD_MAX_CHANNELS);
        if (n <= 0)
            return fail(ctx, "%s: '%s' is not a list of multiplexer numbers", key, value);
        for (int i = 0; i < n; i++) {
            if (parse_long(words[i], 0, 255, &x) != 0)
                return fail(ctx, "%s: '%s' is not a multiplexer number 0-255", key, words[i]);
            L->mux[i] = (int)x;
        }
        ctx->nmux = n; /* checked against the channels at the end */
        bit = SEEN_MUX;
    } else if (strcmp(key, "fault.channels") == 0) {
        int n = split_words(value, words[0], IMD_NAME_MAX, IMD_MAX_CHANNELS);
        if (n < 0)
            return fail(ctx, "%s: '%s' is not a list of channel names", key, value);
        if (!(ctx->seen & SEEN_CHANNELS))
            return fail(ctx, "%s: give [scan] channels before [fault] channels%s", key, "");
        for (int i = 0; i < n; i++) {
            int c = imd_layout_channel(L, words[i]);
            if (c < 0)
                return fail(ctx, "%s: '%s' is not one of the scanned channels", key, words[i]);
            L->fault_channel[c] = 1;
        }
        bit = SEEN_FAULT_CHANNELS;
    } else if (strcmp(key, "fault.threshold_counts") == 0) {
        if (parse_long(value, 1, IMD_CODE_MAX, &x) != 0)
            return fail(ctx, "%s: '%s' is not a count 1-" IMD_CODE_MAX_TEXT, key, value);
        L->fault_threshold = (int)x;
        bit = SEEN_THRESHOLD;
    } else if (strcmp(key, "fault.added_counts") == 0) {
        if (parse_long(value, 1, IMD_CODE_MAX, &x) != 0)
            return fail(ctx, "%s: '%s' is not a count 1-" IMD_CODE_MAX_TEXT, key, value);
        L->fault_added = (int)x;
        bit = SEEN_ADDED;
    } else {
        return fail(ctx, "unknown key '%s'%s", key, "");
    }
    if (ctx->seen & bit)
        return fail(ctx, "%s is given twice%s", key, "");
    ctx->seen |= bit;
    return 1;
}

static int by_first(const void *a, const void *b)
{
    const imd_range *x = a, *y = b;
    return x->first < y->first ? -1 : x->first > y->first;
}

static imd_status check(imd_layout *L, const parse_ctx *ctx, imd_err *err)
{
    static const struct { unsigned bit; const char *key; } required[] = {
        {SEEN_RAM, "[memory] ram"}, {SEEN_DATA, "[memory] data"},
        {SEEN_RATE, "[scan] rate_hz"}, {SEEN_BITS, "[scan] adc_bits"},
        {SEEN_CHANNELS, "[scan] channels"}, {SEEN_MUX, "[scan] mux"},
        {SEEN_FAULT_REGION, "[fault] region"}, {SEEN_FAULT_CHANNELS, "[fault] channels"},
        {SEEN_THRESHOLD, "[fault] threshold_counts"}, {SEEN_ADDED, "[fault] added_counts"},
    };
    const char *path = ctx->path;
    for (size_t i = 0; i < sizeof required / sizeof required[0]; i++)
        if (!(ctx->seen & required[i].bit))
            return imd_err_set(err, IMD_EINPUT, path, 0, "missing key %s", required[i].key);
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
    parse_ctx ctx = {.layout = layout, .path = path, .err = err};
    int rc = imd_ini_parse(path, handle, &ctx, &ctx.line);
    if (rc < 0)
        return imd_err_set(err, IMD_EIO, path, 0, "cannot open layout: %s", strerror(errno));
    if (ctx.failed)
        return err->status;
    if (rc != 0)
        return imd_err_set(err, IMD_EINPUT, path, rc > 0 ? rc : 0,
                           rc > 0 ? "not a key = value line or [section]" : "cannot read");
    return check(layout, &ctx, err);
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
