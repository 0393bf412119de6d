/* synth: a synthetic drop with known truth: tape listing and truth (docs/synth.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "imd_listing.h"
#include "imd_stream.h"
#include "imd_synth.h"
#include "imd_tool.h"

static const imd_opt options[] = {
    {"config", 'c', "FILE", NULL, "the synthetic drop: motion or model, biases, noise, seed, faults (required)"},
    {"drop", 'd', "FILE", NULL, "the drop's reduction configuration, as kin reads it (required)"},
    {"truth", 't', "FILE", NULL, "write the truth: kinematics, sensor inputs, codes before and after the fault"},
    {"layout", 'l', "FILE", IMD_DATADIR "calib/f8-layout.ini", "recorder layout"},
    {"set", 's', "FILE", IMD_DATADIR "calib/accel-pre-gyro-post.ini",
     "calibration set whose curves the inputs go back through (calib's default set)"},
    {"copies", 0, "N", "2", "dumps in the listing"},
    {"eol", 0, "END", "crlfnul", "line end: crlfnul, crlf, lf, cr or lfcr"},
    {"parity", 0, "KIND", "none", "parity bit: none, even, odd or mark"},
    {"damage", 0, "LIST", NULL, "damage lines: DUMP:ADDR:KIND,... (as encode)"},
};

static const imd_tool_doc doc = {
    .name = "synth",
    .version = IMD_VERSION,
    .purpose = "synth - make a synthetic drop with known truth: a tape listing and its truth",
    .synopsis = "--config FILE --drop FILE [OPTION]...",
    .description =
        "Flies the drop: the seed's parachute model from release (the configuration's [model]: "
        "a sim model file and the body rates at release, the drop configuration's initial angles "
        "and pendulum state), or a prescribed motion of the store ([motion]: swinging, spinning, "
        "descending: analytic Euler angles and inertial velocity, consistent with the pendulum "
        "initial condition that kin assumes). Computes each sensor's true input: the body rates, the specific force at "
        "each accelerometer's position with its lever arm and gravity, the Pitot pressure from "
        "the axial airspeed with F1, F2 and the air density. Adds biases and seeded Gaussian "
        "noise, goes backwards through the calibration curves with hysteresis and through the "
        "acquisition table to 12-bit codes, optionally injects the bit-8 fault, packs the codes "
        "into the recorder's memory and writes the tape listing to standard output.\n\n"
        "With --truth the truth goes beside it: the kinematics (Euler angles, rates, the body "
        "velocity of O and the trajectory of the drop configuration's reference point), the "
        "true sensor inputs, and every code before and after the fault. The same files and seed "
        "give the same bytes." IMD_DATADIR_DOC,
    .exit_status = "0 the listing was written\n"
                   "1 the listing was written with fewer bit-8 faults than [faults] count asked "
                   "(no more readings could take one)\n" IMD_EXIT_STATUS_COMMON,
    .examples = "$ synth -c drops/demo/synth.ini -d drops/demo/demo.ini -t demo.truth.csv > demo.lst",
    .see_also = "encode(1), decode(1), kin(1), docs/synth.md",
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

static imd_status write_truth(const char *path, const imd_synth_config *c, const imd_layout *L,
                              const imd_synth_truth *tr, const char *history, imd_err *err)
{
    FILE *fp = imd_tool_file_open(path, err);
    if (!fp)
        return IMD_EIO;
    imd_out out;
    imd_status s = imd_out_init(&out, fp, path, err);
    if (s) {
        fclose(fp);
        return s;
    }
    char summary[128];
    snprintf(summary, sizeof summary, "truth of a synthetic drop: frames=%llu faults=%d",
             (unsigned long long)tr->frames, tr->nfaults);
    imd_out_history(&out, doc.name, doc.version, history, summary);
    imd_out_meta(&out, "title", "%s", c->title[0] ? c->title : "SYNTHETIC");
    imd_out_meta(&out, "rate_hz", "%.17g", L->rate_hz);
    imd_out_meta(&out, "synth.seed", "%lu", c->seed);
    if (c->model_file)
        imd_out_meta(&out, "synth.model", "%s", c->model_file);
    static const char *const fixed[] = {"t_s", "phi_deg", "theta_deg", "psi_deg", "p_rad_s",
                                        "q_rad_s", "r_rad_s", "u_O_m_s", "v_O_m_s", "w_O_m_s",
                                        "X_P_m", "Y_P_m", "Z_P_m", "ax_m_s2", "ay_m_s2",
                                        "az_m_s2", "dp_mmH2O"};
    enum { NFIXED = sizeof fixed / sizeof fixed[0] };
    const char *names[NFIXED + 2 * IMD_MAX_CHANNELS];
    char buf[2 * IMD_MAX_CHANNELS][40];
    int nn = 0, nb = 0;
    for (size_t i = 0; i < NFIXED; i++)
        names[nn++] = fixed[i];
    for (int ch = 0; ch < L->nchannels; ch++) {
        snprintf(buf[nb], sizeof buf[0], "%s_code_true", L->channel[ch]);
        names[nn++] = buf[nb++];
        snprintf(buf[nb], sizeof buf[0], "%s_code_listed", L->channel[ch]);
        names[nn++] = buf[nb++];
    }
    imd_out_header(&out, names, (size_t)nn);
    const imd_flight *f = &tr->flight;
    const double d = 180 / M_PI;
    for (uint64_t i = 0; i < tr->frames; i++) {
        double row[] = {f->t[i], f->euler[0][i] * d, f->euler[1][i] * d, f->euler[2][i] * d,
                        f->rate[0][i], f->rate[1][i], f->rate[2][i], f->vel[0][i],
                        f->vel[1][i], f->vel[2][i], f->pos[0][i], f->pos[1][i], f->pos[2][i],
                        f->input[3][i], f->input[4][i], f->input[5][i], f->input[6][i]};
        for (size_t k = 0; k < sizeof row / sizeof row[0]; k++)
            imd_out_double(&out, row[k]);
        for (int ch = 0; ch < L->nchannels; ch++) {
            imd_out_int(&out, tr->codes[i * (uint64_t)L->nchannels + (uint64_t)ch]);
            imd_out_int(&out, tr->faulty[i * (uint64_t)L->nchannels + (uint64_t)ch]);
        }
        imd_out_end_row(&out);
    }
    s = imd_out_flush(&out, err);
    imd_out_free(&out);
    if (fclose(fp) != 0 && !s)
        s = imd_err_set(err, IMD_EIO, path, 0, "write failed");
    return s;
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_synth_config cfg = {0};
    imd_kin_config drop;
    imd_layout layout;
    imd_calib_set set = {0};
    imd_synth_truth truth = {0};
    uint8_t *ram = NULL;
    imd_damage damage[64];
    imd_listing_style style = imd_listing_style_f8();
    long copies = 2;
    int eol = 0, parity = 0;
    char *layout_path = imd_tool_path(&doc, &args, "layout", &err);
    char *set_path = layout_path ? imd_tool_path(&doc, &args, "set", &err) : NULL;

    if (!imd_arg_given(&doc, &args, "config") || !imd_arg_given(&doc, &args, "drop")) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--config FILE and --drop FILE are required");
        goto fail;
    }
    if (imd_arg_long(&doc, &args, "copies", 1, 16, &copies, &err) ||
        imd_arg_choice(&doc, &args, "eol", imd_eol_words, &eol, &err) ||
        imd_arg_choice(&doc, &args, "parity", imd_parity_words, &parity, &err) ||
        (imd_arg_given(&doc, &args, "damage") &&
         imd_damage_parse(imd_arg_str(&doc, &args, "damage"), damage, 64, &style.ndamage, &err)) ||
        (imd_arg_given(&doc, &args, "truth") &&
         imd_writable_any(imd_arg_str(&doc, &args, "truth"), "the truth", &err)))
        goto fail;
    if (imd_synth_config_read(&cfg, imd_arg_str(&doc, &args, "config"), &err) ||
        imd_kin_config_read(&drop, imd_arg_str(&doc, &args, "drop"), &err) ||
        !set_path || imd_layout_read(&layout, layout_path, &err) ||
        imd_calib_read(&set, set_path, &err) ||
        imd_synth_make(&cfg, &drop, &layout, &set, &truth, &err))
        goto fail;
    ram = calloc(layout.ram.last - layout.ram.first + 1, 1);
    if (!ram) {
        imd_err_set(&err, IMD_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    style.copies = (int)copies;
    style.eol = (imd_eol)eol;
    style.parity = (imd_parity)parity;
    style.damage = damage;
    style.title = cfg.title[0] ? cfg.title : "SYNTHETIC DROP";
    if (imd_pack_frames(&layout, truth.faulty, truth.frames, ram, &err) ||
        imd_tool_write_listing(&layout, ram, &style, &err))
        goto fail;
    if (imd_arg_given(&doc, &args, "truth") &&
        write_truth(imd_arg_str(&doc, &args, "truth"), &cfg, &layout, &truth, args.history,
                    &err))
        goto fail;
    fprintf(stderr, "synth: %llu frames, %d faults injected, %ld saturated readings\n",
            (unsigned long long)truth.frames, truth.nfaults, truth.saturated);
    status = IMD_EXIT_OK;
    if (truth.nfaults < cfg.faults) { /* never fewer than asked without a word */
        fprintf(stderr, "synth: %d of the %d faults asked were injected: no more readings of "
                        "the fault channels in the fault region can take +%d\n",
                truth.nfaults, cfg.faults, layout.fault_added);
        status = IMD_EXIT_PARTIAL;
    }
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    free(layout_path);
    free(set_path);
    free(ram);
    imd_synth_free(&truth);
    imd_synth_config_free(&cfg);
    imd_calib_free(&set);
    imd_args_free(&args);
    return status;
}
