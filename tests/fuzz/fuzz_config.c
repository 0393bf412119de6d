/* The configuration readers: any bytes as a layout file, as a calibration
 * set (whose table and curve paths then lead nowhere), as a drop's
 * reduction configuration and as a synthetic drop's configuration. */
#include "fuzz.h"
#include "imd_calib.h"
#include "imd_kin.h"
#include "imd_layout.h"
#include "imd_synth.h"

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
    imd_synth_config syn;
    imd_synth_config_read(&syn, path, &err);
    remove(path);
    return 0;
}
