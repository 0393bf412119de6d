/* kin: calibrated signals -> Euler angles, velocities, trajectory, airspeed and the
 * simulator's initial conditions (docs/kin.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "imd_kin.h"
#include "imd_table.h"
#include "imd_tool.h"

static const imd_opt options[] = {
    {"drop", 'd', "FILE", NULL, "the drop's reduction configuration (drops/*.ini; required)"},
    {"step", 0, "S", NULL, "output step, instead of the configuration's (0.1 s in the seed)"},
    {"ic", 0, "FILE", NULL, "write the simulator's initial conditions to FILE"},
    {"ic-time", 0, "S", NULL, "time of the initial conditions, instead of the configuration's"},
    {"no-bias", 0, NULL, NULL, "leave out the configuration's bias corrections (applied upstream)"},
    {"integrator", 0, "NAME", "rk8pd",
     "rk8pd (Prince-Dormand 8(9), from sample to sample) or msadams (variable-order Adams, the "
     "seed's kind): GSL odeiv2 steppers, tolerances 1e-10"},
    {"plot", 'p', "PREFIX", NULL,
     "draw PREFIX.angles.svg, PREFIX.speeds.svg and PREFIX.trajectory.svg with gnuplot"},
    {"quiet", 'q', NULL, NULL, "no summary on standard error"},
};

static const imd_tool_doc doc = {
    .name = "kin",
    .version = IMD_VERSION,
    .purpose = "kin - Euler angles, velocities, trajectory and airspeed of a drop from its calibrated signals",
    .synopsis = "--drop FILE [OPTION]... [STREAM]",
    .description =
        "Reads calibrated signals (calib's stream, possibly through fftspec: t_s, p_rad_s, "
        "q_rad_s, r_rad_s, ax_m_s2, ay_m_s2, az_m_s2 and, if there, dp_mmH2O) and integrates the "
        "seed's kinematics (programme KIN, Sec. 3.8.5, App. C2): the Euler angles by Eqn 2.21 "
        "from the initial angles of the drop configuration, the body-axis velocity of the IMU's "
        "virtual origin O by Eqn C2.7 with each accelerometer's lever arm, gravity by C2.6 and "
        "the pendulum initial velocity of C2.8, and the trajectory of a reference point P by "
        "C2.9-C2.10, all with one integrator with error control (GSL odeiv2's rk8pd, stopping at "
        "every sample, where the interpolated inputs join; or msadams).\n\n"
        "The Pitot airspeed at the nose, w_N = F1 F2(t) sqrt(2 dp / rho) (Sec. 3.8.4), replaces "
        "w_O until the configuration's substitution time (C2.4), or always. A dp that is not "
        "positive gives no airspeed: never the root of a negative number.\n\n"
        "Output every step (0.1 s) until 0.2 s before the last sample, as in the seed, the "
        "samples after the configuration's touchdown time (if given) left out; with "
        "--ic the state at the initial-conditions time goes to a file for the simulator. The "
        "integration stops, and says so, where theta comes within 0.5 deg of +-90 deg, where the "
        "Euler angles of Eqn 2.21 are singular.",
    .exit_status = "0 done (rows where the airspeed was wanted and dp was not positive keep the "
                   "integrated w_O, flagged kin:N)\n"
                   "1 theta reached +-90 deg: the output stops there\n" IMD_EXIT_STATUS_COMMON,
    .examples = "$ decode drops/demo/demo.lst | calib | fftspec -m filter --lowpass dp_mmH2O=2.5 | kin --drop drops/demo/demo.ini --ic demo.ic.ini > demo.kin.csv",
    .operand = "stream",
    .see_also = "calib(1), fftspec(1), docs/kin.md",
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

typedef struct sinks {
    imd_out *out, *copy; /* the stream, and a copy for the pictures */
} sinks;

static int write_one(const imd_kin_state *s, imd_out *out);

static int write_row(const imd_kin_state *s, void *user)
{
    sinks *k = user;
    return write_one(s, k->out) || (k->copy && write_one(s, k->copy));
}

static int write_one(const imd_kin_state *s, imd_out *out)
{
    const double d = 180 / M_PI;
    double v[] = {s->t, s->phi * d, s->theta * d, s->psi * d, s->p, s->q, s->r, s->u, s->v, s->w,
                  s->X, s->Y, s->Z, s->uP, s->vP, s->wP, s->Vcp, s->alpha_cp * d, s->beta_cp * d,
                  s->Vnose, s->alpha_r_nose * d, s->wN, s->attitude * d, s->gamma * d,
                  s->gamma_printed * d,
                  s->omega_I[0], s->omega_I[1], s->omega_I[2], s->omega_XY, s->delta * d};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        imd_out_double(out, v[i]);
    imd_out_text(out, s->no_airspeed ? "kin:N" : s->substituted ? "kin:W" : "");
    imd_out_end_row(out);
    return out->failed;
}

static int write_ic(const char *path, const imd_kin_state *s, const imd_kin_config *c,
                    const char *source, imd_err *err)
{
    FILE *fp = imd_tool_file_open(path, err);
    if (!fp)
        return IMD_EIO;
    const double d = 180 / M_PI;
    char v[32];
    fprintf(fp, "; imudrop initial conditions for the simulator (docs/kin.md), from kin %s\n"
                "; source: %s; drop configuration: %s\n[initial_conditions]\n",
            IMD_VERSION, source, c->name[0] ? c->name : "-");
#define KEY(name, value)                                                                       \
    do {                                                                                       \
        imd_format_double(v, sizeof v, (value));                                               \
        fprintf(fp, "%s = %s\n", name, v);                                                     \
    } while (0)
    KEY("t_s", s->t);
    KEY("point_z_m", c->z_ref);
    KEY("phi_deg", s->phi * d);
    KEY("theta_deg", s->theta * d);
    KEY("psi_deg", s->psi * d);
    KEY("u_m_s", s->uP);
    KEY("v_m_s", s->vP);
    KEY("w_m_s", s->wP);
    KEY("p_rad_s", s->p);
    KEY("q_rad_s", s->q);
    KEY("r_rad_s", s->r);
    KEY("X_m", s->X);
    KEY("Y_m", s->Y);
    KEY("Z_m", s->Z);
#undef KEY
    return imd_tool_file_close(fp, path, err);
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_kin_config cfg;
    imd_table table = {0};
    imd_kin_signals sig = {0};
    imd_out out = {0};
    double rate;
    imd_kin_result res;
    imd_kin_grid grid;
    size_t ic_row;

    if (!imd_arg_given(&doc, &args, "drop")) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--drop FILE is required");
        goto fail;
    }
    if (imd_kin_config_read(&cfg, imd_arg_str(&doc, &args, "drop"), &err) ||
        imd_arg_double(&doc, &args, "step", IMD_KIN_STEP_MIN, IMD_KIN_STEP_MAX, &cfg.step, &err) ||
        imd_arg_double(&doc, &args, "ic-time", -IMD_KIN_TIME_MAX, IMD_KIN_TIME_MAX, &cfg.t_ic,
                       &err))
        goto fail;
    int integrator; /* in the order of imd_kin_integrator */
    if (imd_arg_choice(&doc, &args, "integrator", IMD_KIN_INTEGRATORS, &integrator, &err))
        goto fail;
    cfg.integrator = (imd_kin_integrator)integrator;
    /* the files written after the work, checked before it: nothing goes out, then fails */
    const char *ic = imd_arg_str(&doc, &args, "ic");
    if (!ic && imd_arg_given(&doc, &args, "ic-time")) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--ic-time sets the time of --ic FILE: give both");
        goto fail;
    }
    if ((ic && imd_writable_any(ic, "the initial conditions", &err)) ||
        imd_tool_plot_check(&doc, &args, imd_plot_kinematics_files, &err))
        goto fail;
    int no_bias = imd_arg_given(&doc, &args, "no-bias");
    if (no_bias)
        memset(cfg.bias, 0, sizeof cfg.bias);
    /* the record: its output times, and the initial conditions' row among them */
    if (imd_table_read(&table, args.noperands ? args.operand[0] : NULL, &err) ||
        imd_kin_signals_load(&sig, &table, &cfg, &rate, &err) ||
        imd_kin_grid_make(&cfg, &sig, &grid, &err) ||
        (imd_arg_given(&doc, &args, "ic") && imd_kin_ic_row(&cfg, &grid, &ic_row, &err)))
        goto fail;

    if (imd_out_init(&out, stdout, NULL, &err))
        goto fail;
    imd_out_provenance(&out, &table.in);
    const char *upstream = imd_in_meta(&table.in, "fftspec.bias");
    char summary[256];
    snprintf(summary, sizeof summary, "kinematics of %s; biases %s", cfg.name[0] ? cfg.name : "-",
             no_bias ? (upstream ? "applied upstream by fftspec" : "none")
                     : "from the drop configuration");
    imd_out_history(&out, doc.name, doc.version, args.history, summary);
    char rho[32];
    imd_format_double(rho, sizeof rho, cfg.rho);
    imd_out_meta(&out, "kin.drop", "%s", cfg.name[0] ? cfg.name : "-");
    imd_out_meta(&out, "kin.rho_kg_m3", "%s", rho);
    char point[32]; /* P, the reference point, from the IMU's virtual origin: compare checks it */
    imd_format_double(point, sizeof point, cfg.z_ref);
    imd_out_meta(&out, "kin.point_z_m", "%s", point);
    if (cfg.t_touchdown > 0) {
        char td[32];
        imd_format_double(td, sizeof td, cfg.t_touchdown);
        imd_out_meta(&out, "kin.touchdown_s", "%s (%zu samples after it left out)", td,
                     table.nrows - sig.n);
    }
    if (!no_bias && upstream)
        imd_out_meta(&out, "kin.warning", "fftspec corrected biases upstream and the drop "
                                          "configuration's are applied too: give --no-bias?");
    /* the seed's corrections hold for the curves they were estimated with (calib/README.md) */
    const char *set = imd_in_meta(&table.in, "calib.set"); /* "NAME (FILE)" */
    size_t set_len = set ? strcspn(set, " ") : 0;
    int other_set = !no_bias && cfg.calibration_set[0] &&
                    (!set || set_len != strlen(cfg.calibration_set) ||
                     strncmp(set, cfg.calibration_set, set_len) != 0);
    if (other_set)
        imd_out_meta(&out, "kin.set_warning",
                     "the drop configuration's bias corrections belong to the calibration set "
                     "%s, the stream's is %.*s",
                     cfg.calibration_set, set ? (int)set_len : 9, set ? set : "not given");
    static const char *const names[] = {
        "t_s", "phi_deg", "theta_deg", "psi_deg", "p_rad_s", "q_rad_s", "r_rad_s", "u_O_m_s",
        "v_O_m_s", "w_O_m_s", "X_P_m", "Y_P_m", "Z_P_m", "u_P_m_s", "v_P_m_s", "w_P_m_s",
        "V_cp_m_s", "alpha_cp_deg", "beta_cp_deg", "V_nose_m_s", "alpha_r_nose_deg", "w_N_m_s",
        "attitude_deg", "gamma_deg", "gamma_printed_deg", "omega_X_rad_s", "omega_Y_rad_s",
        "omega_Z_rad_s", "omega_XY_rad_s", "delta_deg", "flags"};
    imd_out_header(&out, names, sizeof names / sizeof names[0]);
    sinks to = {&out, NULL};
    imd_out copy = {0};
    FILE *copy_fp = NULL;
    char copy_path[] = "/tmp/kin-XXXXXX";
    if (imd_arg_given(&doc, &args, "plot")) {
        if (imd_tmp_stream_open(copy_path, &copy_fp, &copy, &err))
            goto fail;
        imd_out_header(&copy, names, sizeof names / sizeof names[0]);
        to.copy = &copy;
    }
    imd_status run = imd_kin_run(&cfg, &sig, write_row, &to, &res, &err);
    if (!run || out.failed) /* a failed write: the stream's own message names it */
        run = imd_out_flush(&out, &err);
    if (copy_fp) {
        if (!run)
            run = imd_out_flush(&copy, &err);
        imd_out_free(&copy);
        fclose(copy_fp);
        if (!run)
            run = imd_plot_kinematics(copy_path, imd_arg_str(&doc, &args, "plot"), table.in.name,
                                      &err);
        remove(copy_path);
    }
    if (run)
        goto fail;
    if (imd_arg_given(&doc, &args, "ic")) {
        if (!res.have_ic) { /* theta at +-90 deg stopped the output before them */
            imd_err_set(&err, IMD_EUSAGE, NULL, 0,
                        "the initial-conditions time %g s lies past the output's end (%g s)",
                        cfg.t_ic, res.t_end);
            goto fail;
        }
        if (write_ic(imd_arg_str(&doc, &args, "ic"), &res.ic, &cfg, table.in.name, &err))
            goto fail;
    }
    if (!imd_arg_given(&doc, &args, "quiet")) {
        fprintf(stderr, "kin: %s: %zu samples at %g Hz, output to t = %g s (%lu steps of %s)\n",
                table.in.name, sig.n, rate, res.t_end, res.steps,
                imd_arg_str(&doc, &args, "integrator")); /* (a name imd_arg_choice took) */
        if (sig.n < table.nrows)
            fprintf(stderr, "kin: touchdown at %g s: the %zu samples after it left out\n",
                    cfg.t_touchdown, table.nrows - sig.n);
        if (res.stopped_theta)
            fprintf(stderr, "kin: theta reached %.2f deg at t = %g s: Eqn 2.21 is singular at "
                            "+-90 deg; the output stops there\n",
                    res.theta_stop * 180 / M_PI, res.t_end);
        if (other_set)
            fprintf(stderr, "kin: the drop configuration's bias corrections belong to the "
                            "calibration set %s, the stream's is %.*s (calib --set %s)\n",
                    cfg.calibration_set, set ? (int)set_len : 9, set ? set : "not given",
                    cfg.calibration_set);
        if (res.no_airspeed)
            fprintf(stderr, "kin: %ld rows wanted the Pitot airspeed where dp was not positive "
                            "(flagged kin:N; low-pass dp first: fftspec)\n",
                    res.no_airspeed);
    }
    /* rows without the airspeed keep the integrated w_O, flagged: the output is whole */
    status = res.stopped_theta ? IMD_EXIT_PARTIAL : IMD_EXIT_OK;
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    imd_out_free(&out);
    imd_kin_signals_free(&sig);
    imd_table_free(&table);
    imd_args_free(&args);
    return status;
}
