/* sim: the seed's six-degree-of-freedom parachute model, started from kin's initial
 * conditions or the model's own (docs/sim.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "imd_sim.h"
#include "imd_tool.h"

static const imd_opt options[] = {
    {"model", 'm', "FILE", NULL, "the model configuration (drops/models/*.ini; required)"},
    {"ic", 'i', "FILE", NULL,
     "initial conditions: kin's --ic file, instead of the model's [initial_conditions]"},
    {"set", 's', "KEY=VALUE,...", NULL,
     "change keys of the model, as SECTION.KEY=VALUE (e.g. added_mass.K11=0.3)"},
    {"until", 0, "S", NULL, "end time, instead of the model's [run] end_s"},
    {"step", 0, "S", NULL, "output step, instead of the model's [run] step_s (0.1 s in the seed)"},
    {"plot", 'p', "PREFIX", NULL,
     "draw PREFIX.angles.svg, PREFIX.speeds.svg and PREFIX.trajectory.svg with gnuplot"},
    {"quiet", 'q', NULL, NULL, "no summary on standard error"},
};

static const imd_tool_doc doc = {
    .name = "sim",
    .version = IMD_VERSION,
    .purpose = "sim - the seed's six-degree-of-freedom parachute model, started from kin's "
               "initial conditions",
    .synopsis = "--model FILE [--ic FILE] [OPTION]...",
    .description =
        "Integrates the parachute model of the seed (Sec. 2, App. B1): one rigid axisymmetric "
        "body of canopy, rigging lines and store, with the added masses of the centralised "
        "equations B1.22/B1.23 (K11, K33, K55; K15 = 0), the canopy's normal and tangential "
        "forces from a coefficient table (Eqn 2.9), the linear pitch and yaw damping of Eqn "
        "2.13, the store's drag (2.15-2.17) and gravity at the mass centre. The steady moment "
        "is the [A] couple, the table's measured C_M moved to O, or both (Sec. 2.2.1). The "
        "attitude is a unit quaternion (or, with [run] attitude = euler, the Euler angles of "
        "Eqn 2.21, singular at theta = +-90 deg); GSL odeiv2 through the driver, Cash-Karp "
        "Runge-Kutta or, with [run] integrator = msadams, the seed's kind of Adams "
        "predictor-corrector.\n\n"
        "The run starts from kin's --ic file (its point is measured from the IMU's virtual "
        "origin, which the model places on its axis with [points] imu_z_m; its time is the "
        "drop's) or the model's own [initial_conditions], and writes a row every step until "
        "the end time: the columns kin writes, named as kin names them, so that both streams "
        "can be laid over each other (compare, peaks).\n\n"
        "A run that leaves the tables (the angle of attack past 90 deg), the integrator's "
        "reach, or the Euler angles' domain stops there: the rows so far are written, the last "
        "flagged sim:S, and the time is said.",
    .exit_status = "0 the run reached its end time\n"
                   "1 the run stopped early (the last row is flagged sim:S; the reason on "
                   "standard error)\n" IMD_EXIT_STATUS_COMMON,
    .examples = "$ sim --model drops/models/baseline.ini > baseline.csv\n"
                "$ sim -m drops/models/baseline.ini --set added_mass.K33=0.5 | peaks -c theta_deg\n"
                "$ decode drops/demo/demo.lst | calib | kin --drop drops/demo/demo.ini --ic ic.ini > kin.csv\n"
                "$ sim --model drops/models/drop02.ini --ic ic.ini > sim.csv",
    .see_also = "kin(1), peaks(1), compare(1), docs/sim.md",
    .operand = NULL,
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

static const char *const names[] = {
    "t_s", "phi_deg", "theta_deg", "psi_deg", "p_rad_s", "q_rad_s", "r_rad_s", "u_O_m_s",
    "v_O_m_s", "w_O_m_s", "X_P_m", "Y_P_m", "Z_P_m", "u_P_m_s", "v_P_m_s", "w_P_m_s",
    "V_cp_m_s", "alpha_cp_deg", "beta_cp_deg", "V_nose_m_s", "alpha_r_nose_deg", "w_N_m_s",
    "attitude_deg", "gamma_deg", "gamma_printed_deg", "omega_X_rad_s", "omega_Y_rad_s", "omega_Z_rad_s",
    "omega_XY_rad_s", "delta_deg", "flags"};
enum { NCOLS = sizeof names / sizeof names[0] };

/* One row is held back, so that the last can be flagged when the run stops early. */
typedef struct sink {
    imd_out *out, *copy; /* the stream, and a copy for the pictures (or NULL) */
    imd_kin_state held;
    int have;
} sink;

static void write_one(imd_out *out, const imd_kin_state *s, const char *flags)
{
    const double d = 180 / M_PI;
    double v[] = {s->t, s->phi * d, s->theta * d, s->psi * d, s->p, s->q, s->r, s->u, s->v, s->w,
                  s->X, s->Y, s->Z, s->uP, s->vP, s->wP, s->Vcp, s->alpha_cp * d, s->beta_cp * d,
                  s->Vnose, s->alpha_r_nose * d, s->wN, s->attitude * d, s->gamma * d, s->gamma_printed * d,
                  s->omega_I[0], s->omega_I[1], s->omega_I[2], s->omega_XY, s->delta * d};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        imd_out_double(out, v[i]);
    imd_out_text(out, flags);
    imd_out_end_row(out);
}

static int release(sink *k, const char *flags)
{
    if (!k->have)
        return 0;
    write_one(k->out, &k->held, flags);
    if (k->copy)
        write_one(k->copy, &k->held, flags);
    return k->out->failed;
}

static int take_row(const imd_kin_state *s, const double *y, void *user)
{
    (void)y;
    sink *k = user;
    int failed = release(k, "");
    k->held = *s;
    k->have = 1;
    return failed;
}

/* --set's comma-separated assignments, one by one */
/* Whether the key of the assignment at list + off was set before it in the list: the last
 * would win, silently. */
static int set_before(const char *list, size_t off)
{
    size_t k = strcspn(list + off, "=,");
    for (const char *p = list; p < list + off;) {
        size_t len = strcspn(p, ",");
        if (strcspn(p, "=,") == k && strncmp(p, list + off, k) == 0)
            return 1;
        p += len + (p[len] == ',');
    }
    return 0;
}

static imd_status apply_sets(imd_model *m, const char *list, imd_err *err)
{
    size_t n = strlen(list);
    char *copy = malloc(n + 1);
    if (!copy)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    memcpy(copy, list, n + 1);
    imd_status s = IMD_OK;
    for (char *save = NULL, *a = strtok_r(copy, ",", &save); a && !s;
         a = strtok_r(NULL, ",", &save))
        s = set_before(list, (size_t)(a - copy))
                ? imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--set': '%.*s' is set twice",
                              (int)strcspn(a, "="), a)
                : imd_model_set(m, a, err);
    free(copy);
    return s;
}

static void meta_number(imd_out *out, const char *key, double value)
{
    char v[32];
    imd_format_double(v, sizeof v, value);
    imd_out_meta(out, key, "%s", v);
}

static void write_meta(imd_out *out, const imd_model *m, const char *ic_source)
{
    static const char *const moments[] = {"couple", "measured", "both"};
    imd_out_meta(out, "sim.model", "%s", m->name);
    imd_out_meta(out, "sim.table", "%s", m->table.name);
    imd_out_meta(out, "sim.moment", "%s", moments[m->moment]);
    imd_out_meta(out, "sim.alpha", "%s", m->alpha_def == IMD_ALPHA_PRINTED ? "printed" : "atan2");
    imd_out_meta(out, "sim.attitude", "%s", m->euler ? "euler" : "quaternion");
    imd_out_meta(out, "sim.initial_conditions", "%s", ic_source);
    meta_number(out, "sim.point_z_m", m->ic.point_z);
    meta_number(out, "sim.mass_kg", m->m);
    meta_number(out, "sim.K1_kg_m", m->K1);
    meta_number(out, "sim.Ixx_kg_m2", m->Ixx);
    meta_number(out, "sim.Izz_kg_m2", m->Izz);
    meta_number(out, "sim.A11_kg", m->A11);
    meta_number(out, "sim.A33_kg", m->A33);
    meta_number(out, "sim.A55_kg_m2", m->A55);
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_model model = {0};
    imd_out out = {0}, copy = {0};
    FILE *copy_fp = NULL;
    char copy_path[] = "/tmp/sim-XXXXXX";
    imd_sim_result res;
    const char *ic_path = imd_arg_str(&doc, &args, "ic");

    if (!imd_arg_given(&doc, &args, "model")) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0, "--model FILE is required");
        goto fail;
    }
    if (imd_model_read(&model, imd_arg_str(&doc, &args, "model"), &err))
        goto fail;
    if (ic_path) {
        if (imd_sim_ic_read(&model.ic, ic_path, &err))
            goto fail;
        model.have_ic = 1;
    } else if (!model.have_ic) {
        imd_err_set(&err, IMD_EUSAGE, model.path, 0,
                    "no [initial_conditions]: give kin's with --ic FILE");
        goto fail;
    }
    if ((imd_arg_given(&doc, &args, "set") &&
         apply_sets(&model, imd_arg_str(&doc, &args, "set"), &err)) ||
        imd_arg_double(&doc, &args, "until", -1e6, 1e6, &model.t_end, &err) ||
        imd_arg_double(&doc, &args, "step", 1e-3, 1e4, &model.step, &err))
        goto fail;
    int until = imd_arg_given(&doc, &args, "until"), step = imd_arg_given(&doc, &args, "step"),
        set = imd_arg_given(&doc, &args, "set");
    if (until && !(model.t_end > model.ic.t)) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0,
                    "option '--until': %g s does not lie after the initial conditions' %g s",
                    model.t_end, model.ic.t);
        goto fail;
    }
    if ((until || step || set) && model.t_end > model.ic.t &&
        imd_sim_rows(model.t_end - model.ic.t, model.step) > IMD_SIM_MAX_ROWS) {
        imd_err_set(&err, IMD_EUSAGE, NULL, 0,
                    "the options ask %g s to %g s every %g s: more than %d rows",
                    model.ic.t, model.t_end, model.step, IMD_SIM_MAX_ROWS);
        goto fail;
    }

    if (imd_tool_plot_check(&doc, &args, imd_plot_kinematics_files, &err) ||
        imd_out_init(&out, stdout, NULL, &err))
        goto fail;
    char summary[160];
    snprintf(summary, sizeof summary, "the model flown from %s", ic_path ? "kin's initial conditions" : "the model's initial conditions");
    imd_out_history(&out, doc.name, doc.version, args.history, summary);
    write_meta(&out, &model, ic_path ? ic_path : model.path);
    imd_out_header(&out, names, NCOLS);
    sink k = {.out = &out};
    if (imd_arg_given(&doc, &args, "plot")) {
        if (imd_tmp_stream_open(copy_path, &copy_fp, &copy, &err))
            goto fail;
        imd_out_header(&copy, names, NCOLS);
        k.copy = &copy;
    }
    imd_status run = imd_sim_run(&model, &model.ic, take_row, &k, &res, &err);
    if (!run && release(&k, res.stopped ? "sim:S" : ""))
        run = imd_err_set(&err, IMD_EIO, NULL, 0, "write failed");
    if (!run || out.failed) /* a failed write: the stream's own message names it */
        run = imd_out_flush(&out, &err);
    if (copy_fp) {
        if (!run)
            run = imd_out_flush(&copy, &err);
        imd_out_free(&copy);
        fclose(copy_fp);
        copy_fp = NULL;
        if (!run)
            run = imd_plot_kinematics(copy_path, imd_arg_str(&doc, &args, "plot"), model.name,
                                      &err);
        remove(copy_path);
    }
    if (run)
        goto fail;
    if (!imd_arg_given(&doc, &args, "quiet"))
        fprintf(stderr, "sim: %s: %ld rows from t = %g s to %g s\n", model.name, res.rows,
                model.ic.t, res.t_end);
    if (res.stopped)
        fprintf(stderr, "sim: stopped at t = %g s: %s\n", res.t_stop, res.stopped);
    status = res.stopped ? IMD_EXIT_PARTIAL : IMD_EXIT_OK;
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    if (copy_fp) {
        imd_out_free(&copy);
        fclose(copy_fp);
        remove(copy_path);
    }
    imd_out_free(&out);
    imd_model_free(&model);
    imd_args_free(&args);
    return status;
}
