/* The CSV stream reader: any bytes, every row, every cell as a number; the same
 * bytes as a canopy coefficient table. */
#include "fuzz.h"
#include "imd_model.h"
#include "imd_stream.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *fp = fmemopen((void *)data, size, "rb");
    if (!fp)
        return 0;
    imd_in in;
    imd_err err = {0};
    if (imd_in_open_file(&in, fp, "fuzz", &err) == IMD_OK) {
        imd_in_meta(&in, "rate_hz");
        while (imd_in_row(&in, &err) > 0)
            for (size_t c = 0; c < in.ncols; c++) {
                double x;
                int missing;
                imd_in_double(&in, c, &x, &missing, &err);
            }
        imd_in_close(&in);
    }
    fclose(fp);
    const char *path = fuzz_file(data, size, ".csv");
    if (path) {
        imd_canopy_table table;
        if (imd_canopy_read(&table, path, &err) == IMD_OK)
            imd_canopy_free(&table);
        remove(path);
    }
    return 0;
}
