/* The tape listing grammar (docs/formats.md), line ends, fill and parity,
 * dumps and their reconciliation. */
#include <stdlib.h>

#include "imd_listing.h"
#include "imd_tape.h"
#include "imd_test.h"

static const imd_range ram = {0x0000, 0x13FF};

static imd_line_kind kind_of(const char *s, imd_line *line)
{
    return imd_tape_parse_line(s, strlen(s), &ram, line);
}

static void test_line_grammar(void)
{
    imd_line l;
    CHECK_INT(kind_of("00E0 82 57 DD 81 57 EF 7B 46 DE 81 F8 11 81 F7 DB 80", &l), IMD_LINE_DATA);
    CHECK_INT(l.addr, 0xE0);
    CHECK_INT(l.nbytes, 16);
    CHECK_INT(l.bytes[0], 0x82);
    CHECK_INT(l.bytes[15], 0x80);
    /* 3- and 4-digit addresses are the same address */
    CHECK_INT(kind_of("0E0 82", &l), IMD_LINE_DATA);
    CHECK_INT(l.addr, 0xE0);
    CHECK_INT(kind_of("   00E0   82  57   ", &l), IMD_LINE_DATA);
    CHECK_INT(l.nbytes, 2);
    /* colon separators, lower case */
    CHECK_INT(kind_of("00e0: ab cd", &l), IMD_LINE_DATA);
    CHECK_INT(l.bytes[0], 0xAB);
    CHECK_INT(kind_of("00E0 :AB", &l), IMD_LINE_DATA);
    CHECK_INT(kind_of("00E0:AB", &l), IMD_LINE_DATA);
    /* 8-digit address, within the memory */
    CHECK_INT(kind_of("000013F0 01 02", &l), IMD_LINE_DATA);
    CHECK_INT(l.addr, 0x13F0);
    /* a short line, one byte */
    CHECK_INT(kind_of("13FF 7A", &l), IMD_LINE_DATA);
    CHECK_INT(l.nbytes, 1);

    /* not data */
    CHECK_INT(kind_of("", &l), IMD_LINE_BLANK);
    CHECK_INT(kind_of("    ", &l), IMD_LINE_BLANK);
    CHECK_INT(kind_of("RRRRRRRRRRRRRRRR", &l), IMD_LINE_NOISE);
    CHECK_INT(kind_of("DROP 02  2 OCT 79  1330", &l), IMD_LINE_NOISE);
    CHECK_INT(kind_of(">D 00E0 13FF", &l), IMD_LINE_PROMPT);
    CHECK_INT(kind_of("  >", &l), IMD_LINE_PROMPT);
    CHECK_INT(kind_of("00E0", &l), IMD_LINE_NOISE);          /* an address alone */
    CHECK_INT(kind_of("E0 82 57", &l), IMD_LINE_NOISE);      /* 2 digits: no address */
    CHECK_INT(kind_of("123456789 82", &l), IMD_LINE_NOISE);  /* 9 digits: no address */
    CHECK_INT(kind_of("00E0X 82", &l), IMD_LINE_NOISE);      /* no separator */
    CHECK_INT(kind_of("1330 OCT", &l), IMD_LINE_NOISE);      /* no hex after the separator */
    CHECK_INT(kind_of("*** ++ --", &l), IMD_LINE_NOISE);

    /* damaged: each kind */
    CHECK_INT(kind_of("00E0 82 5G DD", &l), IMD_LINE_DAMAGED);
    CHECK(strstr(l.why, "byte 2") != NULL);
    CHECK_INT(kind_of("00E0 82 577 DD", &l), IMD_LINE_DAMAGED);
    CHECK(strstr(l.why, "3 hex digits") != NULL);
    CHECK_INT(kind_of("00E0 82 5 DD", &l), IMD_LINE_DAMAGED);
    CHECK(strstr(l.why, "1 hex digits") != NULL);
    CHECK_INT(kind_of("00E0 82 57 D", &l), IMD_LINE_DAMAGED); /* cut in the middle of a byte */
    CHECK_INT(kind_of("00E0 00 01 02 03 04 05 06 07 08 09 0A 0B 0C 0D 0E 0F 10", &l),
              IMD_LINE_DAMAGED);
    CHECK(strstr(l.why, "more than 16") != NULL);
    CHECK_INT(kind_of("1400 00", &l), IMD_LINE_DAMAGED); /* outside the memory */
    CHECK(strstr(l.why, "outside") != NULL);
    CHECK_INT(kind_of("13F8 00 01 02 03 04 05 06 07 08", &l), IMD_LINE_DAMAGED); /* runs past */
    CHECK_INT(kind_of("00E0 82 57 DD:", &l), IMD_LINE_DAMAGED);
    CHECK_INT(kind_of("00E0 8257", &l), IMD_LINE_DAMAGED);
    /* found by fuzzing: a non-hex first digit in a line of the fast path's shape
     * (UBSan: left shift of a negative value) */
    CHECK_INT(kind_of("00E0 82 G7 DD", &l), IMD_LINE_DAMAGED);
    CHECK(strstr(l.why, "byte 2: 'G'") != NULL);
}

static imd_layout f8_layout(void)
{
    imd_layout L;
    memset(&L, 0, sizeof L);
    L.ram = ram;
    L.data = (imd_range){0x00E0, 0x13FF};
    L.rate_hz = 10;
    L.adc_bits = 12;
    L.nchannels = 8;
    return L;
}

/* Feed a listing in chunks of `step` bytes. */
static void feed(imd_tape *t, const char *text, size_t n, size_t step)
{
    for (size_t i = 0; i < n; i += step)
        imd_tape_feed(t, text + i, n - i < step ? n - i : step, NULL);
    imd_tape_finish(t, NULL);
}

static int known(const imd_tape *t, int dump, unsigned addr)
{
    return t->known[dump][addr >> 3] >> (addr & 7) & 1;
}

static void test_line_ends_and_fill(void)
{
    static const struct { const char *text; size_t n; long lines, data; } cases[] = {
        {"00E0 01 02\n00F0 03\n", 0, 2, 2},
        {"00E0 01 02\r\n00F0 03\r\n", 0, 2, 2},
        {"00E0 01 02\r00F0 03\r", 0, 2, 2},
        {"00E0 01 02\n\r00F0 03\n\r", 0, 4, 2},          /* LF CR: an end and an empty line */
        {"00E0 01 02\r\n\0" "00F0 03\r\n\0", 24, 2, 2},   /* the monitor's CR LF NUL */
        {"00E0 01 02\n00F0 03", 0, 2, 2},                 /* the last line lacks its end */
        {"00\x7F" "E0 0\0" "1 02\n00F0 03\n", 22, 2, 2},  /* fill inside a line */
        {"RRRR\x7F\x7F\0\0\r\n>D 00E0 00F0\r\n00E0 01 02\r\n00F0 03\r\n", 45, 4, 2},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        imd_layout L = f8_layout();
        for (size_t step = 1; step <= 7; step += 6) { /* chunking must not matter */
            imd_tape t;
            imd_tape_init(&t, &L, NULL);
            size_t n = cases[i].n ? cases[i].n : strlen(cases[i].text);
            feed(&t, cases[i].text, n, step);
            if (t.lines != cases[i].lines)
                fprintf(stderr, "line-end case %zu, chunks of %zu:\n", i, step);
            CHECK_INT(t.lines, cases[i].lines);
            CHECK_INT(t.data_lines, cases[i].data);
            CHECK_INT(t.ndumps, 1);
            if (t.ndumps != 1) {
                imd_tape_free(&t);
                continue;
            }
            CHECK(known(&t, 0, 0xE0) && t.value[0][0xE0] == 0x01);
            CHECK(known(&t, 0, 0xE1) && t.value[0][0xE1] == 0x02);
            CHECK(known(&t, 0, 0xF0) && t.value[0][0xF0] == 0x03);
            CHECK(!known(&t, 0, 0xE2));
            imd_tape_free(&t);
        }
    }
}

static void test_parity(void)
{
    /* every byte of the listing with bit 7 set (mark parity), and with even
     * parity: the masked text is the same listing */
    const char *plain = "RRR\r\n\0DROP 02\r\n\0>D 00E0 00E1\r\n\0" "00E0 AB CD\r\n\0";
    size_t n = 32 + 13;
    char mark[64], even[64];
    for (size_t i = 0; i < n; i++) {
        mark[i] = (char)(plain[i] | 0x80);
        unsigned c = (unsigned char)plain[i];
        even[i] = (char)(__builtin_popcount(c) % 2 ? c | 0x80 : c);
    }
    const char *variants[] = {plain, mark, even};
    imd_layout L = f8_layout();
    for (int v = 0; v < 3; v++) {
        imd_tape t;
        imd_tape_init(&t, &L, NULL);
        feed(&t, variants[v], n, 5);
        CHECK_INT(t.data_lines, 1);
        CHECK_INT(t.noise_lines, 3);
        CHECK(t.ndumps == 1 && t.value[0][0xE0] == 0xAB && t.value[0][0xE1] == 0xCD);
        CHECK_STR(t.title, "DROP 02");
        imd_tape_free(&t);
    }
}

/* Every shape of listing the format allows (imd_listing's line ends,
 * parities, separators, cases, address widths, title and echo) of one memory
 * of made-up bytes, fed whole and in chunks of awkward sizes: the fast path
 * and the byte-at-a-time path must read the same lines and bytes. */
static void test_every_shape(void)
{
    imd_layout L = f8_layout();
    uint8_t mem[0x1400];
    uint64_t z = 7;
    for (size_t i = 0; i < sizeof mem; i++) {
        z = z * 6364136223846793005ULL + 1442695040888963407ULL;
        mem[i] = (uint8_t)(z >> 56);
    }
    static const size_t steps[] = {1, 3, 61, 1 << 20};
    int shapes = 0, bad = 0;
    for (int eol = IMD_EOL_CRLF_NUL; eol <= IMD_EOL_LFCR; eol++)
        for (int parity = IMD_PARITY_NONE; parity <= IMD_PARITY_MARK; parity++)
            for (int v = 0; v < 8; v++) {
                imd_listing_style st = imd_listing_style_f8();
                st.eol = (imd_eol)eol;
                st.parity = (imd_parity)parity;
                st.copies = 1;
                st.colon = v & 1;
                st.lower = v >> 1 & 1;
                st.addr_digits = v >> 2 & 1 ? 8 : 4;
                st.title = v == 7 ? "DROP 02  2 OCT 79  1330" : NULL;
                st.prompt = v == 7;
                char *text = NULL;
                size_t n = 0;
                FILE *fp = open_memstream(&text, &n);
                imd_listing_write(fp, &L, mem, &st, NULL);
                fclose(fp);
                long lines = -1;
                for (size_t s = 0; s < sizeof steps / sizeof steps[0]; s++) {
                    imd_tape t;
                    imd_tape_init(&t, &L, NULL);
                    feed(&t, text, n, steps[s]);
                    int ok = t.ndumps == 1 && t.ndamaged == 0 && t.data_lines == 0x132 &&
                             (lines < 0 || t.lines == lines);
                    for (unsigned a = 0xE0; ok && a < 0x1400; a++)
                        ok = known(&t, 0, a) && t.value[0][a] == mem[a];
                    if (!ok && bad++ < 5)
                        fprintf(stderr, "shape eol %d parity %d variant %d, chunks of %zu: "
                                        "%ld lines, %ld data, %zu damaged\n",
                                eol, parity, v, steps[s], t.lines, t.data_lines, t.ndamaged);
                    lines = t.lines;
                    imd_tape_free(&t);
                }
                free(text);
                shapes++;
            }
    CHECK_INT(bad, 0);
    CHECK_INT(shapes, 5 * 4 * 8);
}

static void test_damaged_lines_reported(void)
{
    const char *text = "DROP 10\n00E0 01 02\n00F0 0G 04\n0100 05 06\n0110 7\n";
    imd_layout L = f8_layout();
    imd_tape t;
    imd_tape_init(&t, &L, NULL);
    feed(&t, text, strlen(text), 4096);
    CHECK_INT(t.data_lines, 2);
    CHECK_INT(t.ndamaged, 2);
    CHECK_INT(t.damaged[0].line, 3);
    CHECK_INT(t.damaged[1].line, 5);
    CHECK(!known(&t, 0, 0xF1)); /* none of a damaged line's bytes is guessed */
    CHECK(!known(&t, 0, 0xF0));
    CHECK_INT(t.ndumps, 1);
    imd_tape_free(&t);
}

static imd_image reconcile_text(const char *text, imd_tape *t, const imd_layout *L)
{
    imd_tape_init(t, L, NULL);
    feed(t, text, strlen(text), 4096);
    imd_image img;
    imd_tape_reconcile(t, &img, NULL);
    return img;
}

static int state_at(const imd_image *img, unsigned addr)
{
    return img->state ? img->state[addr - img->first] : IMD_BYTE_OK; /* NULL: all OK */
}

static int value_at(const imd_image *img, unsigned addr)
{
    return img->value[addr - img->first];
}

static void test_reconcile(void)
{
    imd_layout L = f8_layout();
    imd_tape t;
    /* two dumps: agree, one-sided, two-way conflict; a new dump at a falling address */
    imd_image img = reconcile_text("00E0 01 02 03\n00F0 09\n00E0 01 02 FF 04\n", &t, &L);
    CHECK_INT(t.ndumps, 2);
    CHECK_INT(state_at(&img, 0xE0), IMD_BYTE_OK);
    CHECK_INT(value_at(&img, 0xE1), 0x02);
    CHECK_INT(state_at(&img, 0xE2), IMD_BYTE_SUSPECT);
    CHECK_INT(value_at(&img, 0xE2), 0x03); /* the first dump's value, marked */
    CHECK_INT(state_at(&img, 0xE3), IMD_BYTE_OK); /* seen by the copy only */
    CHECK_INT(value_at(&img, 0xE3), 0x04);
    CHECK_INT(state_at(&img, 0xF0), IMD_BYTE_OK); /* seen by the main dump only */
    CHECK_INT(state_at(&img, 0xE4), IMD_BYTE_MISSING);
    CHECK_INT(img.suspect.total, 1);
    CHECK_INT(img.suspect.r[0].first, 0xE2);
    CHECK_INT(img.missing.total, 0x1400 - 0xE0 - 5);
    imd_image_free(&img);
    imd_tape_free(&t);

    /* three dumps: majority, and a tie among those that know */
    img = reconcile_text(">D\n00E0 01 02\n>D\n00E0 01 03\n>D\n00E0 07 03\n", &t, &L);
    CHECK_INT(t.ndumps, 3);
    CHECK_INT(state_at(&img, 0xE0), IMD_BYTE_VOTED);
    CHECK_INT(value_at(&img, 0xE0), 0x01);
    CHECK_INT(state_at(&img, 0xE1), IMD_BYTE_VOTED);
    CHECK_INT(value_at(&img, 0xE1), 0x03);
    CHECK_INT(img.voted.total, 2);
    imd_image_free(&img);
    imd_tape_free(&t);

    img = reconcile_text(">D\n00E0 01\n>D\n00E0 02\n>D\n00F0 05\n", &t, &L);
    CHECK_INT(t.ndumps, 3);
    CHECK_INT(state_at(&img, 0xE0), IMD_BYTE_SUSPECT); /* 2 of 3 know it, and differ */
    imd_image_free(&img);
    imd_tape_free(&t);

    /* a command echo starts a new dump even when the address climbs */
    img = reconcile_text("00E0 01\n>D 00F0 00FF\n00F0 02\n", &t, &L);
    CHECK_INT(t.ndumps, 2);
    imd_image_free(&img);
    imd_tape_free(&t);

    /* a dump that writes one address twice with different bytes: suspect */
    img = reconcile_text("00E0 01 02 03\n00E1 09\n", &t, &L);
    CHECK_INT(t.ndumps, 1);
    CHECK_INT(state_at(&img, 0xE1), IMD_BYTE_SUSPECT);
    imd_image_free(&img);
    imd_tape_free(&t);

    /* reserved bytes never count as missing or conflicting */
    L.reserved[0] = (imd_range){0x0100, 0x13FF};
    L.nreserved = 1;
    img = reconcile_text("00E0 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00\n"
                         "00F0 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00\n"
                         "0100 AA\n0100 BB\n",
                         &t, &L);
    CHECK_INT(img.missing.total, 0);
    CHECK_INT(img.suspect.total, 0);
    imd_image_free(&img);
    imd_tape_free(&t);
}

static void test_range_format(void)
{
    imd_range_list list = {0};
    imd_range r[3] = {{0x800, 0x803}, {0x900, 0x900}, {0xA00, 0xA01}};
    list.r = r;
    list.n = 3;
    imd_buf buf = {0};
    imd_range_list_format(&list, &buf, 8);
    CHECK_STR(imd_buf_str(&buf), "0x0800-0x0803 0x0900 0x0A00-0x0A01");
    imd_buf_reset(&buf);
    imd_range_list_format(&list, &buf, 1);
    CHECK_STR(imd_buf_str(&buf), "0x0800-0x0803 and 2 more");
    imd_buf_free(&buf);
}

/* What a listing may hold (docs/formats.md): 16 dumps (0.8 MB of repeated
 * "00E0 00" lines made 100,000 dumps and took 570 MB), a stated length (an
 * endless listing never ended), every damaged line counted but the first
 * 1000 kept, a title of any length whole (it was cut at 95 characters). */
static void test_limits(void)
{
    imd_layout L = f8_layout();
    imd_tape t;
    imd_err err = {0};
    imd_tape_init(&t, &L, NULL);
    imd_status s = IMD_OK;
    int lines = 0;
    while (!s && lines < 100000) {
        s = imd_tape_feed(&t, "00E0 00\n", 8, &err);
        lines++;
    }
    CHECK_INT(s, IMD_EINPUT);
    CHECK_INT(lines, IMD_TAPE_MAX_DUMPS + 1);
    CHECK_INT(t.ndumps, IMD_TAPE_MAX_DUMPS);
    CHECK_INT(err.line, IMD_TAPE_MAX_DUMPS + 1);
    CHECK(strstr(err.msg, "a dump more than 16") != NULL);
    imd_tape_free(&t);

    /* an endless listing of noise: refused past 16 MiB + 256 bytes per byte of memory */
    imd_tape_init(&t, &L, NULL);
    CHECK_INT(t.max_bytes, (16u << 20) + 256u * 0x1400);
    char chunk[4096];
    memset(chunk, 'x', sizeof chunk);
    for (size_t i = 63; i < sizeof chunk; i += 64)
        chunk[i] = '\n';
    uint64_t fed = 0;
    s = IMD_OK;
    while (!s && fed < 2 * t.max_bytes) {
        s = imd_tape_feed(&t, chunk, sizeof chunk, &err);
        fed += sizeof chunk;
    }
    CHECK_INT(s, IMD_EINPUT);
    CHECK(fed > t.max_bytes && fed <= t.max_bytes + sizeof chunk);
    CHECK(strstr(err.msg, "more than 18087936 bytes: longer than 16 dumps of a 5120-byte "
                          "memory can be") != NULL);
    imd_tape_free(&t);

    /* damaged lines: all counted, the first 1000 kept */
    imd_tape_init(&t, &L, NULL);
    for (int i = 0; i < 3000; i++)
        CHECK_INT(imd_tape_feed(&t, "00E0 0G\n", 8, &err), IMD_OK);
    CHECK_INT(t.ndamaged, 3000);
    CHECK(t.damaged_cap <= 1024);
    CHECK_INT(t.damaged[999].line, 1000);
    imd_tape_free(&t);

    /* a title of 400 characters is whole, one of 600 is too long to be kept */
    for (int len = 400; len <= 600; len += 200) {
        char text[700];
        memset(text, 'T', (size_t)len);
        memcpy(text + len, "\n00E0 01\n", 10);
        imd_tape_init(&t, &L, NULL);
        feed(&t, text, (size_t)len + 9, len == 400 ? 7 : 4096);
        if (len == 400)
            CHECK(t.title && strlen(t.title) == 400);
        else
            CHECK(t.title == NULL);
        CHECK_INT(t.data_lines, 1);
        imd_tape_free(&t);
    }
}

int main(void)
{
    test_line_grammar();
    test_line_ends_and_fill();
    test_parity();
    test_every_shape();
    test_damaged_lines_reported();
    test_reconcile();
    test_range_format();
    test_limits();
    return TEST_REPORT();
}
