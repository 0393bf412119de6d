/* Layout files: the shipped F8 layout, and every way a layout can be wrong. */
#include <stdlib.h>

#include "imd_layout.h"
#include "imd_test.h"

static const char *write_file(const char *text)
{
    return imd_test_file("imd_test_layout.ini", text);
}

static void test_f8_layout(void)
{
    imd_layout L;
    imd_err err = {0};
    CHECK_INT(imd_layout_read(&L, IMD_CALIB_DIR "/f8-layout.ini", &err), IMD_OK);
    CHECK_INT(L.ram.first, 0x0000);
    CHECK_INT(L.ram.last, 0x13FF);
    CHECK_INT(L.data.first, 0x00E0);
    CHECK_INT(L.data.last, 0x13FF);
    CHECK_INT(L.nreserved, 0);
    CHECK_NEAR(L.rate_hz, 10, 0);
    CHECK_INT(L.nchannels, 8);
    CHECK_STR(L.channel[0], "p");
    CHECK_STR(L.channel[6], "dp");
    CHECK_INT(L.mux[0], 8);
    CHECK_INT(L.mux[7], 15);
    CHECK_INT(L.fault_region.first, 0x0800);
    CHECK_INT(L.fault_region.last, 0x09FF);
    CHECK_INT(L.fault_channel[2] + L.fault_channel[3] + L.fault_channel[5], 3);
    CHECK_INT(L.fault_channel[0] + L.fault_channel[1] + L.fault_channel[4], 0);
    CHECK_INT(L.fault_threshold, 160);
    CHECK_INT(L.fault_added, 256);
    CHECK_INT(imd_layout_data_bytes(&L), 4896);
}

#define GOOD_MEMORY "[memory]\nram = 0x0000-0x13FF\ndata = 0x00E0-0x13FF\n"
#define GOOD_SCAN "[scan]\nrate_hz = 10\nadc_bits = 12\nchannels = p q r\nmux = 8 9 10\n"
#define GOOD_FAULT "[fault]\nregion = 0x0800-0x09FF\nchannels = r\nthreshold_counts = 160\nadded_counts = 256\n"

static void expect(const char *text, imd_status want, long line, const char *cause)
{
    imd_layout L;
    imd_err err = {0};
    imd_status s = imd_layout_read(&L, write_file(text), &err);
    CHECK_INT(s, want);
    if (want == IMD_OK)
        return;
    CHECK_INT(err.line, line);
    if (!strstr(err.msg, cause))
        fprintf(stderr, "  message was: %s\n", err.msg);
    CHECK(strstr(err.msg, cause) != NULL);
    CHECK(strstr(err.file, "imd_test_layout.ini") != NULL);
}

static void test_errors(void)
{
    expect(GOOD_MEMORY GOOD_SCAN GOOD_FAULT, IMD_OK, 0, "");
    expect(GOOD_MEMORY "reserved = 0x0100-0x010F, 0x03B0-0x0420\n" GOOD_SCAN GOOD_FAULT, IMD_OK,
           0, "");
    expect("[memory]\nram = 0x0000-0x13FF\ndata = 0x00E0-0x13FF\n" GOOD_SCAN GOOD_FAULT
           "[extra]\nthing = 1\n",
           IMD_EINPUT, 15, "[extra] thing: unknown key");
    expect("[memory]\nram = 0x13FF-0x0000\n", IMD_EINPUT, 2, "not an address range");
    expect("[memory]\nram = lots\n", IMD_EINPUT, 2, "not an address range");
    expect(GOOD_MEMORY "[scan]\nrate_hz = -10\n", IMD_EINPUT, 5, "not a positive rate");
    expect(GOOD_MEMORY "[scan]\nrate_hz = 0x1p3\n", IMD_EINPUT, 5, "'0x1p3' is not a positive rate");
    expect(GOOD_MEMORY "[scan]\nrate_hz = infinity\n", IMD_EINPUT, 5, "not a positive rate");
    expect(GOOD_MEMORY "[scan]\nadc_bits = 14\n", IMD_EINPUT, 5, "12-bit");
    expect(GOOD_MEMORY "[scan]\nchannels = p P\n", IMD_EINPUT, 5, "'P' is not a name");
    expect(GOOD_MEMORY "[scan]\nchannels = p p\n", IMD_EINPUT, 5, "named twice");
    expect(GOOD_MEMORY "[scan]\nmux = 8 x\n", IMD_EINPUT, 5, "'x' is not a multiplexer");
    expect(GOOD_MEMORY GOOD_SCAN "[fault]\nchannels = ax\n", IMD_EINPUT, 10,
           "'ax' is not one of the scanned");
    expect(GOOD_MEMORY GOOD_SCAN "[fault]\nthreshold_counts = 0\n", IMD_EINPUT, 10,
           "not a count");
    expect(GOOD_MEMORY "ram = 0x0-0x1\n" GOOD_SCAN GOOD_FAULT, IMD_EINPUT, 4, "[memory] ram: given twice");
    expect(GOOD_MEMORY GOOD_SCAN, IMD_EINPUT, 0, "missing key [fault] region");
    expect("[memory]\nram = 0x0000-0x13FF\ndata = 0x00E0-0x1FFF\n" GOOD_SCAN GOOD_FAULT,
           IMD_EINPUT, 0, "data lies outside ram");
    expect("[memory]\nram = 0x0000-0x13FF\ndata = 0x00E0-0x13FF\nreserved = 0x0010-0x0020\n" GOOD_SCAN
           GOOD_FAULT, IMD_EINPUT, 0, "outside data");
    expect("[memory]\nram = 0x0000-0x13FF\ndata = 0x00E0-0x13FF\nreserved = 0x0100-0x0200 0x0150\n"
           GOOD_SCAN GOOD_FAULT, IMD_EINPUT, 0, "overlap");
    expect(GOOD_MEMORY "[scan]\nrate_hz = 10\nadc_bits = 12\nchannels = p q r\nmux = 8 9\n" GOOD_FAULT,
           IMD_EINPUT, 0, "2 numbers for 3 channels");
    expect(GOOD_MEMORY "this is not ini\n", IMD_EINPUT, 4, "not a [section] or key = value line");

    /* what cannot be a recorder: 9 hex digits of address (the size wrapped to 0 and the
     * tools overflowed a 1-byte buffer), more than 64 MiB (4 GiB allocated and stalled), a
     * data range that holds no frame (it decoded to nothing with status 0) */
    expect("[memory]\nram = 0x0-0xFFFFFFFFFFFFFFFF\n", IMD_EINPUT, 2, "at most 8 hex digits");
    expect("[memory]\nram = 0x0-0x100000000\n", IMD_EINPUT, 2, "at most 8 hex digits");
    expect("[memory]\nram = 0x00000000-0xFFFFFFFF\n", IMD_EINPUT, 2, "spans more than 64 MiB");
    expect("[memory]\nram = 0x0-0x4000000\n", IMD_EINPUT, 2, "spans more than 64 MiB");
    expect("[memory]\nram = 0x0-0x3FFFFFF\ndata = 0x0-0x3FFFFFF\n" GOOD_SCAN GOOD_FAULT, IMD_OK, 0,
           "");
    expect(GOOD_MEMORY "reserved = 0x00E0-0x13FF\n" GOOD_SCAN GOOD_FAULT, IMD_EINPUT, 0,
           "0 data bytes outside the reserved regions hold no whole frame of 3 channels");
    expect(GOOD_MEMORY "reserved = 0x00E4-0x13FF\n" GOOD_SCAN GOOD_FAULT, IMD_EINPUT, 0,
           "4 data bytes"); /* 2 readings of 3 channels */
    expect(GOOD_MEMORY "reserved = 0x00E5-0x13FF\n" GOOD_SCAN GOOD_FAULT, IMD_OK, 0, "");

    imd_layout L;
    imd_err err = {0};
    CHECK_INT(imd_layout_read(&L, "/nonexistent/layout.ini", &err), IMD_EIO);
    CHECK(strstr(err.msg, "cannot open") != NULL);
    /* /dev/zero was read for ever */
    CHECK_INT(imd_layout_read(&L, "/dev/zero", &err), IMD_EINPUT);
    CHECK_STR(err.msg, "a device, not a layout file");
}

static void test_walk(void)
{
    imd_layout L;
    memset(&L, 0, sizeof L);
    L.ram = (imd_range){0, 0xFF};
    L.data = (imd_range){0x10, 0x2F};
    L.reserved[0] = (imd_range){0x10, 0x11};
    L.reserved[1] = (imd_range){0x20, 0x2E};
    L.nreserved = 2;
    imd_data_walk w = {0};
    uint64_t a, n = 0, first = 0, last = 0;
    while (imd_data_next(&L, &w, &a)) {
        if (!n)
            first = a;
        last = a;
        CHECK(!imd_layout_reserved(&L, a));
        n++;
    }
    CHECK_INT(n, imd_layout_data_bytes(&L));
    CHECK_INT(n, 0x20 - 0x12 + 1);
    CHECK_INT(first, 0x12);
    CHECK_INT(last, 0x2F);
}

int main(void)
{
    test_f8_layout();
    test_errors();
    test_walk();
    return TEST_REPORT();
}
