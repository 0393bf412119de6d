/* The configuration readers: any bytes as a layout file, as a calibration
 * set (whose table and curve paths then lead nowhere), as a drop's
 * reduction configuration, as a synthetic drop's configuration, as a model
 * configuration (its table path leads nowhere, or to the file itself) and as
 * kin's initial conditions. */
#include "fuzz.h"
#include "imd_calib.h"
#include "imd_kin.h"
#include "imd_layout.h"
#include "imd_model.h"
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
    if (imd_synth_config_read(&syn, path, &err) == IMD_OK)
        imd_synth_config_free(&syn); /* the [model] file's path */
    imd_model model;
    if (imd_model_read(&model, path, &err) == IMD_OK)
        imd_model_free(&model);
    imd_sim_ic ic;
    imd_sim_ic_read(&ic, path, &err);
    remove(path);
    return 0;
}
