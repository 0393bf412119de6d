#include "imd_tape.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- one line --------------------------------------------------------------------------- */

static int hex_value(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    return -1;
}

static int is_space(char c)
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
    while (p < n) {
        size_t field = p;
        while (p < n && !is_space(s[p])) {
            if (hex_value(s[p]) < 0)
                return damaged(out, "byte %ld: '%c' is not a hex digit", out->nbytes + 1, s[p]);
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

static imd_status end_line(imd_tape *t, imd_err *err)
{
    t->lines++;
    imd_line line;
    imd_line_kind kind = imd_tape_parse_line(t->buf, t->len, &t->layout->ram, &line);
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
        if (!t->title[0] && t->ndumps == 0 && is_title(t->buf, t->len)) {
            size_t b = strspn(t->buf, " \t"), e = t->len;
            while (e > b && is_space(t->buf[e - 1]))
                e--;
            snprintf(t->title, sizeof t->title, "%.*s", (int)(e - b), t->buf + b);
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
        for (int i = 0; i < line.nbytes; i++, at++) {
            if (bit_get(t->known[d], at) && t->value[d][at] != line.bytes[i])
                bit_set(t->rewritten, at);
            t->value[d][at] = line.bytes[i];
            bit_set(t->known[d], at);
        }
        break;
    }
    }
    t->len = 0;
    t->overlong = 0;
    return IMD_OK;
}

imd_status imd_tape_feed(imd_tape *t, const void *data, size_t n, imd_err *err)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = p[i] & 0x7F; /* the terminator's parity bit */
        if (c >= ' ' && c < 0x7F) {
            t->after_cr = 0;
            if (t->len < sizeof t->buf)
                t->buf[t->len++] = (char)c;
            else
                t->overlong = 1;
        } else if (c == '\r') {
            imd_status s = end_line(t, err);
            if (s)
                return s;
            t->after_cr = 1;
        } else if (c == '\n') {
            if (t->after_cr) { /* the LF of a CR LF */
                t->after_cr = 0;
                continue;
            }
            imd_status s = end_line(t, err);
            if (s)
                return s;
        } else if (c != 0 && c != 0x7F) {
            /* another control character: part of the line (a tab is a space;
             * anything else makes a data line damaged) */
            t->after_cr = 0;
            if (t->len < sizeof t->buf)
                t->buf[t->len++] = (char)c;
            else
                t->overlong = 1;
        }
        /* NUL and DEL are tape fill: ignored wherever they stand */
    }
    return IMD_OK;
}

imd_status imd_tape_finish(imd_tape *t, imd_err *err)
{
    if (t->len || t->overlong)
        return end_line(t, err);
    return IMD_OK;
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

imd_status imd_tape_reconcile(const imd_tape *t, imd_image *img, imd_err *err)
{
    const imd_layout *L = t->layout;
    memset(img, 0, sizeof *img);
    img->first = L->data.first;
    img->size = L->data.last - L->data.first + 1;
    img->value = malloc(img->size);
    img->state = malloc(img->size);
    if (!img->value || !img->state) {
        imd_image_free(img);
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    }
    int next_reserved = 0;
    for (uint64_t i = 0; i < img->size; i++) {
        uint64_t addr = img->first + i;
        uint64_t at = addr - L->ram.first;
        while (next_reserved < L->nreserved && L->reserved[next_reserved].last < addr)
            next_reserved++;
        int reserved = next_reserved < L->nreserved && L->reserved[next_reserved].first <= addr;

        /* tally the values that the dumps saw: at most ndumps distinct ones */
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
        int state, value = first_value < 0 ? 0 : first_value;
        if (nknown == 0) {
            state = IMD_BYTE_MISSING;
        } else if (nvals == 1) {
            state = bit_get(t->rewritten, at) ? IMD_BYTE_SUSPECT : IMD_BYTE_OK;
        } else {
            int best = 0;
            for (int k = 1; k < nvals; k++)
                if (votes[k] > votes[best])
                    best = k;
            if (nknown >= 3 && 2 * votes[best] > nknown) {
                state = IMD_BYTE_VOTED;
                value = vals[best];
            } else {
                state = IMD_BYTE_SUSPECT;
            }
        }
        img->value[i] = (uint8_t)value;
        img->state[i] = (uint8_t)state;
        if (reserved)
            continue;
        imd_range_list *list = state == IMD_BYTE_MISSING   ? &img->missing
                               : state == IMD_BYTE_SUSPECT ? &img->suspect
                               : state == IMD_BYTE_VOTED   ? &img->voted
                                                           : NULL;
        if (list && range_add(list, addr) != 0) {
            imd_image_free(img);
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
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
