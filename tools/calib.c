/* calib: raw codes -> physical units through the seed's calibration curves (docs/calib.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "imd_calib.h"
#include "imd_tool.h"

static const imd_opt options[] = {
    {"set", 's', "SET", "accel-pre-gyro-post",
     "calibration set: a shipped set's name, 'accel-pre-gyro-post' (the seed's reduction: Table "
     "C4.7's accelerometers, the post-trial gyros) or 'post-trial', or the path of a set file"},
    {"calib-dir", 0, "DIR", IMD_DATADIR "calib", "where the shipped sets are (NAME.ini)"},
    {"dp-zero", 0, "VOLTS", NULL, "the Pitot transducer's zero offset for this drop, in volts"},
    {"dp-zero-from", 0, "STREAM", NULL,
     "measure the Pitot zero as the mean of a ground-run codes stream (decode's output)"},
    {"direction", 0, "RULE", "turns",
     "how each reading's hysteresis branch is chosen: 'turns' (the input's turning points, "
     "found from the whole record) or 'previous' (the seed's rule: against the previous reading)"},
    {"quiet", 'q', NULL, NULL, "no summary on standard error"},
};

static const imd_tool_doc doc = {
    .name = "calib",
    .version = IMD_VERSION,
    .purpose = "calib - convert raw codes to rad/s, m/s^2 and mm of water through the calibration curves",
    .synopsis = "[OPTION]... [STREAM]",
    .description =
        "Reads decode's stream (STREAM, or standard input) and writes the same frames in "
        "physical units: p q r in rad/s, ax ay az in m/s^2, the Pitot-static pressure in mm of "
        "water and Pa, the spare channel in volts. Other columns (t_s) pass through; the flags "
        "are carried and calib's own added.\n\n"
        "Two stages (seed Sec. 3.8.1, App. C4): the acquisition system turns a code into volts "
        "by its multiplexer channel's zero offset and scale (Table C4.9); then each sensor's "
        "hysteresis curve is inverted on the branch of the input's direction. By default "
        "(--direction turns) the direction comes from the input's turning points, found from "
        "the record: each reading is inverted on both branches, the turns are the extremes of "
        "their midpoint confirmed by a fall of several times its noise, and each is placed "
        "where the inputs read come out smoothest; where the noise hides the loop, or the input "
        "stands still while its branch changes, a reading weighs both branches by its chance "
        "of each, read from its neighbours' readings, and a swing of a few readings' period "
        "hidden by the noise takes the branches of the smoothest sequence over its span. A "
        "reading is decided 1023 readings later, so rows wait that long (memory is flat). With "
        "--direction previous, the seed's rule: "
        "each reading against the previous one of the same channel (a reading equal to the "
        "previous keeps the last direction; the first takes the mean of the two branches).\n\n"
        "The Pitot channel has its zero offset subtracted (--dp-zero, --dp-zero-from; 0 V when "
        "neither is given, said in the metadata) and a least-squares scale applied; the shipped "
        "scale is the Setra 239E's nominal one.\n\n"
        "A code of 0 or 4095 is a saturated converter, not a measurement: the value is left "
        "empty and flagged X. An output outside a curve's calibrated range is never "
        "extrapolated: the value is left empty and flagged R. Missing readings stay missing."
        IMD_DATADIR_DOC,
    .exit_status = "0 every reading converted\n"
                   "1 some readings missing, suspect, saturated or out of range: the output is "
                   "complete, and flagged\n" IMD_EXIT_STATUS_COMMON,
    .examples = "$ decode drops/demo/demo.lst | calib > demo.si.csv\n"
                "$ decode -q drops/demo/demo.lst > demo.codes.csv\n"
                "$ calib --set post-trial --dp-zero 0.012 demo.codes.csv > demo.post-trial.csv",
    .operand = "stream",
    .see_also = "decode(1), docs/calib.md, calib/README.md",
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

static void print_summary(const imd_channel_map *map, const imd_calib_stats *st,
                          const char *name)
{
    fprintf(stderr, "calib: %s: %ld rows\n", name, st->rows);
    for (int c = 0; c < map->n; c++)
        fprintf(stderr, "calib: %-6s converted %ld, missing %ld, saturated %ld, out of range %ld\n",
                map->name[c], st->converted[c], st->missing[c], st->saturated[c], st->range[c]);
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_calib_set set = {0};
    imd_in in = {0};
    imd_out out = {0};
    imd_channel_map map;
    imd_calib_stats stats;
    char zero_source[1100] = "nominal: no zero given", *path = NULL;
    const char *which = imd_arg_str(&doc, &args, "set");

    /* a name without a folder or ".ini" is a shipped set's, in --calib-dir */
    size_t len = strlen(which);
    int named = !strchr(which, '/') && !(len >= 4 && strcmp(which + len - 4, ".ini") == 0);
    if (named) {
        char *dir = imd_tool_path(&doc, &args, "calib-dir", &err);
        size_t n = dir ? strlen(dir) + len + 6 : 0;
        path = dir ? malloc(n) : NULL;
        if (path)
            snprintf(path, n, "%s/%s.ini", dir, which);
        else if (dir)
            imd_err_set(&err, IMD_ENOMEM, NULL, 0, "out of memory");
        free(dir);
    } else {
        path = imd_tool_path(&doc, &args, "set", &err);
    }
    if (!path || imd_calib_read(&set, path, &err))
        goto fail;

    /* in the order of imd_direction_rule */
    int rule = IMD_DIRECTION_TURNS;
    if (imd_arg_choice(&doc, &args, "direction", "turns previous", &rule, &err))
        goto fail;
    imd_sensor *dp = imd_calib_sensor(&set, "dp");
    double zero = 0;
    if (imd_arg_given(&doc, &args, "dp-zero") && imd_arg_given(&doc, &args, "dp-zero-from")) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "give --dp-zero or --dp-zero-from, not both");
        goto fail;
    }
    if (imd_arg_double(&doc, &args, "dp-zero", -10, 10, &zero, &err))
        goto fail;
    if (imd_arg_given(&doc, &args, "dp-zero"))
        snprintf(zero_source, sizeof zero_source, "given");
    if (imd_arg_given(&doc, &args, "dp-zero-from")) {
        long n;
        const char *ground = imd_arg_str(&doc, &args, "dp-zero-from");
        if (imd_calib_mean_volts(&set, ground, "dp", &zero, &n, &err))
            goto fail;
        snprintf(zero_source, sizeof zero_source, "mean of %ld readings of %s", n, ground);
    }
    if (dp)
        dp->zero_V = zero;

    if (imd_in_open(&in, args.noperands ? args.operand[0] : NULL, &err) ||
        imd_channel_map_read(&in, &map, &err) || imd_out_init(&out, stdout, NULL, &err))
        goto fail;
    imd_out_provenance(&out, &in);
    imd_out_history(&out, doc.name, doc.version, args.history, "codes to physical units");
    const char *base = strrchr(path, '/'); /* no folder: the output must not depend on the host */
    imd_out_meta(&out, "calib.set", "%s (%s)", set.name[0] ? set.name : "-", base ? base + 1 : path);
    if (dp) {
        char v[32];
        imd_format_double(v, sizeof v, dp->zero_V);
        imd_out_meta(&out, "calib.dp_zero_V", "%s (%s)", v, zero_source);
        imd_format_double(v, sizeof v, dp->scale);
        imd_out_meta(&out, "calib.dp_scale_mmH2O_per_V", "%s", v);
    }
    if (imd_calib_stream(&set, &map, &in, &out, (imd_direction_rule)rule, &stats, &err) ||
        imd_out_flush(&out, &err))
        goto fail;
    if (!imd_arg_given(&doc, &args, "quiet")) {
        print_summary(&map, &stats, in.name);
        if (dp && !strncmp(zero_source, "nominal", 7))
            fprintf(stderr, "calib: no Pitot zero given: 0 V used (--dp-zero, --dp-zero-from)\n");
    }
    status = stats.flagged_rows ? IMD_EXIT_PARTIAL : IMD_EXIT_OK;
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    free(path);
    imd_out_free(&out);
    imd_in_close(&in);
    imd_calib_free(&set);
    imd_args_free(&args);
    return status;
}
