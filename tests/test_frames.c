/* Packing of 12-bit readings, frame geometry, the data walk and the fault filter. */
#include <stdlib.h>

#include "imd_frames.h"
#include "imd_listing.h"
#include "imd_test.h"

static imd_layout small_layout(void)
{
    imd_layout L;
    memset(&L, 0, sizeof L);
    L.ram = (imd_range){0x0000, 0x00FF};
    L.data = (imd_range){0x0010, 0x00FF};
    L.rate_hz = 10;
    L.adc_bits = 12;
    L.nchannels = 4;
    const char *names[] = {"p", "q", "r", "ax"};
    for (int c = 0; c < 4; c++) {
        snprintf(L.channel[c], sizeof L.channel[c], "%s", names[c]);
        L.mux[c] = 8 + c;
    }
    L.fault_region = (imd_range){0x0080, 0x009F};
    L.fault_channel[2] = 1;
    L.fault_channel[3] = 1;
    L.fault_threshold = 160;
    L.fault_added = 256;
    return L;
}

/* An image whose every data byte is known and clean. */
static imd_image clean_image(const imd_layout *L, const uint8_t *ram)
{
    imd_image img;
    memset(&img, 0, sizeof img);
    img.first = L->data.first;
    img.size = L->data.last - L->data.first + 1;
    img.value = img.value_owned = malloc(img.size); /* imd_image_free frees value_owned */
    img.state = malloc(img.size);
    memcpy(img.value, ram + (L->data.first - L->ram.first), img.size);
    memset(img.state, IMD_BYTE_OK, img.size);
    return img;
}

static void test_pack_all_codes(void)
{
    int bad = 0;
    for (int code = 0; code < 4096; code++) {
        uint8_t b[3];
        int a, z;
        imd_pack_pair(code, 4095 - code, b); /* code as the first reading */
        imd_unpack_pair(b, &a, &z);
        bad += a != code || z != 4095 - code;
        imd_pack_pair(4095 - code, code, b); /* code as the second reading */
        imd_unpack_pair(b, &a, &z);
        bad += z != code || a != 4095 - code;
    }
    CHECK_INT(bad, 0);
    /* the format page's example: bytes 82 57 DD are p=0x825, q=0x7DD */
    uint8_t ex[3] = {0x82, 0x57, 0xDD};
    int a, b;
    imd_unpack_pair(ex, &a, &b);
    CHECK_INT(a, 0x825);
    CHECK_INT(b, 0x7DD);
    uint8_t out[3];
    imd_pack_pair(0x815, 0x7EF, out);
    CHECK_INT(out[0], 0x81);
    CHECK_INT(out[1], 0x57);
    CHECK_INT(out[2], 0xEF);
}

static void test_geometry(void)
{
    imd_layout L = small_layout(); /* 240 data bytes = 160 readings = 40 frames of 4 */
    imd_frame_geometry g = imd_frame_geometry_of(&L);
    CHECK_INT(g.data_bytes, 240);
    CHECK_INT(g.readings, 160);
    CHECK_INT(g.frames, 40);
    CHECK_INT(g.trailing_bytes, 0);
    L.data.last = 0x00FF - 5; /* 235 bytes: 78 triples + 1 byte -> 156 readings, 39 frames */
    g = imd_frame_geometry_of(&L);
    CHECK_INT(g.readings, 156);
    CHECK_INT(g.frames, 39);
    CHECK_INT(g.trailing_bytes, 235 - 39 * 6);
    /* the F8 layout: 4896 data bytes, 8 channels: 408 frames, none trailing */
    L.data = (imd_range){0x00E0, 0x13FF};
    L.ram = (imd_range){0, 0x13FF};
    L.nchannels = 8;
    g = imd_frame_geometry_of(&L);
    CHECK_INT(g.frames, 408);
    CHECK_INT(g.trailing_bytes, 0);
    /* odd channel count: frames split triples */
    L.nchannels = 3;
    g = imd_frame_geometry_of(&L);
    CHECK_INT(g.frames, 4896 / 3 * 2 / 3);
}

static void test_reserved_straddle(void)
{
    /* a reserved region placed so that a reading pair's 3 bytes straddle it:
     * data 0x10.., pair k=1 occupies stream bytes 3,4,5 = addresses 0x13, 0x14
     * and (after the reserved 0x15-0x1C) 0x1D */
    imd_layout L = small_layout();
    L.reserved[0] = (imd_range){0x0015, 0x001C};
    L.nreserved = 1;
    imd_frame_geometry g = imd_frame_geometry_of(&L);
    CHECK_INT(g.data_bytes, 240 - 8);
    int nframes = (int)g.frames;
    int *codes = malloc(sizeof(int) * (size_t)nframes * 4);
    for (int i = 0; i < nframes * 4; i++)
        codes[i] = (i * 797 + 13) % 4096;
    uint8_t ram[256];
    memset(ram, 0xEE, sizeof ram); /* housekeeping bytes: must never be read */
    CHECK_INT(imd_pack_frames(&L, codes, (uint64_t)nframes, ram, NULL), IMD_OK);
    for (int a = 0x15; a <= 0x1C; a++)
        CHECK_INT(ram[a], 0xEE);
    uint8_t expect[3];
    imd_pack_pair(codes[2], codes[3], expect);
    CHECK_INT(ram[0x13], expect[0]);
    CHECK_INT(ram[0x14], expect[1]);
    CHECK_INT(ram[0x1D], expect[2]);

    imd_image img = clean_image(&L, ram);
    imd_frame_reader r;
    imd_frame_reader_init(&r, &L, &img, 0);
    int code[IMD_MAX_CHANNELS], flags[IMD_MAX_CHANNELS], bad = 0, k = 0;
    while (imd_frame_next(&r, code, flags)) {
        for (int c = 0; c < 4; c++)
            bad += code[c] != codes[k * 4 + c] || flags[c] != 0;
        k++;
    }
    CHECK_INT(k, nframes);
    CHECK_INT(bad, 0);
    imd_image_free(&img);
    free(codes);
}

static void test_missing_and_suspect_bytes(void)
{
    imd_layout L = small_layout();
    uint8_t ram[256] = {0};
    int codes[8] = {100, 200, 300, 400, 500, 600, 700, 800};
    imd_pack_frames(&L, codes, 2, ram, NULL);
    imd_image img = clean_image(&L, ram);
    img.state[1] = IMD_BYTE_MISSING; /* the middle byte of pair 0: both readings gone */
    img.state[5] = IMD_BYTE_SUSPECT; /* the last byte of pair 1: only its second reading */
    imd_frame_reader r;
    imd_frame_reader_init(&r, &L, &img, 0);
    int code[IMD_MAX_CHANNELS], flags[IMD_MAX_CHANNELS];
    CHECK(imd_frame_next(&r, code, flags));
    CHECK_INT(code[0], -1);
    CHECK_INT(flags[0], IMD_FLAG_MISSING);
    CHECK_INT(code[1], -1);
    CHECK_INT(flags[1], IMD_FLAG_MISSING);
    CHECK_INT(code[2], 300);
    CHECK_INT(flags[2], 0);
    CHECK_INT(code[3], 400);
    CHECK_INT(flags[3], IMD_FLAG_SUSPECT);
    imd_image_free(&img);
}

static void test_fault_filter(void)
{
    imd_layout L = small_layout();
    imd_frame_geometry g = imd_frame_geometry_of(&L);
    int n = (int)g.frames * 4;
    int *truth = malloc(sizeof(int) * (size_t)n), *faulty = malloc(sizeof(int) * (size_t)n);
    for (int i = 0; i < n; i++) { /* smooth signals around mid-scale */
        int frame = i / 4;
        truth[i] = 2048 + (int)(120 * sin(0.3 * frame + i % 4));
    }
    memcpy(faulty, truth, sizeof(int) * (size_t)n);
    /* inject the fault (+256) into every third reading of r and ax, everywhere:
     * the filter must undo it inside the region and leave it outside */
    int injected_in = 0, injected_out = 0;
    for (int i = 0; i < n; i += 1) {
        int c = i % 4, frame = i / 4;
        if ((c == 2 || c == 3) && frame % 3 == 1) {
            faulty[i] += 256;
            /* stream byte of reading i: i/2*3 (+1 for the second); in region? */
            uint64_t b0 = L.data.first + (uint64_t)(i / 2 * 3 + i % 2);
            int in = (b0 >= 0x80 && b0 <= 0x9F) || (b0 + 1 >= 0x80 && b0 + 1 <= 0x9F);
            injected_in += in;
            injected_out += !in;
        }
    }
    /* and into channel q (not a fault channel) inside the region: must stay */
    int q_index = -1;
    for (int i = 0; i < n; i++) {
        uint64_t b0 = L.data.first + (uint64_t)(i / 2 * 3 + i % 2);
        if (i % 4 == 1 && b0 >= 0x80 && b0 <= 0x9F) {
            q_index = i;
            faulty[i] += 256;
            break;
        }
    }
    CHECK(q_index >= 0);
    CHECK(injected_in > 0);
    CHECK(injected_out > 0);
    uint8_t ram[256] = {0};
    CHECK_INT(imd_pack_frames(&L, faulty, g.frames, ram, NULL), IMD_OK);
    imd_image img = clean_image(&L, ram);

    imd_frame_reader r;
    imd_frame_reader_init(&r, &L, &img, 1);
    int code[IMD_MAX_CHANNELS], flags[IMD_MAX_CHANNELS], k = 0, wrong = 0, flagged = 0, extra = 0;
    while (imd_frame_next(&r, code, flags)) {
        if (k * 4 + 3 >= n) { /* more frames than were packed */
            extra++;
            break;
        }
        for (int c = 0; c < 4; c++) {
            int i = k * 4 + c;
            uint64_t b0 = L.data.first + (uint64_t)(i / 2 * 3 + i % 2);
            int in = (b0 >= 0x80 && b0 <= 0x9F) || (b0 + 1 >= 0x80 && b0 + 1 <= 0x9F);
            int want = (in && (c == 2 || c == 3)) ? truth[i] : faulty[i];
            wrong += code[c] != want;
            flagged += (flags[c] & IMD_FLAG_FAULT) != 0;
            wrong += ((flags[c] & IMD_FLAG_FAULT) != 0) != (faulty[i] != truth[i] && in &&
                                                             (c == 2 || c == 3));
        }
        k++;
    }
    CHECK_INT(extra, 0);
    CHECK_INT(wrong, 0);
    CHECK_INT(flagged, injected_in);
    CHECK_INT(r.stats.corrected[2] + r.stats.corrected[3], injected_in);
    CHECK_INT(r.stats.corrected[0] + r.stats.corrected[1], 0);

    /* the filter off: codes as stored */
    imd_frame_reader_init(&r, &L, &img, 0);
    k = wrong = extra = 0;
    while (imd_frame_next(&r, code, flags)) {
        if (k * 4 + 3 >= n) {
            extra++;
            break;
        }
        for (int c = 0; c < 4; c++)
            wrong += code[c] != faulty[k * 4 + c] || flags[c];
        k++;
    }
    CHECK_INT(extra, 0);
    CHECK_INT(wrong, 0);
    imd_image_free(&img);
    free(truth);
    free(faulty);
}

static void test_fault_check_rule(void)
{
    imd_layout L = small_layout();
    int ref = 0, have = 0, outcome;
    /* no reference yet: left as read, reported */
    CHECK_INT(imd_fault_check(&L, &ref, &have, 2500, 1, &outcome), 2500);
    CHECK_INT(outcome, -1);
    CHECK_INT(ref, 2500);
    /* exactly the threshold above: not a fault (more than the threshold is) */
    CHECK_INT(imd_fault_check(&L, &ref, &have, 2660, 1, &outcome), 2660);
    CHECK_INT(outcome, 0);
    CHECK_INT(imd_fault_check(&L, &ref, &have, 2821, 1, &outcome), 2821 - 256);
    CHECK_INT(outcome, 1);
    CHECK_INT(ref, 2660); /* a corrected reading is no reference */
    /* outside the region: never corrected, and becomes the reference */
    CHECK_INT(imd_fault_check(&L, &ref, &have, 3500, 0, &outcome), 3500);
    CHECK_INT(outcome, 0);
    CHECK_INT(ref, 3500);
    /* missing readings pass through */
    CHECK_INT(imd_fault_check(&L, &ref, &have, -1, 1, &outcome), -1);
    CHECK_INT(ref, 3500);
}

int main(void)
{
    test_pack_all_codes();
    test_geometry();
    test_reserved_straddle();
    test_missing_and_suspect_bytes();
    test_fault_filter();
    test_fault_check_rule();
    return TEST_REPORT();
}
