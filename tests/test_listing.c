/* The encoder and decode as a closed loop: codes -> listing -> codes, over
 * every variant of the listing, with damage healed by the copy dump and
 * damage that no dump heals. */
#include <stdlib.h>

#include "imd_decode.h"
#include "imd_listing.h"
#include "imd_test.h"

static imd_layout layout;
static int *truth;
static uint64_t nframes;

static void setup(void)
{
    imd_err err = {0};
    if (imd_layout_read(&layout, IMD_CALIB_DIR "/f8-layout.ini", &err) != IMD_OK) {
        fprintf(stderr, "%s\n", err.msg);
        exit(1);
    }
    nframes = imd_frame_geometry_of(&layout).frames;
    truth = malloc(sizeof(int) * nframes * 8);
    /* every code value appears; the fault channels stay smooth */
    for (uint64_t i = 0; i < nframes * 8; i++) {
        int c = (int)(i % 8);
        uint64_t frame = i / 8;
        double t = (double)frame / 10;
        truth[i] = (c == 2 || c == 3 || c == 5) ? 2048 + (int)(400 * sin(0.7 * t + c))
                                                 : (int)((i * 2654435761u) % 4096);
    }
}

/* Encode with `style`, decode, and return the decoder's result. */
static imd_status round_trip(const imd_layout *L, const int *codes, const imd_listing_style *style,
                             int fault_filter, imd_decode *dec, size_t *listing_size)
{
    uint8_t *ram = calloc(L->ram.last - L->ram.first + 1, 1);
    imd_pack_frames(L, codes, imd_frame_geometry_of(L).frames, ram, NULL);
    char *text = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&text, &len);
    imd_listing_write(fp, L, ram, style, NULL);
    fclose(fp);
    if (listing_size)
        *listing_size = len;
    fp = fmemopen(text, len, "rb");
    imd_err err = {0};
    imd_status s = imd_decode_read(dec, L, fault_filter, fp, "memory", &err);
    fclose(fp);
    free(text);
    free(ram);
    return s;
}

/* Frames equal the truth; returns readings that differ (missing counted apart). */
static long compare(const imd_decode *dec, const int *codes, long *missing, long *flagged)
{
    imd_frame_reader r;
    imd_frame_reader_init(&r, dec->layout, &dec->image, dec->fault_filter);
    int code[IMD_MAX_CHANNELS], flags[IMD_MAX_CHANNELS];
    long wrong = 0;
    *missing = *flagged = 0;
    for (uint64_t k = 0; imd_frame_next(&r, code, flags); k++)
        for (int c = 0; c < dec->layout->nchannels; c++) {
            int want = codes[k * (uint64_t)dec->layout->nchannels + (uint64_t)c];
            if (flags[c])
                (*flagged)++;
            if (code[c] < 0) {
                (*missing)++;
                wrong += !(flags[c] & IMD_FLAG_MISSING); /* missing must be flagged */
            } else {
                wrong += code[c] != want;
            }
        }
    return wrong;
}

static void test_variants(void)
{
    for (int eol = IMD_EOL_CRLF_NUL; eol <= IMD_EOL_LFCR; eol++)
        for (int parity = IMD_PARITY_NONE; parity <= IMD_PARITY_MARK; parity++)
            for (int copies = 1; copies <= 3; copies++) {
                imd_listing_style s = imd_listing_style_f8();
                s.eol = (imd_eol)eol;
                s.parity = (imd_parity)parity;
                s.copies = copies;
                s.title = "DROP 02  2 OCT 79  1330";
                s.colon = copies == 2;
                s.lower = parity == IMD_PARITY_ODD;
                s.addr_digits = 3 + (eol + parity) % 6;
                if (s.addr_digits == 3)
                    s.addr_digits = 4; /* 0x13FF needs 4 */
                s.prompt = eol != IMD_EOL_LF;
                imd_decode dec;
                CHECK_INT(round_trip(&layout, truth, &s, 0, &dec, NULL), IMD_OK);
                long missing, flagged;
                CHECK_INT(compare(&dec, truth, &missing, &flagged), 0);
                CHECK_INT(flagged, 0);
                CHECK_INT(dec.tape.ndumps, copies);
                CHECK_INT(dec.tape.ndamaged, 0);
                CHECK_INT(dec.geometry.frames, 408);
                CHECK_STR(dec.tape.title, "DROP 02  2 OCT 79  1330");
                CHECK(!imd_decode_partial(&dec));
                imd_decode_free(&dec);
            }
}

static void test_damage_healed_and_not(void)
{
    /* every kind of damage in the main dump, healed by the copy */
    imd_damage damage[] = {{1, 0x0100, IMD_DAMAGE_NONHEX}, {1, 0x0200, IMD_DAMAGE_SHORT},
                           {1, 0x0300, IMD_DAMAGE_LONG},   {1, 0x0400, IMD_DAMAGE_CUT},
                           {1, 0x0500, IMD_DAMAGE_TOO_MANY}, {2, 0x0600, IMD_DAMAGE_NONHEX}};
    imd_listing_style s = imd_listing_style_f8();
    s.damage = damage;
    s.ndamage = 6;
    imd_decode dec;
    CHECK_INT(round_trip(&layout, truth, &s, 0, &dec, NULL), IMD_OK);
    long missing, flagged;
    CHECK_INT(compare(&dec, truth, &missing, &flagged), 0);
    CHECK_INT(missing, 0);
    CHECK_INT(dec.tape.ndamaged, 6);
    CHECK_INT(dec.image.missing.total, 0);
    CHECK(!imd_decode_partial(&dec));
    imd_decode_free(&dec);

    /* the same line damaged in both dumps: its 16 bytes are missing, and the
     * readings built from them (and only those) are empty and flagged */
    imd_damage both[] = {{1, 0x0700, IMD_DAMAGE_NONHEX}, {2, 0x0700, IMD_DAMAGE_CUT}};
    s.damage = both;
    s.ndamage = 2;
    CHECK_INT(round_trip(&layout, truth, &s, 0, &dec, NULL), IMD_OK);
    CHECK_INT(compare(&dec, truth, &missing, &flagged), 0);
    CHECK_INT(dec.image.missing.total, 16);
    CHECK_INT(dec.image.missing.r[0].first, 0x0700);
    CHECK_INT(dec.image.missing.r[0].last, 0x070F);
    /* stream bytes 0x620..0x62F of the stream: 16 bytes touch 11 or 12 readings */
    uint64_t first = 0x0700 - 0xE0, last = 0x070F - 0xE0;
    long want = (long)(last / 3 * 2 + 1 - first / 3 * 2 + 1);
    if (first % 3 == 2)
        want--; /* a first byte that is only the low byte of a second reading */
    if (last % 3 == 0)
        want--; /* a last byte that is only the high byte of a first reading */
    CHECK_INT(missing, want);
    CHECK_INT(dec.readings_missing, want);
    CHECK(imd_decode_partial(&dec));
    imd_decode_free(&dec);

    /* after the fault region too: the header's count must still see it */
    imd_damage late[] = {{1, 0x1200, IMD_DAMAGE_LONG}, {2, 0x1200, IMD_DAMAGE_SHORT}};
    s.damage = late;
    CHECK_INT(round_trip(&layout, truth, &s, 1, &dec, NULL), IMD_OK);
    CHECK_INT(compare(&dec, truth, &missing, &flagged), 0);
    CHECK_INT(dec.image.missing.total, 16);
    CHECK(missing >= 10);
    CHECK_INT(dec.readings_missing, missing);
    imd_decode_free(&dec);
}

static void test_frame_of_address(void)
{
    imd_layout L = layout;
    CHECK_INT(imd_frame_of_address(&L, 0x00E0), 0);
    CHECK_INT(imd_frame_of_address(&L, 0x00E0 + 11), 0);
    CHECK_INT(imd_frame_of_address(&L, 0x00E0 + 12), 1);
    CHECK_INT(imd_frame_of_address(&L, 0x13FF), 407);
    CHECK_INT(imd_frame_of_address(&L, 0x0000), 0);
    L.reserved[0] = (imd_range){0x00E4, 0x00EF}; /* 12 bytes out: everything moves a frame */
    L.nreserved = 1;
    CHECK_INT(imd_frame_of_address(&L, 0x00F0 + 12), 1);
    CHECK_INT(imd_frame_of_address(&L, 0x00E8), 0);
    CHECK_INT(imd_frame_of_address(&L, 0x00F0 + 7), 0);
    CHECK_INT(imd_frame_of_address(&L, 0x00F0 + 8), 1);
}

static void test_conflicting_copies(void)
{
    uint8_t *a = calloc(0x1400, 1), *b = calloc(0x1400, 1), *c = calloc(0x1400, 1);
    imd_pack_frames(&layout, truth, nframes, a, NULL);
    memcpy(b, a, 0x1400);
    memcpy(c, a, 0x1400);
    b[0x0123] ^= 0x40; /* the copy dump disagrees on one byte */
    const uint8_t *two[] = {a, b};
    imd_listing_style s = imd_listing_style_f8();
    s.images = two;
    char *text = NULL;
    size_t len;
    FILE *fp = open_memstream(&text, &len);
    imd_listing_write(fp, &layout, a, &s, NULL);
    fclose(fp);
    fp = fmemopen(text, len, "rb");
    imd_decode dec;
    CHECK_INT(imd_decode_read(&dec, &layout, 0, fp, "memory", NULL), IMD_OK);
    fclose(fp);
    free(text);
    CHECK_INT(dec.image.suspect.total, 1);
    CHECK_INT(dec.image.suspect.r[0].first, 0x0123);
    long missing, flagged;
    CHECK_INT(compare(&dec, truth, &missing, &flagged), 0); /* the main dump's value */
    CHECK_INT(dec.readings_suspect, (0x123 - 0xE0) % 3 == 1 ? 2 : 1);
    CHECK(imd_decode_partial(&dec));
    imd_decode_free(&dec);

    /* three dumps, one of them wrong: the majority decides, nothing suspect */
    const uint8_t *three[] = {b, a, c};
    s.images = three;
    s.copies = 3;
    fp = open_memstream(&text, &len);
    imd_listing_write(fp, &layout, a, &s, NULL);
    fclose(fp);
    fp = fmemopen(text, len, "rb");
    CHECK_INT(imd_decode_read(&dec, &layout, 0, fp, "memory", NULL), IMD_OK);
    fclose(fp);
    free(text);
    CHECK_INT(dec.image.voted.total, 1);
    CHECK_INT(dec.image.suspect.total, 0);
    CHECK_INT(compare(&dec, truth, &missing, &flagged), 0); /* the majority's value */
    CHECK(dec.readings_voted > 0);
    CHECK(!imd_decode_partial(&dec));
    imd_decode_free(&dec);
    free(a);
    free(b);
    free(c);
}

static void test_faults_through_listing(void)
{
    /* inject +256 into r, ax and az readings across the record; decode with
     * the filter must return the truth in the region and the stored codes
     * elsewhere */
    int *faulty = malloc(sizeof(int) * nframes * 8);
    memcpy(faulty, truth, sizeof(int) * nframes * 8);
    long in_region = 0;
    for (uint64_t k = 0; k < nframes; k += 2)
        for (int c = 2; c <= 5; c++) {
            if (c == 4)
                continue;
            uint64_t i = k * 8 + (uint64_t)c;
            faulty[i] += 256;
            uint64_t b = 0xE0 + i / 2 * 3 + i % 2;
            in_region += (b >= 0x800 && b <= 0x9FF) || (b + 1 >= 0x800 && b + 1 <= 0x9FF);
        }
    int *want = malloc(sizeof(int) * nframes * 8);
    for (uint64_t i = 0; i < nframes * 8; i++) {
        uint64_t b = 0xE0 + i / 2 * 3 + i % 2;
        int in = (b >= 0x800 && b <= 0x9FF) || (b + 1 >= 0x800 && b + 1 <= 0x9FF);
        want[i] = in ? truth[i] : faulty[i];
    }
    imd_listing_style s = imd_listing_style_f8();
    imd_decode dec;
    CHECK_INT(round_trip(&layout, faulty, &s, 1, &dec, NULL), IMD_OK);
    long missing, flagged;
    CHECK_INT(compare(&dec, want, &missing, &flagged), 0);
    CHECK_INT(flagged, in_region);
    CHECK_INT(dec.fault.corrected[2] + dec.fault.corrected[3] + dec.fault.corrected[5], in_region);
    CHECK(in_region > 50);
    imd_decode_free(&dec);
    free(faulty);
    free(want);
}

static void test_large_layout(void)
{
    /* 8-digit addresses, a memory beyond 16 bits, reserved regions */
    imd_layout L = layout;
    L.ram = (imd_range){0x00000000, 0x0003FFFF};
    L.data = (imd_range){0x00010000, 0x0003FFFF};
    L.reserved[0] = (imd_range){0x00010005, 0x00010010};
    L.reserved[1] = (imd_range){0x00020000, 0x000200FF};
    L.nreserved = 2;
    uint64_t n = imd_frame_geometry_of(&L).frames;
    int *codes = malloc(sizeof(int) * n * 8);
    for (uint64_t i = 0; i < n * 8; i++)
        codes[i] = (int)((i * 40503u) % 4096);
    imd_listing_style s = imd_listing_style_f8();
    s.addr_digits = 8;
    s.copies = 1;
    imd_decode dec;
    CHECK_INT(round_trip(&L, codes, &s, 0, &dec, NULL), IMD_OK);
    long missing, flagged;
    CHECK_INT(compare(&dec, codes, &missing, &flagged), 0);
    CHECK_INT(flagged, 0);
    CHECK_INT(dec.geometry.frames, n);
    imd_decode_free(&dec);
    free(codes);
}

/* What encode refuses before writing: a title decode would read as something
 * else (--title '0010 00 00 00' wrote a listing that decoded it as data), a
 * damage entry that matches no line (ignored silently before). */
static void test_style_check(void)
{
    imd_listing_style s = imd_listing_style_f8();
    imd_err err = {0};
    const struct { const char *title; const char *cause; } titles[] = {
        {"0010 00 00 00", "reads as a data line"}, {"00E0 5G", "reads as a damaged data line"},
        {">D 00E0", "the monitor's prompt"},       {"  ", "a blank line"},
        {"RRRR XX", "reads as tape leader"},       {"DROP\t02", "byte 0x09"},
        {"DROP 02\n00E0 01", "byte 0x0A"},       {"DROP 02  2 OCT 79  1330", NULL}};
    for (size_t i = 0; i < sizeof titles / sizeof titles[0]; i++) {
        s.title = titles[i].title;
        imd_status st = imd_listing_style_check(&layout, &s, &err);
        CHECK_INT(st, titles[i].cause ? IMD_EUSAGE : IMD_OK);
        if (titles[i].cause && !strstr(err.msg, titles[i].cause))
            fprintf(stderr, "  title '%s': %s\n", titles[i].title, err.msg);
        CHECK(!titles[i].cause || strstr(err.msg, titles[i].cause) != NULL);
    }
    char long_title[600];
    memset(long_title, 'T', sizeof long_title - 1);
    long_title[sizeof long_title - 1] = '\0';
    s.title = long_title;
    CHECK_INT(imd_listing_style_check(&layout, &s, &err), IMD_EUSAGE); /* decode keeps 512 */
    s.title = NULL;

    /* the F8 data starts at 0x00E0: lines start there and at every multiple of 16 */
    const struct { imd_damage d[2]; int n; const char *cause; } damage[] = {
        {{{3, 0x0100, IMD_DAMAGE_CUT}}, 1, "entry 1 (dump 3, 0x0100): the listing has 2 dumps"},
        {{{1, 0x0101, IMD_DAMAGE_CUT}}, 1, "entry 1 (dump 1, 0x0101): no line starts there"},
        {{{1, 0x00D0, IMD_DAMAGE_CUT}}, 1, "no line starts there"},
        {{{1, 0x1400, IMD_DAMAGE_CUT}}, 1, "no line starts there"},
        {{{1, 0x0100, IMD_DAMAGE_CUT}, {1, 0x0100, IMD_DAMAGE_LONG}}, 2,
         "entries 1 and 2 damage the same line"},
        {{{1, 0x00E0, IMD_DAMAGE_CUT}, {2, 0x13F0, IMD_DAMAGE_LONG}}, 2, NULL}};
    for (size_t i = 0; i < sizeof damage / sizeof damage[0]; i++) {
        s.damage = damage[i].d;
        s.ndamage = damage[i].n;
        imd_status st = imd_listing_style_check(&layout, &s, &err);
        CHECK_INT(st, damage[i].cause ? IMD_EUSAGE : IMD_OK);
        if (damage[i].cause && !strstr(err.msg, damage[i].cause))
            fprintf(stderr, "  damage %zu: %s\n", i, err.msg);
        CHECK(!damage[i].cause || strstr(err.msg, damage[i].cause) != NULL);
    }
    /* the write refuses the same, before writing anything */
    char *buf = NULL;
    size_t len;
    FILE *fp = open_memstream(&buf, &len);
    s.damage = damage[0].d;
    s.ndamage = 1;
    CHECK_INT(imd_listing_write(fp, &layout, (uint8_t[0x1400]){0}, &s, &err), IMD_EUSAGE);
    fclose(fp);
    CHECK_INT(len, 0);
    free(buf);

    /* a --damage list of any length (it was cut at 1023 characters), at most `max` entries */
    char list[70 * 16] = "";
    for (int i = 0; i < 70; i++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s1:0x%04X:cut", i ? "," : "",
                 0x0100 + 16 * i);
    imd_damage d[80];
    int n;
    CHECK_INT(imd_damage_parse(list, d, 80, &n, &err), IMD_OK);
    CHECK_INT(n, 70);
    CHECK_INT(d[69].addr, 0x0100 + 16 * 69);
    CHECK_INT(imd_damage_parse(list, d, 64, &n, &err), IMD_EUSAGE);
    CHECK_STR(err.msg, "option '--damage': more than 64 entries");
}

int main(void)
{
    setup();
    test_style_check();
    test_variants();
    test_damage_healed_and_not();
    test_frame_of_address();
    test_conflicting_copies();
    test_faults_through_listing();
    test_large_layout();
    free(truth);
    return TEST_REPORT();
}
