#include "imd_listing.h"

#include <stdlib.h>
#include <string.h>

#include "imd_opt.h"

#include "imd_frames.h"
#include "imd_tape.h"

const char imd_eol_words[] = "crlfnul crlf lf cr lfcr";
const char imd_parity_words[] = "none even odd mark";
const char imd_damage_words[] = "nonhex short long cut toomany";

imd_status imd_pack_frames(const imd_layout *L, const int *codes, uint64_t nframes, uint8_t *ram,
                           imd_err *err)
{
    imd_frame_geometry g = imd_frame_geometry_of(L);
    if (nframes > g.frames)
        return imd_err_set(err, IMD_EINPUT, NULL, 0,
                           "%llu frames do not fit in the data stream (at most %llu)",
                           (unsigned long long)nframes, (unsigned long long)g.frames);
    uint64_t nreadings = nframes * (uint64_t)L->nchannels;
    for (uint64_t i = 0; i < nreadings; i++)
        if (codes[i] < 0 || codes[i] > IMD_CODE_MAX)
            return imd_err_set(err, IMD_EINPUT, NULL, 0,
                               "frame %llu, channel %s: code %d is not 0-" IMD_CODE_MAX_TEXT,
                               (unsigned long long)(i / (uint64_t)L->nchannels),
                               L->channel[i % (uint64_t)L->nchannels], codes[i]);
    imd_data_walk walk = {0};
    uint64_t addr[3];
    for (uint64_t i = 0;; i += 2) {
        int a = i < nreadings ? codes[i] : 0;
        int b = i + 1 < nreadings ? codes[i + 1] : 0;
        uint8_t bytes[3];
        imd_pack_pair(a, b, bytes);
        int k = 0;
        while (k < 3 && imd_data_next(L, &walk, &addr[k]))
            k++;
        for (int j = 0; j < k; j++)
            ram[addr[j] - L->ram.first] = bytes[j];
        if (k < 3)
            break;
    }
    return IMD_OK;
}

imd_listing_style imd_listing_style_f8(void)
{
    imd_listing_style s;
    memset(&s, 0, sizeof s);
    s.copies = 2;
    s.eol = IMD_EOL_CRLF_NUL;
    s.leader = 40;
    s.fill = 4;
    s.prompt = 1;
    s.addr_digits = 4;
    return s;
}

/* Characters go out through the terminal: with a parity bit, maybe. */
typedef struct emitter {
    FILE *out;
    imd_parity parity;
    int failed;
} emitter;

static void emit(emitter *e, int c)
{
    c &= 0x7F;
    if (e->parity == IMD_PARITY_MARK) {
        c |= 0x80;
    } else if (e->parity != IMD_PARITY_NONE) {
        int ones = __builtin_popcount((unsigned)c);
        if ((e->parity == IMD_PARITY_EVEN) == (ones % 2 == 1))
            c |= 0x80;
    }
    if (putc(c, e->out) == EOF)
        e->failed = 1;
}

static void emit_text(emitter *e, const char *s)
{
    while (*s)
        emit(e, (unsigned char)*s++);
}

static void emit_eol(emitter *e, imd_eol eol)
{
    static const char *const ends[] = {"\r\n", "\r\n", "\n", "\r", "\n\r"};
    emit_text(e, ends[eol]);
    if (eol == IMD_EOL_CRLF_NUL)
        emit(e, 0);
}

static const imd_damage *damage_at(const imd_listing_style *s, int dump, uint64_t addr)
{
    for (int i = 0; i < s->ndamage; i++)
        if (s->damage[i].dump == dump && s->damage[i].addr == addr)
            return &s->damage[i];
    return NULL;
}

static void emit_leader(emitter *e, const imd_listing_style *s)
{
    for (int i = 0; i < s->leader; i++)
        emit(e, 'R');
    for (int i = 0; i < s->fill; i++)
        emit(e, i % 2 ? 0x7F : 0);
    if (s->leader || s->fill)
        emit_eol(e, s->eol);
}

static imd_range dumped(const imd_layout *L, const imd_listing_style *s)
{
    return s->range.first == 0 && s->range.last == 0 ? L->data : s->range;
}

/* A title decode reads back as the title, and only as that. */
static imd_status title_check(const imd_layout *L, const char *title, imd_err *err)
{
    size_t n = strlen(title);
    for (size_t i = 0; i < n; i++)
        if ((unsigned char)title[i] < 0x20 || (unsigned char)title[i] > 0x7E)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--title': byte 0x%02X: a title is printable text on one "
                               "line",
                               (unsigned char)title[i]);
    imd_line line;
    static const char *const reads_as[] = {
        [IMD_LINE_BLANK] = "a blank line", [IMD_LINE_PROMPT] = "the monitor's prompt",
        [IMD_LINE_DATA] = "a data line", [IMD_LINE_DAMAGED] = "a damaged data line"};
    imd_line_kind kind = imd_tape_parse_line(title, n, &L->ram, &line);
    if (kind != IMD_LINE_NOISE)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "option '--title': '%s' reads as %s: decode would not take it for "
                           "the title",
                           title, reads_as[kind]);
    if (!imd_tape_is_title(title, n))
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "option '--title': '%.40s' reads as tape leader (a title has a digit "
                           "or a letter other than R and X, and at most %d characters)",
                           title, IMD_TAPE_LINE_MAX);
    return IMD_OK;
}

imd_status imd_listing_style_check(const imd_layout *L, const imd_listing_style *s, imd_err *err)
{
    imd_range range = dumped(L, s);
    if (range.first < L->ram.first || range.last > L->ram.last || range.last < range.first)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "the dumped range lies outside the memory");
    if (s->addr_digits < 3 || s->addr_digits > 8 ||
        (s->addr_digits < 8 && range.last >> (4 * s->addr_digits)))
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "%d address digits cannot show 0x%llX",
                           s->addr_digits, (unsigned long long)range.last);
    imd_status st;
    if (s->title && (st = title_check(L, s->title, err)))
        return st;
    int copies = s->copies > 0 ? s->copies : 1;
    for (int i = 0; i < s->ndamage; i++) {
        const imd_damage *d = &s->damage[i];
        unsigned long long a = d->addr;
        /* lines start at the range's first address, then at every multiple of 16 */
        int starts = a >= range.first && a <= range.last && (a == range.first || a % 16 == 0);
        if (d->dump < 1 || d->dump > copies)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--damage': entry %d (dump %d, 0x%04llX): the listing "
                               "has %d dump%s",
                               i + 1, d->dump, a, copies, copies > 1 ? "s" : "");
        if (!starts)
            return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                               "option '--damage': entry %d (dump %d, 0x%04llX): no line starts "
                               "there (lines start at 0x%04llX and at every multiple of 0x10 "
                               "to 0x%04llX)",
                               i + 1, d->dump, a, (unsigned long long)range.first,
                               (unsigned long long)range.last);
        for (int k = 0; k < i; k++)
            if (s->damage[k].dump == d->dump && s->damage[k].addr == d->addr)
                return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                                   "option '--damage': entries %d and %d damage the same line "
                                   "(dump %d, 0x%04llX)",
                                   k + 1, i + 1, d->dump, a);
    }
    return IMD_OK;
}

imd_status imd_listing_write(FILE *out, const imd_layout *L, const uint8_t *ram,
                             const imd_listing_style *s, imd_err *err)
{
    imd_status st = imd_listing_style_check(L, s, err);
    if (st)
        return st;
    imd_range range = dumped(L, s);
    const char *hex = s->lower ? "0123456789abcdef" : "0123456789ABCDEF";
    emitter e = {out, s->parity, 0};
    char text[160];

    emit_leader(&e, s);
    if (s->title) {
        emit_text(&e, s->title);
        emit_eol(&e, s->eol);
    }
    for (int d = 1; d <= (s->copies > 0 ? s->copies : 1); d++) {
        const uint8_t *image = s->images ? s->images[d - 1] : ram;
        if (s->prompt) {
            snprintf(text, sizeof text, ">D %0*llX %0*llX", s->addr_digits,
                     (unsigned long long)range.first, s->addr_digits,
                     (unsigned long long)range.last);
            emit_text(&e, text);
            emit_eol(&e, s->eol);
        }
        for (uint64_t a = range.first; a <= range.last && a >= range.first;) {
            uint64_t end = (a | 15) < range.last ? (a | 15) : range.last;
            int n = snprintf(text, sizeof text, "%0*llX%s", s->addr_digits, (unsigned long long)a,
                             s->colon ? ": " : " ");
            if (s->lower)
                for (int k = 0; k < n; k++)
                    if (text[k] >= 'A' && text[k] <= 'F')
                        text[k] = (char)(text[k] - 'A' + 'a');
            for (uint64_t b = a; b <= end; b++) {
                uint8_t v = image[b - L->ram.first];
                if (b > a)
                    text[n++] = ' ';
                text[n++] = hex[v >> 4];
                text[n++] = hex[v & 15];
            }
            text[n] = '\0';
            const imd_damage *dmg = damage_at(s, d, a);
            if (dmg) {
                size_t first_byte = strlen(text) - (size_t)(3 * (end - a) + 2);
                switch (dmg->kind) {
                case IMD_DAMAGE_NONHEX: text[first_byte + 1] = 'G'; break;
                case IMD_DAMAGE_SHORT: memmove(text + first_byte + 1, text + first_byte + 2,
                                               strlen(text + first_byte + 2) + 1); break;
                case IMD_DAMAGE_LONG: memmove(text + first_byte + 1, text + first_byte,
                                              strlen(text + first_byte) + 1); break;
                case IMD_DAMAGE_CUT: text[strlen(text) - 1] = '\0'; break;
                case IMD_DAMAGE_TOO_MANY:
                    for (uint64_t k = end - a + 1; k < 17; k++)
                        strcat(text, " 00");
                    break;
                }
            }
            emit_text(&e, text);
            emit_eol(&e, s->eol);
            if (end == range.last)
                break;
            a = end + 1;
        }
    }
    emit_leader(&e, s);
    if (e.failed || fflush(out) != 0)
        return imd_err_set(err, IMD_EIO, NULL, 0, "write failed");
    return IMD_OK;
}

static imd_status damage_item(char *item, imd_damage *damage, int max, int *n, imd_err *err);

imd_status imd_damage_parse(const char *list, imd_damage *damage, int max, int *n,
                               imd_err *err)
{
    char *copy = strdup(list); /* a list of any length, whole */
    if (!copy)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    *n = 0;
    imd_status s = IMD_OK;
    for (char *save, *item = strtok_r(copy, ",", &save); item && !s;
         item = strtok_r(NULL, ",", &save))
        s = damage_item(item, damage, max, n, err);
    free(copy);
    return s;
}

/* One "DUMP:ADDR:KIND" entry. */
static imd_status damage_item(char *item, imd_damage *damage, int max, int *n, imd_err *err)
{
    char *end, *kind;
    if (*n == max)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--damage': more than %d entries",
                           max);
    long dump = strtol(item, &end, 10);
    unsigned long long addr = 0;
    int ok = end != item && *end == ':' && dump >= 1 && dump <= 1000;
    if (ok) {
        const char *a = end + 1;
        addr = strtoull(a, &end, 0);
        ok = end != a && *end == ':' && addr <= 0xFFFFFFFFULL;
    }
    kind = ok ? end + 1 : NULL;
    if (!ok || !*kind)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "option '--damage': '%s' is not DUMP:ADDR:KIND", item);
    int k = imd_word_index(imd_damage_words, kind, strlen(kind));
    if (k < 0)
        return imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--damage': '%s' is not one of: %s",
                           kind, imd_damage_words);
    damage[(*n)++] = (imd_damage){(int)dump, (uint64_t)addr, (imd_damage_kind)k};
    return IMD_OK;
}
