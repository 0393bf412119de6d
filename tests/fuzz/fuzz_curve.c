/* The calibration-curve reader: any bytes as a curve file, then the curve
 * evaluated both ways across its range. */
#include <gsl/gsl_errno.h>
#include <math.h>

#include "fuzz.h"
#include "imd_curve.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gsl_set_error_handler_off();
    const char *path = fuzz_file(data, size, ".csv");
    if (!path)
        return 0;
    imd_curve c;
    imd_err err = {0};
    if (imd_curve_read(&c, path, &err) == IMD_OK) {
        imd_hysteresis h;
        imd_hysteresis_init(&h);
        for (int d = 0; d < 2; d++) {
            const imd_branch *b = &c.branch[d];
            for (int k = 0; k <= 8; k++) {
                double y = b->out_lo + (b->out_hi - b->out_lo) * k / 8, x, y2;
                imd_curve_input(&c, &h, y, &x);
                if (imd_branch_input(b, y, &x) == 0)
                    imd_branch_output(b, x, &y2);
            }
        }
        imd_curve_free(&c);
    }
    remove(path);
    return 0;
}
