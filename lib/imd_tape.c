#include "imd_tape.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- one line --------------------------------------------------------------------------- */

/* hex digit value + 1, 0 for a character that is not one */
static const unsigned char hex_plus_one[256] = {
    ['0'] = 1, ['1'] = 2, ['2'] = 3, ['3'] = 4, ['4'] = 5, ['5'] = 6, ['6'] = 7, ['7'] = 8,
    ['8'] = 9, ['9'] = 10, ['A'] = 11, ['B'] = 12, ['C'] = 13, ['D'] = 14, ['E'] = 15,
    ['F'] = 16, ['a'] = 11, ['b'] = 12, ['c'] = 13, ['d'] = 14, ['e'] = 15, ['f'] = 16};

static inline int hex_value(char c)
{
    return hex_plus_one[(unsigned char)c] - 1;
}

static inline int is_space(char c)
{
    return c == ' ' || c == '\t';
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
    if ((n - p + 1) % 3 == 0 && (n - p + 1) / 3 <= 16) {
        /* the common case: bytes separated by single spaces, checked without branches */
        int nb = (int)((n - p + 1) / 3), nonhex = 0, seps = 0;
        uint8_t bytes[16];
        for (int k = 0; k < nb; k++) {
            const char *f = s + p + 3 * k;
            int hi = hex_plus_one[(unsigned char)f[0]] - 1, lo = hex_plus_one[(unsigned char)f[1]] - 1;
            nonhex |= hi | lo; /* negative once any is not a hex digit */
            bytes[k] = (uint8_t)((hi & 15) << 4 | (lo & 15)); /* used only when both are digits */
        }
        for (int k = 0; k + 1 < nb; k++)
            seps |= s[p + 3 * k + 2] ^ ' ';
        int bad = nonhex < 0 || seps;
        if (!bad) {
            memcpy(out->bytes, bytes, (size_t)nb);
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
            (uint8_t)(hex_value(s[field]) << 4 | hex_value(s[field + 1]));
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
    uint8_t *value = calloc(t->size, 1);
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

static int is_title(const char *s, size_t n)
{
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
        if (!t->title[0] && t->ndumps == 0 && is_title(text, len)) {
            size_t b = 0, e = len;
            while (b < e && is_space(text[b]))
                b++;
            while (e > b && is_space(text[e - 1]))
                e--;
            snprintf(t->title, sizeof t->title, "%.*s", (int)(e - b), text + b);
        }
        break;
    case IMD_LINE_DAMAGED:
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

/* 1 when every byte of [p, e) is printable ASCII (0x20-0x7E): eight at a
 * time, with the exact byte-wise comparisons of "Bit Twiddling Hacks"
 * (hasless(x, 0x20) and hasmore(x, 0x7E)). */
static int all_printable(const unsigned char *p, const unsigned char *e)
{
    const uint64_t ones = 0x0101010101010101ULL, highs = 0x8080808080808080ULL;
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

imd_status imd_tape_feed(imd_tape *t, const void *data, size_t n, imd_err *err)
{
    const unsigned char *p = data, *end = p + n;
    imd_status s;
    while (p < end) {
        if (t->len == 0 && !t->overlong) {
            /* the fast path: a clean line (printable ASCII up to LF or CR LF) wholly
             * in this chunk is parsed in place.  Fill before it (the NUL after the
             * monitor's CR LF) is skipped here: fill is ignored wherever it stands. */
            while (p < end && (*p == 0 || *p == 0x7F))
                p++;
            if (p == end)
                break;
            const unsigned char *nl = memchr(p, '\n', (size_t)(end - p));
            if (nl) {
                const unsigned char *e = nl;
                int crlf = e > p && e[-1] == '\r';
                e -= crlf;
                if (all_printable(p, e)) {
                    if (e == p && !crlf && t->after_cr) {
                        t->after_cr = 0; /* the LF of a CR LF whose CR ended the last chunk */
                    } else {
                        t->after_cr = 0;
                        if ((s = end_line(t, (const char *)p, (size_t)(e - p), err)) != IMD_OK)
                            return s;
                    }
                    p = nl + 1;
                    continue;
                }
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
    free(image->value);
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

imd_status imd_tape_reconcile(const imd_tape *t, imd_image *img, imd_err *err)
{
    const imd_layout *L = t->layout;
    memset(img, 0, sizeof *img);
    img->first = L->data.first;
    img->size = L->data.last - L->data.first + 1;
    img->value = calloc(img->size, 1);
    img->state = malloc(img->size);
    if (!img->value || !img->state) {
        imd_image_free(img);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    memset(img->state, IMD_BYTE_OK, img->size); /* reserved bytes: never read */
    imd_data_walk walk = {0};
    uint64_t first, last;
    while (imd_data_run(L, &walk, &first, &last)) {
        for (uint64_t addr = first; addr <= last;) {
            uint64_t at = addr - L->ram.first, i = addr - img->first;
            if (t->ndumps && (at & 7) == 0 && addr + 7 <= last && block_clean(t, at)) {
                memcpy(img->value + i, t->value[0] + at, 8);
                addr += 8;
                continue;
            }
            int state = reconcile_byte(t, at, &img->value[i]);
            img->state[i] = (uint8_t)state;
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

void imd_range_list_format(const imd_range_list *list, char *buf, size_t size, size_t max)
{
    size_t used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < list->n && used + 1 < size; i++) {
        int w;
        if (i == max) {
            snprintf(buf + used, size - used, "%sand %zu more", used ? " " : "", list->n - max);
            return;
        }
        if (list->r[i].first == list->r[i].last)
            w = snprintf(buf + used, size - used, "%s0x%04llX", used ? " " : "",
                         (unsigned long long)list->r[i].first);
        else
            w = snprintf(buf + used, size - used, "%s0x%04llX-0x%04llX", used ? " " : "",
                         (unsigned long long)list->r[i].first,
                         (unsigned long long)list->r[i].last);
        if (w < 0)
            return;
        used += (size_t)w;
    }
}
