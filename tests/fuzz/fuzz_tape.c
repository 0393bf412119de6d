/* The tape-listing parser and everything after it: any bytes, fed in two
 * chunks split where the input says, through reconciliation and frames. */
#include <string.h>

#include "fuzz.h"
#include "imd_decode.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    imd_layout L;
    memset(&L, 0, sizeof L);
    L.ram = (imd_range){0x0000, 0x13FF};
    L.data = (imd_range){0x00E0, 0x13FF};
    L.reserved[0] = (imd_range){0x03B0, 0x0420};
    L.nreserved = 1;
    L.rate_hz = 10;
    L.adc_bits = 12;
    L.nchannels = 8;
    for (int c = 0; c < 8; c++) {
        snprintf(L.channel[c], sizeof L.channel[c], "c%d", c);
        L.mux[c] = 8 + c;
    }
    L.fault_region = (imd_range){0x0800, 0x09FF};
    L.fault_channel[2] = L.fault_channel[3] = L.fault_channel[5] = 1;
    L.fault_threshold = 160;
    L.fault_added = 256;

    imd_tape t;
    imd_err err = {0};
    if (imd_tape_init(&t, &L, &err))
        return 0;
    size_t split = size ? data[0] % (size + 1) : 0;
    imd_tape_feed(&t, data, split, &err);
    imd_tape_feed(&t, data + split, size - split, &err);
    imd_tape_finish(&t, &err);
    if (t.data_lines) {
        imd_image img;
        if (imd_tape_reconcile(&t, &img, &err) == IMD_OK) {
            imd_frame_reader r;
            imd_frame_reader_init(&r, &L, &img, 1);
            int code[IMD_MAX_CHANNELS], flags[IMD_MAX_CHANNELS];
            while (imd_frame_next(&r, code, flags))
                for (int c = 0; c < 8; c++)
                    if (code[c] < -1 || code[c] > 4095)
                        __builtin_trap(); /* a code out of range is a bug */
            imd_image_free(&img);
        }
    }
    imd_tape_free(&t);
    return 0;
}
