/* The configuration readers: any bytes as a layout file, as a calibration
 * set (whose table and curve paths then lead nowhere) and as a drop's
 * reduction configuration. */
#include "fuzz.h"
#include "imd_calib.h"
#include "imd_kin.h"
#include "imd_layout.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".ini");
    if (!path)
        return 0;
    imd_layout L;
    imd_err err = {0};
    imd_layout_read(&L, path, &err);
    imd_calib_set set;
    if (imd_calib_read(&set, path, &err) == IMD_OK)
        imd_calib_free(&set);
    imd_kin_config kin;
    imd_kin_config_read(&kin, path, &err);
    remove(path);
    return 0;
}
