#include "imd_tape.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

/* ---- one line --------------------------------------------------------------------------- */

/* 0x10 | the value of a hex digit, 0 for a character that is not one (the
 * 0x10 survives an AND of any number of digits, and only of digits) */
static const unsigned char hex_bits[256] = {
    ['0'] = 0x10, ['1'] = 0x11, ['2'] = 0x12, ['3'] = 0x13, ['4'] = 0x14, ['5'] = 0x15,
    ['6'] = 0x16, ['7'] = 0x17, ['8'] = 0x18, ['9'] = 0x19, ['A'] = 0x1A, ['B'] = 0x1B,
    ['C'] = 0x1C, ['D'] = 0x1D, ['E'] = 0x1E, ['F'] = 0x1F, ['a'] = 0x1A, ['b'] = 0x1B,
    ['c'] = 0x1C, ['d'] = 0x1D, ['e'] = 0x1E, ['f'] = 0x1F};

static inline int hex_value(char c)
{
    unsigned v = hex_bits[(unsigned char)c];
    return v ? (int)(v & 15) : -1;
}

static inline int is_space(char c)
{
    return c == ' ' || c == '\t';
}

/* nb bytes "XX XX ... XX" (single spaces) at f into bytes: 1, or 0 when
 * the field breaks that form (bytes then holds anything).  Inlined with nb
 * constant, the loop unrolls. */
static inline __attribute__((always_inline)) int hex_bytes(const char *f, int nb, uint8_t *bytes)
{
    unsigned digits = 0x10, seps = 0;
#pragma GCC unroll 16
    for (int k = 0; k < nb; k++) {
        unsigned hi = hex_bits[(unsigned char)f[3 * k]], lo = hex_bits[(unsigned char)f[3 * k + 1]];
        digits &= hi & lo;
        bytes[k] = (uint8_t)(hi << 4 | (lo & 15)); /* used only when both are digits */
        if (k + 1 < nb)
            seps |= (unsigned char)f[3 * k + 2] ^ ' ';
    }
    return digits && !seps;
}

static imd_line_kind damaged(imd_line *out, const char *fmt, long a, long b)
{
    snprintf(out->why, sizeof out->why, fmt, a, b);
    return IMD_LINE_DAMAGED;
}

imd_line_kind imd_tape_parse_line(const char *s, size_t n, const imd_range *ram, imd_line *out)
{
    size_t p = 0;
    out->nbytes = 0;
    out->addr = 0;
    out->why[0] = '\0';
    while (p < n && is_space(s[p]))
        p++;
    if (p == n)
        return IMD_LINE_BLANK;
    if (s[p] == '>')
        return IMD_LINE_PROMPT;

    /* ADDR: 3 to 8 hex digits */
    size_t start = p;
    uint64_t addr = 0;
    while (p < n && hex_value(s[p]) >= 0)
        addr = addr << 4 | (uint64_t)hex_value(s[p++]);
    size_t digits = p - start;
    if (digits < 3 || digits > 8 || p == n)
        return IMD_LINE_NOISE;

    /* SEP: spaces, or ':' with optional spaces around it */
    size_t sep = p;
    while (p < n && is_space(s[p]))
        p++;
    if (p < n && s[p] == ':') {
        p++;
        while (p < n && is_space(s[p]))
            p++;
    }
    if (p == sep || p == n || hex_value(s[p]) < 0)
        return IMD_LINE_NOISE;

    /* From here the line is data, or damaged data. */
    out->addr = addr;
    while (n > p && is_space(s[n - 1]))
        n--;
    if (n - p == 47) {
        /* the commonest case, 16 bytes separated by single spaces: a loop of
         * constant count, unrolled, checked without branches */
        if (hex_bytes(s + p, 16, out->bytes)) {
            out->nbytes = 16;
            p = n;
        }
    } else if ((n - p + 1) % 3 == 0 && (n - p + 1) / 3 <= 16) {
        int nb = (int)((n - p + 1) / 3);
        if (hex_bytes(s + p, nb, out->bytes)) {
            out->nbytes = nb;
            p = n;
        }
    }
    while (p < n) {
        /* the common case first: two hex digits, then a space or the end */
        int hi = hex_value(s[p]), lo = p + 1 < n ? hex_value(s[p + 1]) : -1;
        if (hi >= 0 && lo >= 0 && (p + 2 == n || is_space(s[p + 2])) && out->nbytes < 16) {
            out->bytes[out->nbytes++] = (uint8_t)(hi << 4 | lo);
            p += 2;
            while (p < n && is_space(s[p]))
                p++;
            continue;
        }
        size_t field = p;
        while (p < n && !is_space(s[p])) {
            if (hex_value(s[p]) < 0) {
                snprintf(out->why, sizeof out->why, "byte %d: '%c' is not a hex digit",
                         out->nbytes + 1, s[p]);
                return IMD_LINE_DAMAGED;
            }
            p++;
        }
        if (p - field != 2)
            return damaged(out, "byte %ld has %ld hex digits, not 2", out->nbytes + 1,
                           (long)(p - field));
        if (out->nbytes == 16)
            return damaged(out, "more than 16 bytes", 0, 0);
        out->bytes[out->nbytes++] =
            (uint8_t)((hex_bits[(unsigned char)s[field]] & 15) << 4 |
                      (hex_bits[(unsigned char)s[field + 1]] & 15)); /* both digits: checked */
        while (p < n && is_space(s[p]))
            p++;
    }
    if (addr < ram->first || addr + (uint64_t)out->nbytes - 1 > ram->last) {
        snprintf(out->why, sizeof out->why, "address 0x%llX lies outside the memory",
                 (unsigned long long)addr);
        return IMD_LINE_DAMAGED;
    }
    return IMD_LINE_DATA;
}

/* ---- the listing ------------------------------------------------------------------------ */

/* calloc, and for a large block a hint that the kernel back it with huge
 * pages: a memory of tens of MiB is otherwise tens of thousands of page
 * faults, a third of a large decode's time */
static void *big_calloc(size_t n)
{
    void *p = calloc(n, 1);
#ifdef MADV_HUGEPAGE
    if (p && n >= (4u << 20)) {
        uintptr_t a = ((uintptr_t)p + 4095) & ~(uintptr_t)4095, e = ((uintptr_t)p + n) & ~(uintptr_t)4095;
        if (e > a)
            madvise((void *)a, e - a, MADV_HUGEPAGE); /* a hint: its failure changes nothing */
    }
#endif
    return p;
}

static int bit_get(const uint8_t *set, uint64_t i)
{
    return set[i >> 3] >> (i & 7) & 1;
}

static void bit_set(uint8_t *set, uint64_t i)
{
    set[i >> 3] |= (uint8_t)(1u << (i & 7));
}

imd_status imd_tape_init(imd_tape *tape, const imd_layout *layout, imd_err *err)
{
    memset(tape, 0, sizeof *tape);
    tape->layout = layout;
    tape->size = layout->ram.last - layout->ram.first + 1;
    tape->max_bytes = IMD_TAPE_SLACK_BYTES + IMD_TAPE_BYTES_PER_BYTE * tape->size;
    /* calloc'd pages that are never written are never touched: a large memory
     * with a short listing costs little */
    tape->rewritten = calloc(tape->size / 8 + 1, 1);
    if (!tape->rewritten)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory for a %llu-byte memory",
                           (unsigned long long)tape->size);
    return IMD_OK;
}

void imd_tape_free(imd_tape *tape)
{
    for (int d = 0; d < tape->ndumps; d++) {
        free(tape->value[d]);
        free(tape->known[d]);
    }
    free(tape->value);
    free(tape->known);
    free(tape->rewritten);
    free(tape->damaged);
    free(tape->title);
    memset(tape, 0, sizeof *tape);
}

static imd_status new_dump(imd_tape *t, imd_err *err)
{
    if (t->ndumps == t->dumps_cap) {
        int cap = t->dumps_cap ? 2 * t->dumps_cap : 4;
        uint8_t **v = realloc(t->value, (size_t)cap * sizeof *v);
        if (v)
            t->value = v;
        uint8_t **k = realloc(t->known, (size_t)cap * sizeof *k);
        if (k)
            t->known = k;
        if (!v || !k)
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        t->dumps_cap = cap;
    }
    uint8_t *value = big_calloc(t->size);
    uint8_t *known = calloc(t->size / 8 + 1, 1);
    if (!value || !known) {
        free(value);
        free(known);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory for dump %d", t->ndumps + 1);
    }
    t->value[t->ndumps] = value;
    t->known[t->ndumps] = known;
    t->ndumps++;
    t->new_dump_pending = 0;
    return IMD_OK;
}

int imd_tape_is_title(const char *s, size_t n)
{
    if (n > IMD_TAPE_LINE_MAX)
        return 0; /* the slow path keeps no more of a line: no title is kept in part */
    /* leader is runs of R, X and punctuation; a title has some other letter or a digit */
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if ((c >= '0' && c <= '9') || ((c >= 'A' && c <= 'Z') && c != 'R' && c != 'X') ||
            (c >= 'a' && c <= 'z'))
            return 1;
    }
    return 0;
}

static imd_status end_line(imd_tape *t, const char *text, size_t len, imd_err *err)
{
    t->lines++;
    imd_line line;
    imd_line_kind kind = imd_tape_parse_line(text, len, &t->layout->ram, &line);
    if (t->overlong && kind == IMD_LINE_DATA)
        kind = IMD_LINE_DAMAGED, snprintf(line.why, sizeof line.why, "line too long");
    switch (kind) {
    case IMD_LINE_BLANK:
        t->blank_lines++;
        t->noise_lines++;
        break;
    case IMD_LINE_PROMPT:
        t->prompt_lines++;
        t->noise_lines++;
        t->new_dump_pending = 1;
        break;
    case IMD_LINE_NOISE:
        t->noise_lines++;
        if (!t->title && t->ndumps == 0 && !t->overlong && imd_tape_is_title(text, len)) {
            size_t b = 0, e = len;
            while (b < e && is_space(text[b]))
                b++;
            while (e > b && is_space(text[e - 1]))
                e--;
            if (!(t->title = malloc(e - b + 1)))
                return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
            memcpy(t->title, text + b, e - b);
            t->title[e - b] = '\0';
        }
        break;
    case IMD_LINE_DAMAGED:
        if (t->ndamaged >= IMD_TAPE_DAMAGED_KEPT) { /* counted, not kept */
            t->ndamaged++;
            break;
        }
        if (t->ndamaged == t->damaged_cap) {
            size_t cap = t->damaged_cap ? 2 * t->damaged_cap : 16;
            imd_damaged *d = realloc(t->damaged, cap * sizeof *d);
            if (!d)
                return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
            t->damaged = d;
            t->damaged_cap = cap;
        }
        t->damaged[t->ndamaged].line = t->lines;
        snprintf(t->damaged[t->ndamaged].why, sizeof t->damaged[0].why, "%s", line.why);
        t->ndamaged++;
        break;
    case IMD_LINE_DATA: {
        t->data_lines++;
        /* a new dump begins at a command echo, or where the address does not climb */
        if (t->ndumps == 0 || t->new_dump_pending || line.addr <= t->prev_addr) {
            if (t->ndumps == IMD_TAPE_MAX_DUMPS)
                return imd_err_set(err, IMD_EINPUT, NULL, t->lines,
                                   "a dump more than %d: no listing of one recorder has so "
                                   "many (a new dump begins where the address does not climb)",
                                   IMD_TAPE_MAX_DUMPS);
            imd_status s = new_dump(t, err);
            if (s)
                return s;
        }
        t->prev_addr = line.addr;
        int d = t->ndumps - 1;
        uint64_t at = line.addr - t->layout->ram.first;
        if (line.nbytes == 16 && (at & 7) == 0 && !t->known[d][at >> 3] &&
            !t->known[d][(at >> 3) + 1]) { /* the common case: a whole new line */
            memcpy(t->value[d] + at, line.bytes, 16);
            t->known[d][at >> 3] = t->known[d][(at >> 3) + 1] = 0xFF;
            break;
        }
        for (int i = 0; i < line.nbytes; i++, at++) {
            if (bit_get(t->known[d], at) && t->value[d][at] != line.bytes[i])
                bit_set(t->rewritten, at);
            t->value[d][at] = line.bytes[i];
            bit_set(t->known[d], at);
        }
        break;
    }
    }
    return IMD_OK;
}

/* ---- the fast path: whole clean lines, eight bytes at a time ---------------------------- */

static const uint64_t ones = 0x0101010101010101ULL, highs = 0x8080808080808080ULL,
                      lows = 0x7F7F7F7F7F7F7F7FULL;

/* the high bit of each byte of x (7-bit bytes) that equals c, exactly */
static inline uint64_t bytes_equal(uint64_t x, unsigned char c)
{
    uint64_t v = x ^ (ones * c);
    return ~(((v & lows) + lows) | v | lows);
}

/* The first line end (LF or CR, after the parity bit is masked) in [p, e),
 * or e. */
static const unsigned char *find_eol(const unsigned char *p, const unsigned char *e)
{
    for (; e - p >= 8; p += 8) {
        uint64_t x;
        memcpy(&x, p, 8);
        x &= lows;
        uint64_t hit = bytes_equal(x, '\n') | bytes_equal(x, '\r');
        if (hit)
            return p + (__builtin_ctzll(hit) >> 3); /* little-endian: the lowest byte first */
    }
    for (; p < e; p++)
        if ((*p & 0x7F) == '\n' || (*p & 0x7F) == '\r')
            return p;
    return e;
}

/* 1 when every byte of [p, e) is printable ASCII (0x20-0x7E), no parity bit */
static int all_plain(const unsigned char *p, const unsigned char *e)
{
    uint64_t bad = 0;
    for (; e - p >= 8; p += 8) {
        uint64_t x;
        memcpy(&x, p, 8);
        bad |= ((x - ones * 0x20) & ~x) | ((x + ones * (127 - 0x7E)) | x);
    }
    bad &= highs;
    for (; p < e; p++)
        bad |= (unsigned)(*p - 0x20) >= 0x5F;
    return bad == 0;
}

/* 1 when every byte of [p, e), its parity bit masked, is printable ASCII
 * (0x20-0x7E: no fill, no control character); *parity is set when a byte
 * had its high bit set.  Eight at a time, with the exact byte-wise
 * comparisons of "Bit Twiddling Hacks" (hasless(x, 0x20), hasmore(x, 0x7E)). */
static int all_printable(const unsigned char *p, const unsigned char *e, int *parity)
{
    uint64_t bad = 0, high = 0;
    for (; e - p >= 8; p += 8) {
        uint64_t x;
        memcpy(&x, p, 8);
        high |= x;
        x &= lows;
        bad |= ((x - ones * 0x20) & ~x) | (x + ones * (127 - 0x7E));
    }
    bad &= highs;
    for (; p < e; p++) {
        high |= *p;
        bad |= (unsigned)((*p & 0x7F) - 0x20) >= 0x5F;
    }
    *parity = (high & highs) != 0;
    return bad == 0;
}

/* The fast path: a clean line wholly in [p, end) is parsed in place (or, when
 * the terminal kept a parity bit, from a masked copy); the bytes it took, or
 * 0 to leave this line to the byte-at-a-time path. */
static size_t fast_line(imd_tape *t, const unsigned char *p, const unsigned char *end,
                        imd_status *s, imd_err *err)
{
    size_t window = (size_t)(end - p) < sizeof t->buf + 2 ? (size_t)(end - p) : sizeof t->buf + 2;
    /* after a lone CR the next line most likely ends with one too: no LF to look for */
    const unsigned char *e = t->after_cr ? NULL : memchr(p, '\n', window), *next;
    if (e && all_plain(p, e - (e > p && e[-1] == '\r'))) {
        /* the commonest lines: LF or CR LF after printable ASCII (memchr is
         * faster than the search below; a CR or a parity bit before the LF
         * fails the check) */
        int crlf = e > p && e[-1] == '\r';
        if (e == p && t->after_cr) {
            t->after_cr = 0; /* the LF of a CR LF whose CR ended the last chunk or line */
        } else {
            t->after_cr = 0;
            *s = end_line(t, (const char *)p, (size_t)(e - p - crlf), err);
        }
        return (size_t)(e + 1 - p);
    }
    e = find_eol(p, p + window);
    if (e == p + window)
        return 0; /* no line end in sight: long, or cut by the chunk */
    if ((*e & 0x7F) == '\r') {
        if (e + 1 == end)
            return 0; /* is an LF next?  the next chunk says */
        next = e + 1 + ((e[1] & 0x7F) == '\n');
    } else {
        next = e + 1;
    }
    int parity;
    if (!all_printable(p, e, &parity))
        return 0;
    const char *text = (const char *)p;
    char masked[sizeof t->buf + 2];
    if (parity) {
        for (size_t i = 0; i < (size_t)(e - p); i++)
            masked[i] = (char)(p[i] & 0x7F);
        text = masked;
    }
    int lone_cr = (*e & 0x7F) == '\r' && next == e + 1;
    if (e == p && (*e & 0x7F) == '\n' && t->after_cr) {
        t->after_cr = 0; /* the LF of a CR LF whose CR ended the last chunk or line */
    } else {
        t->after_cr = lone_cr; /* an LF may still follow, after fill */
        *s = end_line(t, text, (size_t)(e - p), err);
    }
    return (size_t)(next - p);
}

imd_status imd_tape_feed(imd_tape *t, const void *data, size_t n, imd_err *err)
{
    const unsigned char *p = data, *end = p + n;
    imd_status s = IMD_OK;
    t->bytes_read += n;
    if (t->bytes_read > t->max_bytes)
        return imd_err_set(err, IMD_EINPUT, NULL, 0,
                           "more than %llu bytes: longer than %d dumps of a %llu-byte memory "
                           "can be (the limits are in docs/formats.md)",
                           (unsigned long long)t->max_bytes, IMD_TAPE_MAX_DUMPS,
                           (unsigned long long)t->size);
    while (p < end) {
        if (t->len == 0 && !t->overlong) {
            /* fill before a line (the NUL after the monitor's CR LF) is skipped
             * here: fill is ignored wherever it stands */
            while (p < end && ((*p & 0x7F) == 0 || (*p & 0x7F) == 0x7F))
                p++;
            if (p == end)
                break;
            size_t took = fast_line(t, p, end, &s, err);
            if (s != IMD_OK)
                return s;
            if (took) {
                p += took;
                continue;
            }
        }
        /* the slow path, a byte at a time, into the line buffer */
        unsigned char c = *p++ & 0x7F; /* the terminal's parity bit */
        if (c == '\r') {
            if ((s = end_line(t, t->buf, t->len, err)) != IMD_OK)
                return s;
            t->len = 0;
            t->overlong = 0;
            t->after_cr = 1;
        } else if (c == '\n') {
            if (t->after_cr) { /* the LF of a CR LF */
                t->after_cr = 0;
                continue;
            }
            if ((s = end_line(t, t->buf, t->len, err)) != IMD_OK)
                return s;
            t->len = 0;
            t->overlong = 0;
        } else if (c != 0 && c != 0x7F) {
            /* NUL and DEL are tape fill, ignored wherever they stand; any other
             * character is part of the line (a tab is a space; another control
             * character makes a data line damaged) */
            t->after_cr = 0;
            if (t->len < sizeof t->buf)
                t->buf[t->len++] = (char)c;
            else
                t->overlong = 1;
        }
    }
    return IMD_OK;
}

imd_status imd_tape_finish(imd_tape *t, imd_err *err)
{
    if (!t->len && !t->overlong)
        return IMD_OK;
    imd_status s = end_line(t, t->buf, t->len, err);
    t->len = 0;
    t->overlong = 0;
    return s;
}

/* ---- reconciliation --------------------------------------------------------------------- */

static int range_add(imd_range_list *list, uint64_t addr)
{
    list->total++;
    if (list->n && list->r[list->n - 1].last + 1 == addr) {
        list->r[list->n - 1].last = addr;
        return 0;
    }
    if (list->n == list->cap) {
        size_t cap = list->cap ? 2 * list->cap : 16;
        imd_range *r = realloc(list->r, cap * sizeof *r);
        if (!r)
            return -1;
        list->r = r;
        list->cap = cap;
    }
    list->r[list->n++] = (imd_range){addr, addr};
    return 0;
}

void imd_image_free(imd_image *image)
{
    free(image->value_owned);
    free(image->state);
    free(image->missing.r);
    free(image->suspect.r);
    free(image->voted.r);
    memset(image, 0, sizeof *image);
}

/* One address, any number of dumps: returns the state, fills *value. */
static int reconcile_byte(const imd_tape *t, uint64_t at, uint8_t *value)
{
    uint8_t vals[16];
    int votes[16], nvals = 0, nknown = 0, first_value = -1;
    for (int d = 0; d < t->ndumps; d++) {
        if (!bit_get(t->known[d], at))
            continue;
        uint8_t v = t->value[d][at];
        if (first_value < 0)
            first_value = v;
        nknown++;
        int k = 0;
        while (k < nvals && vals[k] != v)
            k++;
        if (k == nvals) {
            if (nvals == 16)
                continue; /* more distinct values than can win a majority anyway */
            vals[nvals] = v;
            votes[nvals++] = 0;
        }
        votes[k]++;
    }
    *value = (uint8_t)(first_value < 0 ? 0 : first_value);
    if (nknown == 0)
        return IMD_BYTE_MISSING;
    if (nvals == 1)
        return bit_get(t->rewritten, at) ? IMD_BYTE_SUSPECT : IMD_BYTE_OK;
    int best = 0;
    for (int k = 1; k < nvals; k++)
        if (votes[k] > votes[best])
            best = k;
    if (nknown >= 3 && 2 * votes[best] > nknown) {
        *value = vals[best];
        return IMD_BYTE_VOTED;
    }
    return IMD_BYTE_SUSPECT;
}

/* 8 addresses at a time, from `at` (a multiple of 8): 1 when every dump
 * shows all 8, none rewrote them, and all dumps agree. */
static int block_clean(const imd_tape *t, uint64_t at)
{
    if (t->rewritten[at >> 3])
        return 0;
    for (int d = 0; d < t->ndumps; d++)
        if (t->known[d][at >> 3] != 0xFF ||
            (d && memcmp(t->value[d] + at, t->value[0] + at, 8) != 0))
            return 0;
    return 1;
}

imd_status imd_tape_reconcile(imd_tape *t, imd_image *img, imd_err *err)
{
    const imd_layout *L = t->layout;
    memset(img, 0, sizeof *img);
    img->first = L->data.first;
    img->size = L->data.last - L->data.first + 1;
    /* the first dump's memory holds the values: a byte reconciled is written where it
     * was read, after every dump's value of it was */
    if (t->ndumps)
        img->value = t->value[0] + (L->data.first - L->ram.first);
    else
        img->value = img->value_owned = calloc(img->size, 1);
    if (!img->value) {
        imd_image_free(img);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    imd_data_walk walk = {0};
    uint64_t first, last;
    while (imd_data_run(L, &walk, &first, &last)) {
        for (uint64_t addr = first; addr <= last;) {
            uint64_t at = addr - L->ram.first, i = addr - img->first;
            if (t->ndumps && (at & 7) == 0 && addr + 7 <= last && block_clean(t, at)) {
                addr += 8; /* the first dump's bytes are the values already */
                continue;
            }
            int state = reconcile_byte(t, at, &img->value[i]);
            if (state != IMD_BYTE_OK) {
                if (!img->state && !(img->state = calloc(img->size, 1))) { /* all OK */
                    imd_image_free(img);
                    return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
                }
                img->state[i] = (uint8_t)state;
            }
            imd_range_list *list = state == IMD_BYTE_MISSING   ? &img->missing
                                   : state == IMD_BYTE_SUSPECT ? &img->suspect
                                   : state == IMD_BYTE_VOTED   ? &img->voted
                                                               : NULL;
            if (list && range_add(list, addr) != 0) {
                imd_image_free(img);
                return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
            }
            addr++;
        }
    }
    return IMD_OK;
}

void imd_range_list_format(const imd_range_list *list, imd_buf *b, size_t max)
{
    for (size_t i = 0; i < list->n; i++) {
        imd_buf_sep(b, " ");
        if (i == max) {
            imd_buf_printf(b, "and %zu more", list->n - max);
            return;
        }
        if (list->r[i].first == list->r[i].last)
            imd_buf_printf(b, "0x%04llX", (unsigned long long)list->r[i].first);
        else
            imd_buf_printf(b, "0x%04llX-0x%04llX", (unsigned long long)list->r[i].first,
                           (unsigned long long)list->r[i].last);
    }
}
