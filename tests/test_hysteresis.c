/* calib's two hysteresis rules measured on synthetic drops with known truth
 * (docs/calib.md, "Measured"): synth's codes of six motions, four levels of
 * noise and three seeds, converted by the turning-point rule and by the
 * seed's, each against the true inputs; the floor is the inversion on the
 * branch synth really used.  The whole table is printed (and after it the
 * readings each rule put on the wrong branch); the bounds asserted are the
 * goals (gyros within 1.5 times the floor, accelerometers 1.2) on the count
 * of cases where they were met, and on the others the worst ratio seen, so
 * that a change that loses ground fails.  Then the rule's edge cases:
 * missing, saturated and out-of-range readings, the first readings, a record
 * that never reverses, one that never moves, and the seed's rule unchanged. */
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "bench_still.h"
#include "imd_synth.h"
#include "imd_test.h"

typedef struct motion_case {
    const char *name;
    double phi_amp, phi_hz, theta_amp, theta_hz, psi_rate; /* deg, Hz, deg, Hz, deg/s */
} motion_case;

static const motion_case motions[] = {
    {"demo", 8, 0.2, 5, 0.19, 3},       /* drops/demo/synth.ini's */
    {"slow", 12, 0.08, 8, 0.07, 0},     /* slow swings */
    {"fast", 6, 0.9, 4, 0.8, 0},        /* fast swings */
    {"spin", 8, 0.2, 5, 0.19, 60},      /* drop 25's spin */
    {"small", 1.5, 0.2, 1, 0.25, 0.5},  /* small amplitudes */
    {"large", 25, 0.3, 18, 0.27, 10},   /* large amplitudes */
};
enum { NMOTIONS = sizeof motions / sizeof motions[0], NNOISES = 4, NSEEDS = 3, NCH = 6 };
static const double noises_mV[NNOISES] = {0, 0.6, 1.5, 3}; /* at the converter's input */
static const char *const chname[NCH] = {"p", "q", "r", "ax", "ay", "az"};

typedef struct result {
    double floor, seed, turns; /* rms errors, in the curve's input units */
    long n, wrong[4];   /* readings; on the other branch than synth's by the seed's rule and by
                           turns; by turns on neither (where they differ), and of those on the
                           mean of both (the others weighed by their chance of each branch) */
    double ms_wrong[2]; /* mean squares on the seed's rule's wrong readings: the floor's, its */
} result;

/* One case: the three rms errors of each inertial channel over the seeds.
 * `input_noise`: the demo drop's noise on the sensors' inputs as well, which
 * in synth's model switches the branch itself. */
static void measure(const imd_calib_set *set, const imd_layout *layout, const imd_kin_config *drop,
                    const motion_case *mc, double noise_mV, int input_noise, result r[NCH])
{
    double sum[NCH][3] = {{0}}, ms_wrong[NCH][2] = {{0}};
    long n[NCH] = {0}, wrong[NCH][4] = {{0}};
    imd_err err = {0};
    for (int seed = 1; seed <= NSEEDS; seed++) {
        imd_synth_config cfg;
        memset(&cfg, 0, sizeof cfg);
        const double deg = M_PI / 180;
        cfg.seed = (unsigned long)seed;
        cfg.motion.phi_amp = mc->phi_amp * deg;
        cfg.motion.phi_hz = mc->phi_hz;
        cfg.motion.theta_amp = mc->theta_amp * deg;
        cfg.motion.theta_hz = mc->theta_hz;
        cfg.motion.psi_rate = mc->psi_rate * deg;
        cfg.motion.z0 = drop->z0;
        cfg.motion.drift_X = 0.5;
        cfg.motion.drift_Y = 0.3;
        cfg.motion.descent = 6.5;
        cfg.motion.descent_tau = 1.5;
        for (int k = 0; k < IMD_KIN_NCH; k++) {
            cfg.adc_noise_V[k] = noise_mV * 1e-3;
            if (input_noise && k < 6)
                cfg.noise[k] = k < 3 ? 0.001 : 0.01; /* drops/demo/synth.ini's */
        }
        imd_synth_truth tr;
        CHECK_INT(imd_synth_make(&cfg, drop, layout, set, &tr, &err), IMD_OK);
        if (err.status)
            return;
        for (int c = 0; c < NCH; c++) {
            int ch = imd_layout_channel(layout, chname[c]), mux = layout->mux[ch];
            const imd_sensor *sen = imd_calib_sensor((imd_calib_set *)set, chname[c]);
            double step = set->mV_per_code[mux] * 1e-3 * sen->curve_per_volt;
            imd_series rule[2];
            CHECK_INT(imd_series_init(&rule[0], &sen->curve, IMD_DIRECTION_PREVIOUS, 1, step, &err), 0);
            CHECK_INT(imd_series_init(&rule[1], &sen->curve, IMD_DIRECTION_TURNS, IMD_CALIB_WINDOW,
                                      step, &err), 0);
            double *v[4]; /* the floor, the seed's rule, turns, the other branch than synth's */
            for (int k = 0; k < 4; k++)
                v[k] = malloc(tr.frames * sizeof(double));
            uint64_t got[2] = {0, 0};
            for (uint64_t i = 0; i <= tr.frames; i++) {
                if (i < tr.frames) {
                    uint64_t at = i * (uint64_t)layout->nchannels + (uint64_t)ch;
                    int code = tr.codes[at], b = (int)tr.branch[at]; /* -1 where none */
                    double out = code == 0 || code == 4095
                                     ? NAN
                                     : imd_calib_volts(set, mux, code) * sen->curve_per_volt;
                    v[0][i] = v[3][i] = NAN; /* the floor: the branch synth used */
                    if (!isnan(out) && b >= 0) {
                        imd_branch_input(&sen->curve.branch[b], out, &v[0][i]);
                        imd_branch_input(&sen->curve.branch[!b], out, &v[3][i]);
                    }
                    for (int k = 0; k < 2; k++)
                        imd_series_push(&rule[k], out);
                } else {
                    imd_series_end(&rule[1]);
                }
                for (int k = 0; k < 2; k++)
                    while (imd_series_ready(&rule[k], i == tr.frames))
                        imd_series_pop(&rule[k], &v[1 + k][got[k]++]);
            }
            CHECK(got[0] == tr.frames && got[1] == tr.frames);
            /* over the readings all three convert (synth's first reading takes its
             * branch from an input of 0 before the record: a convention, kept) */
            long lost = 0; /* readings the floor converts and the turning points do not */
            for (uint64_t i = 0; i < tr.frames; i++) {
                double truth = tr.input[c][i] / sen->per_curve_input;
                lost += !isnan(v[0][i]) && isnan(v[2][i]);
                if (isnan(v[0][i]) || isnan(v[1][i]) || isnan(v[2][i]))
                    continue;
                for (int k = 0; k < 3; k++)
                    sum[c][k] += (v[k][i] - truth) * (v[k][i] - truth);
                n[c]++;
                if (v[3][i] == v[0][i])
                    continue; /* the branches meet: no wrong one */
                if (v[1][i] == v[3][i]) {
                    wrong[c][0]++;
                    for (int k = 0; k < 2; k++)
                        ms_wrong[c][k] += (v[k][i] - truth) * (v[k][i] - truth);
                }
                wrong[c][1] += v[2][i] == v[3][i];
                wrong[c][2] += v[2][i] != v[3][i] && v[2][i] != v[0][i];
                wrong[c][3] += v[2][i] == 0.5 * (v[0][i] + v[3][i]);
            }
            CHECK_INT(lost, 0);
            for (int k = 0; k < 4; k++)
                free(v[k]);
            imd_series_free(&rule[0]);
            imd_series_free(&rule[1]);
        }
        imd_synth_free(&tr);
    }
    for (int c = 0; c < NCH; c++) {
        CHECK(n[c] > NSEEDS * 300);
        r[c].floor = sqrt(sum[c][0] / (double)n[c]);
        r[c].seed = sqrt(sum[c][1] / (double)n[c]);
        r[c].turns = sqrt(sum[c][2] / (double)n[c]);
        r[c].n = n[c];
        for (int k = 0; k < 4; k++)
            r[c].wrong[k] = wrong[c][k];
        for (int k = 0; k < 2; k++)
            r[c].ms_wrong[k] = wrong[c][0] ? ms_wrong[c][k] / (double)wrong[c][0] : 0;
    }
}

/* The table (docs/calib.md prints it) and its bounds. */
static void test_table(const imd_calib_set *set, const imd_layout *layout,
                       const imd_kin_config *drop, int input_noise)
{
    printf("\n%s noise: rms error over the floor (the true branch), by the seed's rule | by turns\n",
           input_noise ? "converter's and the demo's sensor-input" : "converter's input");
    printf("| motion | mV |");
    for (int c = 0; c < NCH; c++)
        printf(" %s floor | seed | turns |", chname[c]);
    printf("\n");
    int met[2] = {0, 0}, cases[2] = {0, 0};
    double worst[NCH] = {0}, worst_vs_seed[NCH] = {0}, sum_turns[2] = {0, 0}, sum_seed[2] = {0, 0};
    static result all[NMOTIONS][NNOISES][NCH];
    for (int mi = 0; mi < NMOTIONS; mi++)
        for (int ni = 0; ni < NNOISES; ni++) {
            result *r = all[mi][ni];
            measure(set, layout, drop, &motions[mi], noises_mV[ni], input_noise, r);
            printf("| %s | %.1f |", motions[mi].name, noises_mV[ni]);
            for (int c = 0; c < NCH; c++) {
                double seed = r[c].seed / r[c].floor, turns = r[c].turns / r[c].floor;
                int gyro = c < 3;
                printf(" %.3g | %.2f | %.2f |", r[c].floor, seed, turns);
                cases[!gyro]++;
                met[!gyro] += turns <= (gyro ? 1.5 : 1.2);
                sum_turns[!gyro] += turns;
                sum_seed[!gyro] += seed;
                worst[c] = fmax(worst[c], turns);
                worst_vs_seed[c] = fmax(worst_vs_seed[c], r[c].turns / r[c].seed);
            }
            /* a swing's ramp is not a still stretch (still_step()'s line): with the
             * input noise, q in the slow swing at 3 mV measured 1.88 times the
             * floor, 2.02 with the ramps there judged still */
            if (input_noise && !strcmp(motions[mi].name, "slow") && noises_mV[ni] == 3)
                CHECK(r[1].turns / r[1].floor < 1.95);
            /* a doubtful reading's own value where its loop is over 5 times the noise (step
             * 6): r in the small swing at 0.6 mV measured 1.08 times the floor, 1.37 without
             * it, 1.30 with the loop over 6 times */
            if (!input_noise && !strcmp(motions[mi].name, "small") && noises_mV[ni] == 0.6)
                CHECK(r[2].turns / r[2].floor < 1.2);
            printf("\n");
        }
    printf("goals met: gyros %d of %d, accelerometers %d of %d; mean ratio, turns against the seed's:"
           " gyros %.2f against %.2f, accelerometers %.2f against %.2f\n",
           met[0], cases[0], met[1], cases[1], sum_turns[0] / cases[0], sum_seed[0] / cases[0],
           sum_turns[1] / cases[1], sum_seed[1] / cases[1]);
    printf("worst over the floor:");
    for (int c = 0; c < NCH; c++)
        printf(" %s %.2f", chname[c], worst[c]);
    printf("; worst over the seed's rule:");
    for (int c = 0; c < NCH; c++)
        printf(" %s %.2f", chname[c], worst_vs_seed[c]);
    printf("\n");
    /* the readings behind the ratios (docs/calib.md, "Where the goals are not
     * met"): how many each rule put on the other branch than synth's, and on
     * ay, where the seed's rule did, the floor's mean square and its own */
    printf("readings of the three seeds on the other branch than synth's, by the seed's rule and by"
           " turns, by turns on neither branch and of those on the mean of both, of n; on ay's by"
           " the seed's rule, the mean square (g^2) of the floor and of the seed's rule\n");
    for (int mi = 0; mi < NMOTIONS; mi++)
        for (int ni = 0; ni < NNOISES; ni++) {
            const result *r = all[mi][ni];
            printf("%s %.1f:", motions[mi].name, noises_mV[ni]);
            for (int c = 0; c < NCH; c++)
                printf(" %s %ld %ld %ld %ld %ld", chname[c], r[c].wrong[0], r[c].wrong[1],
                       r[c].wrong[2], r[c].wrong[3], r[c].n);
            printf("; ay %.3g %.3g\n", r[4].ms_wrong[0], r[4].ms_wrong[1]);
        }
    /* the bounds: as measured (docs/calib.md), with a little room; the goals'
     * counts, the worst ratios over the floor of r and az and over the seed's
     * rule of q and r, and the accelerometers' means fail on the rule as it
     * was before the mean where the noise hides the loop and the least
     * threshold by the loop (59 and 55 cases; r 3.91, az 5.83; q 0.68, r 1.00;
     * 1.22 against 1.51); the counts, q's and az's worst over the floor and
     * az's over the seed's rule (in both tables) on the placement's third
     * differences before they followed a fast swing (63 and 60 cases; q 2.13,
     * az 2.28; az 1.39 and 1.17 of the seed's rule's error); the counts, r's
     * and az's worst over the floor and ay's over the seed's rule on the
     * placement by third differences alone, before the quadratic (64 and 62
     * cases; r 2.86, az 1.84; ay 1.07); the counts and r's worst over the
     * floor on the mean of both branches where the noise hides the loop, before
     * the chain over the hidden readings (66 and 65 cases; r 2.52, az 1.64);
     * the accelerometers' count with the mean, not the zigzag's branches,
     * where the hidden readings' moments show the input's own motion (66);
     * the gyros' counts (both tables) and r's worst over the floor with the
     * mean of both, not the swing's branches, where the moments fit no chain
     * (69 and 42 cases; r 2.36); the gyros' count and r's worst over the floor
     * with one reading's step and the ends' motion as the test of a still
     * stretch (71 cases; r 1.99) */
    if (!input_noise) {
        CHECK(met[0] >= 72);
        CHECK(met[1] >= 68);
        static const double most[NCH] = {1.6, 1.55, 1.45, 2.05, 1.1, 1.6};
        static const double most_vs_seed[NCH] = {0.62, 0.67, 0.95, 1.0, 1.06, 1.0};
        for (int c = 0; c < NCH; c++) {
            CHECK(worst[c] <= most[c]);
            CHECK(worst_vs_seed[c] <= most_vs_seed[c]);
        }
    } else {
        CHECK(met[0] >= 44);
        static const double most_vs_seed[NCH] = {0.75, 1.0, 0.95, 1.0, 1.15, 1.0};
        for (int c = 0; c < NCH; c++)
            CHECK(worst_vs_seed[c] <= most_vs_seed[c]);
    }
    /* the gyros: the rule's whole purpose (measured 0.24 and 0.51 of the seed's);
     * the accelerometers 0.74 and 0.83 (before, 0.81 and 0.91) */
    CHECK(sum_turns[0] < (input_noise ? 0.6 : 0.3) * sum_seed[0]);
    CHECK(sum_turns[1] < (input_noise ? 0.88 : 0.78) * sum_seed[1]);
}

/* ---- the edge cases, on the shipped x gyro ---------------------------------------------- */

/* Push outputs (NAN: no reading) through a series to its end; the inputs. */
static void run_window(const imd_curve *c, imd_direction_rule rule, size_t window, const double *out,
                       int n, double *in, int *outside)
{
    imd_series s;
    imd_err err = {0};
    CHECK_INT(imd_series_init(&s, c, rule, window, 1.218, &err), IMD_OK);
    int got = 0;
    for (int i = 0; i <= n; i++) {
        if (i < n)
            imd_series_push(&s, out[i]);
        else
            imd_series_end(&s);
        while (imd_series_ready(&s, i == n)) {
            outside[got] = imd_series_pop(&s, &in[got]);
            got++;
        }
    }
    CHECK_INT(got, n);
    imd_series_free(&s);
}

/* The same with the least window the rule takes. */
static void run(const imd_curve *c, imd_direction_rule rule, const double *out, int n, double *in,
                int *outside)
{
    run_window(c, rule, 0, out, n, in, outside);
}

enum { N = 600 };

static void test_edges(const imd_curve *c)
{
    static double out[N], in[N], x[N], back[N];
    static int dir[N], outside[N];
    /* a 0.2 Hz swing of 150 deg/s at 10 Hz, forward through the curve */
    int d = -1;
    double prev = 0;
    for (int i = 0; i < N; i++) {
        x[i] = 150 * sin(2 * M_PI * 0.02 * i + 0.3);
        imd_curve_output(c, &d, prev, x[i], &out[i]);
        dir[i] = d;
        prev = x[i];
        out[i] = round(out[i] / 1.218) * 1.218; /* a converter step of 1.218 mV */
    }
    /* quantised but noise-free, the turning points are found to the reading: every
     * reading but synth's first (no earlier input) on the branch the curve used */
    run(c, IMD_DIRECTION_TURNS, out, N, in, outside);
    int wrong = 0;
    for (int i = 1; i < N; i++) {
        double want;
        imd_branch_input(&c->branch[dir[i]], out[i], &want);
        wrong += in[i] != want;
    }
    CHECK_INT(wrong, 0);
    /* the first readings, rising into the first turn: the rising branch */
    imd_branch_input(&c->branch[IMD_RISING], out[0], &back[0]);
    CHECK(in[0] == back[0]);

    /* missing and saturated readings (NAN) are skipped: gaps, the others the same */
    memcpy(back, out, sizeof out);
    for (int i = 100; i < 110; i++)
        back[i] = NAN;
    back[300] = NAN;
    static double in2[N];
    run(c, IMD_DIRECTION_TURNS, back, N, in2, outside);
    int same = 0, gaps = 0;
    for (int i = 0; i < N; i++) {
        if (isnan(back[i]))
            gaps += isnan(in2[i]) && outside[i] == 0;
        else
            same += in2[i] == in[i];
    }
    CHECK_INT(gaps, 11);
    CHECK_INT(same, N - 11);

    /* an output beyond both branches: flagged outside, not extrapolated; its
     * neighbours are unaffected */
    memcpy(back, out, sizeof out);
    back[200] = -5000;
    run(c, IMD_DIRECTION_TURNS, back, N, in2, outside);
    CHECK(isnan(in2[200]) && outside[200] == 1);
    CHECK(in2[199] == in[199] && in2[201] == in[201]);

    /* a record that never reverses (a ramp up): all on the rising branch */
    for (int i = 0; i < N; i++) {
        double ramp = -250 + 500.0 * i / N, o;
        imd_branch_output(&c->branch[IMD_RISING], ramp, &o);
        back[i] = round(o / 1.218) * 1.218;
    }
    run(c, IMD_DIRECTION_TURNS, back, N, in2, outside);
    wrong = 0;
    for (int i = 0; i < N; i++) {
        double want;
        imd_branch_input(&c->branch[IMD_RISING], back[i], &want);
        wrong += in2[i] != want;
    }
    CHECK_INT(wrong, 0);

    /* a record that never moves: no direction can be known, the mean of both */
    for (int i = 0; i < N; i++)
        back[i] = -600.0;
    run(c, IMD_DIRECTION_TURNS, back, N, in2, outside);
    double a, b;
    imd_branch_input(&c->branch[IMD_RISING], -600, &a);
    imd_branch_input(&c->branch[IMD_FALLING], -600, &b);
    CHECK_NEAR(in2[0], 0.5 * (a + b), 0);
    CHECK_NEAR(in2[N - 1], 0.5 * (a + b), 0);

    /* records shorter than the lookahead, down to one reading */
    run(c, IMD_DIRECTION_TURNS, out, 1, in2, outside);
    CHECK(!isnan(in2[0]));
    run(c, IMD_DIRECTION_TURNS, out, 30, in2, outside);
    CHECK(!isnan(in2[29]));

    /* the seed's rule through a series is imd_curve_input's, to the bit, gaps and all */
    memcpy(back, out, sizeof out);
    for (int i = 100; i < 110; i++)
        back[i] = NAN;
    run(c, IMD_DIRECTION_PREVIOUS, back, N, in2, outside);
    imd_hysteresis h;
    imd_hysteresis_init(&h);
    wrong = 0;
    for (int i = 0; i < N; i++) {
        double want = NAN;
        if (!isnan(back[i]))
            imd_curve_input(c, &h, back[i], &want);
        wrong += !imd_test_same_bits(want, in2[i]) && !(isnan(want) && isnan(in2[i]));
    }
    CHECK_INT(wrong, 0);
}

/* The x gyro held at 50 deg/s for n readings: its branch changing with a
 * chance `change` from one reading to the next (0.5: at random, reading by
 * reading), noise at the converter of `noise` times the loop's width, the
 * output quantised to steps of 1.218 mV; `rising` and `drawn`, each unless
 * NULL, the truth: 1 on the rising branch, and each reading's noise (mV). */
static void held(const imd_curve *c, unsigned long seed, double change, double noise, int n,
                 double *out, int *rising, double *drawn)
{
    double lo, hi;
    imd_branch_output(&c->branch[IMD_RISING], 50, &lo);
    imd_branch_output(&c->branch[IMD_FALLING], 50, &hi);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, seed);
    int up = 1;
    for (int i = 0; i < n; i++) {
        up ^= gsl_rng_uniform(rng) < change;
        double e = gsl_ran_gaussian(rng, noise * fabs(hi - lo));
        if (rising)
            rising[i] = up;
        if (drawn)
            drawn[i] = e;
        out[i] = round(((up ? lo : hi) + e) / 1.218) * 1.218;
    }
    gsl_rng_free(rng);
}

/* Where the noise hides the loop: the branch switched at random reading by
 * reading (the input's own noise, as in synth's model), and noise at the
 * converter of twice the loop's width.  No rule can tell the branch there,
 * nor the neighbours: the hidden readings' moments, read through noise that
 * large, fit no chain (the misfit check), and the readings take the mean of
 * both branches, unbiased, with less rms error than the seed's rule. */
static void test_hidden(const imd_curve *c)
{
    static double out[N], in[N], seed[N];
    static int outside[N];
    held(c, 13, 0.5, 2, N, out, NULL, NULL);
    run(c, IMD_DIRECTION_TURNS, out, N, in, outside);
    run(c, IMD_DIRECTION_PREVIOUS, out, N, seed, outside);
    int mean = 0;
    double e_turns = 0, e_seed = 0, bias = 0;
    for (int i = 0; i < N; i++) {
        double a, b;
        imd_branch_input(&c->branch[IMD_RISING], out[i], &a);
        imd_branch_input(&c->branch[IMD_FALLING], out[i], &b);
        mean += in[i] == 0.5 * (a + b);
        e_turns += (in[i] - 50) * (in[i] - 50);
        e_seed += (seed[i] - 50) * (seed[i] - 50);
        bias += in[i] - 50;
    }
    /* measured: 335 readings of 600 on the mean (the others where the zigzag's
     * segments are too short or not judged hidden); rms 6.21 deg/s against the
     * seed's rule's 7.04; mean error 0.28 deg/s */
    printf("hidden: %d of %d readings on the mean; rms %.3f deg/s against the seed's rule's %.3f;"
           " mean error %.3f deg/s\n", mean, N, sqrt(e_turns / N), sqrt(e_seed / N), bias / N);
    CHECK(mean >= 250);
    CHECK(e_turns < 0.85 * e_seed);
    CHECK(fabs(bias / N) < 0.4);
}

/* The sum of squared fourth differences of x[0..n) (kinfit's measure of a channel's noise:
 * 70 times the variance of white noise, docs/kinfit.md). */
static double fourth_differences(const double *x, int n)
{
    double sum = 0;
    for (int i = 4; i < n; i++) {
        double d = x[i] - 4 * x[i - 1] + 6 * x[i - 2] - 4 * x[i - 3] + x[i - 4];
        sum += d * d;
    }
    return sum;
}

/* An input still against a loop ten times the noise, its branch changing now
 * and then (a chance of 0.02 from one reading to the next; noise at the
 * converter of 0.1 of the loop's height, a fifth of its half width); then,
 * over six seeds, changing more often against noise of 0.16 of the loop's
 * height (a chance of 0.08; r's in the small swing at 0.6 mV), where a change
 * of branch often shows half in each of two readings.  On this loop, which
 * lags, each change of branch moves m onward, which the zigzag reads as the
 * input's motion: it turns only when m steps back, and the readings between
 * are on the wrong branch.  Judged still (still_step()), they are read by the
 * chain, each from the readings about it. */
static void still_case(const imd_curve *c, unsigned long seed, double change, double noise,
                       double *e_turns, double *e_floor, int *wrong, double d4[2])
{
    static double out[N], in[N], truth[N];
    static int outside[N], rising[N];
    held(c, seed, change, noise, N, out, rising, NULL);
    run(c, IMD_DIRECTION_TURNS, out, N, in, outside);
    for (int i = 0; i < N; i++) {
        double a, b;
        imd_branch_input(&c->branch[IMD_RISING], out[i], &a);
        imd_branch_input(&c->branch[IMD_FALLING], out[i], &b);
        truth[i] = rising[i] ? a : b;
        *e_floor += (truth[i] - 50) * (truth[i] - 50);
        *e_turns += (in[i] - 50) * (in[i] - 50);
        *wrong += fabs(in[i] - truth[i]) > 0.5 * fabs(a - b);
    }
    d4[0] += fourth_differences(in, N), d4[1] += fourth_differences(truth, N);
}

static void test_still(const imd_curve *c)
{
    double e_turns = 0, e_floor = 0, d4[2] = {0, 0};
    int wrong = 0;
    still_case(c, 41, 0.02, 0.1, &e_turns, &e_floor, &wrong, d4);
    /* measured: rms 0.794 deg/s against the true branch's 0.296, 40 of the 600
     * readings nearer the other branch (0.808 and 32 before the chain took a
     * doubtful reading's own value where its loop is wide; 0.721 and 26 with
     * one reading's step and the ends' motion as the test of a still stretch);
     * not judged still, 1.377 and 120 */
    printf("still: rms %.3f deg/s against the true branch's %.3f; %d of %d readings nearer the"
           " other branch\n", sqrt(e_turns / N), sqrt(e_floor / N), wrong, N);
    CHECK(sqrt(e_turns / e_floor) < 3.4);
    CHECK(wrong < 60);
    e_turns = e_floor = 0, wrong = 0, d4[0] = d4[1] = 0;
    for (unsigned long seed = 41; seed < 47; seed++)
        still_case(c, seed, 0.08, 0.16, &e_turns, &e_floor, &wrong, d4);
    /* measured: 1.70 times the true branch's rms, 184 of the 3600 readings
     * nearer the other branch, and the noise as kinfit reads it 1.12 times the
     * true branch's (not smoothed below it); without a doubtful reading's own
     * value 1.93, 267 and 1.59 (the chance of a half at each change of branch:
     * half the loop's jitter); with one reading's step and the ends' motion as
     * the test of a still stretch 3.48 and 1027 */
    printf("still, changing often: rms %.2f times the true branch's; %d of %d readings nearer the"
           " other branch; the noise from fourth differences %.3f times the true branch's\n",
           sqrt(e_turns / e_floor), wrong, 6 * N, sqrt(d4[0] / d4[1]));
    CHECK(sqrt(e_turns / e_floor) < 1.85);
    CHECK(wrong < 230);
    CHECK(sqrt(d4[0] / d4[1]) > 0.95 && sqrt(d4[0] / d4[1]) < 1.25);
}

/* Where the noise hides the loop but the branch holds for runs of readings
 * (an input still within the noise, turning now and then): the branch
 * changing with a chance of 0.05 from one reading to the next, noise at the
 * converter of 0.35 of the loop's width (about 0.7 of its half width in m:
 * the z gyro's at 1.5 mV).  The neighbours' readings together tell the
 * branch that no reading shows: on the readings judged hidden, those
 * weighed by their chance of each branch come closer to the input than the
 * mean of both would, and no more biased. */
static void test_hidden_runs(const imd_curve *c)
{
    static double out[N], in[N], drawn[N];
    static int outside[N], rising[N];
    held(c, 29, 0.05, 0.35, N, out, rising, drawn);
    run(c, IMD_DIRECTION_TURNS, out, N, in, outside);
    static double chance[N];
    int weighed = 0, n_up = 0;
    double e_turns = 0, e_mean = 0, bias = 0, bias_mean = 0, chance_up = 0, chance_down = 0;
    for (int i = 0; i < N; i++) {
        double a, b;
        imd_branch_input(&c->branch[IMD_RISING], out[i], &a);
        imd_branch_input(&c->branch[IMD_FALLING], out[i], &b);
        chance[i] = NAN;
        if (in[i] == a || in[i] == b)
            continue; /* on a branch: a segment the zigzag did not judge hidden */
        weighed++;
        /* the chance of the rising branch the reading was given */
        chance[i] = (in[i] - b) / (a - b);
        n_up += rising[i];
        *(rising[i] ? &chance_up : &chance_down) += chance[i];
        e_turns += (in[i] - 50) * (in[i] - 50);
        e_mean += (0.5 * (a + b) - 50) * (0.5 * (a + b) - 50);
        bias += in[i] - 50;
        bias_mean += 0.5 * (a + b) - 50;
    }
    chance_up /= n_up;
    chance_down /= weighed - n_up;
    /* the chance's correlation with the reading's own noise, each chance less
     * its branch's mean: its own reading must not choose it */
    double spe = 0, spp = 0, see = 0;
    for (int i = 0; i < N; i++)
        if (!isnan(chance[i])) {
            double p = chance[i] - (rising[i] ? chance_up : chance_down);
            spe += p * drawn[i], spp += p * p, see += drawn[i] * drawn[i];
        }
    double own = spe / sqrt(spp * see);
    /* measured: 471 readings of 600 weighed (the others on a branch); there
     * rms 1.342 deg/s against the mean of both's 1.804; mean error 0.027
     * deg/s against 0.083; the mean chance of rising 0.82 on the rising
     * readings, 0.16 on the falling ones; its correlation with the reading's
     * own noise -0.02 (with the reading's own emission in its chance, 0.57:
     * rms 0.92, smoothed) */
    printf("hidden runs: %d of %d readings weighed; there rms %.3f deg/s against the mean of both's"
           " %.3f; mean error %.3f deg/s against %.3f; chance of rising %.3f on the rising, %.3f on"
           " the falling; its correlation with the reading's own noise %.3f\n", weighed, N,
           sqrt(e_turns / weighed), sqrt(e_mean / weighed), bias / weighed, bias_mean / weighed,
           chance_up, chance_down, own);
    CHECK(weighed >= 400);
    CHECK(chance_up > 0.6 && chance_down < 0.4);
    CHECK(fabs(own) < 0.15);
    CHECK(e_turns < 0.8 * 0.8 * e_mean);
    CHECK(fabs(bias) <= fabs(bias_mean) + 0.02 * weighed);
}

/* A swing too fast and too small for the zigzag: the x gyro swinging about 50
 * deg/s with a period of 6.2 readings and an amplitude of half the loop's
 * width, each reading on the branch of the input's direction, noise at the
 * converter of a tenth of the loop's width.  Its branch changes every three
 * readings or so, which spoils the noise's estimate: the segments are judged
 * hidden, and the hidden readings' moments fit no chain (a swing of a few
 * readings' period).  The swing shows in z's autocovariance, and its
 * branches are read by the smoothest sequence (swing_branches()): the
 * readings come close to the true branch's inversion, where the mean of both
 * would be half the loop's width off on each. */
static void test_hidden_swing(const imd_curve *c)
{
    static double out[N], in[N], x[N];
    static int outside[N], up[N];
    double lo, hi;
    imd_branch_output(&c->branch[IMD_RISING], 50, &lo);
    imd_branch_output(&c->branch[IMD_FALLING], 50, &hi);
    double width = fabs(hi - lo), a, b;
    imd_branch_input(&c->branch[IMD_RISING], lo, &a);
    imd_branch_input(&c->branch[IMD_FALLING], lo, &b);
    double loop_in = fabs(a - b);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 17);
    for (int i = 0; i < N; i++) {
        x[i] = 50 + 0.5 * loop_in * sin(2 * M_PI * i / 6.2);
        up[i] = i == 0 || x[i] > x[i - 1];
        imd_branch_output(&c->branch[up[i] ? IMD_RISING : IMD_FALLING], x[i], &out[i]);
        out[i] = round((out[i] + gsl_ran_gaussian(rng, 0.1 * width)) / 1.218) * 1.218;
    }
    gsl_rng_free(rng);
    run(c, IMD_DIRECTION_TURNS, out, N, in, outside);
    double e_turns = 0, e_floor = 0, e_mean = 0;
    for (int i = 0; i < N; i++) {
        imd_branch_input(&c->branch[IMD_RISING], out[i], &a);
        imd_branch_input(&c->branch[IMD_FALLING], out[i], &b);
        double truth = up[i] ? a : b;
        e_floor += (truth - x[i]) * (truth - x[i]);
        e_turns += (in[i] - x[i]) * (in[i] - x[i]);
        e_mean += (0.5 * (a + b) - x[i]) * (0.5 * (a + b) - x[i]);
    }
    /* measured: rms 0.468 deg/s against the true branch's 0.320 and the mean
     * of both's 1.571; with the hidden readings kept on the mean, 1.227.  (This
     * record's swing passes third differences little changed: the swing's own
     * difference, w, is guarded by the table, r in the fast swing and the
     * gyros' counts, which third differences fail: 1.60 at 0.6 mV) */
    printf("hidden swing: rms %.3f deg/s against the true branch's %.3f and the mean of both's"
           " %.3f\n", sqrt(e_turns / N), sqrt(e_floor / N), sqrt(e_mean / N));
    CHECK(sqrt(e_turns / e_floor) < 1.7);
    CHECK(sqrt(e_turns / e_mean) < 0.5);
}

/* A curve without a loop (both branches the same: where a loop closes):
 * every reading hidden by the noise has no half loop to read its branch by;
 * the readings are the curve's inversion, none lost (NAN) or moved. */
static void test_hidden_closed(void)
{
    char text[4096];
    size_t at = (size_t)snprintf(text, sizeof text, "step,table_rate_deg_s,gyro_output_mV\n");
    for (int k = 0; k <= 24; k++) /* up, then down over the same points */
        at += (size_t)snprintf(text + at, sizeof text - at, "%d,%d,%d\n", k + 1,
                               k <= 12 ? -600 + 100 * k : 600 - 100 * (k - 12),
                               k <= 12 ? 3600 - 600 * k : -3600 + 600 * (k - 12));
    imd_curve c;
    imd_err err = {0};
    CHECK_INT(imd_curve_read(&c, imd_test_file("imd_test_closed.csv", text), &err), IMD_OK);
    if (err.status)
        return;
    /* held at 50 deg/s (one output for both branches), noise of 5 mV */
    static double out[N], in[N];
    static int outside[N];
    double held_out;
    imd_branch_output(&c.branch[IMD_RISING], 50, &held_out);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 31);
    for (int i = 0; i < N; i++)
        out[i] = round((held_out + gsl_ran_gaussian(rng, 5)) / 1.218) * 1.218;
    gsl_rng_free(rng);
    run(&c, IMD_DIRECTION_TURNS, out, N, in, outside);
    int differ = 0;
    for (int i = 0; i < N; i++) {
        double want;
        imd_branch_input(&c.branch[IMD_RISING], out[i], &want);
        differ += !(fabs(in[i] - want) <= 1e-9 * (1 + fabs(want)));
    }
    CHECK_INT(differ, 0);
    imd_curve_free(&c);
}

/* A reading's input does not depend on the window beyond the least one:
 * 20,000 readings of the held gyro (hidden runs, as in test_hidden_runs),
 * converted with the least window (1024 readings, calib's), 4096 and 8192,
 * come out the same to the bit, the chain over the hidden readings looking
 * back past the oldest reading not yet taken and ahead within the window. */
static void test_window(const imd_curve *c)
{
    enum { LONG = 20000 };
    static double out[LONG], in[3][LONG], drawn[LONG];
    static int outside[LONG], rising[LONG];
    static const size_t windows[3] = {0, 4096, 8192};
    held(c, 37, 0.05, 0.35, LONG, out, rising, drawn);
    for (int w = 0; w < 3; w++)
        run_window(c, IMD_DIRECTION_TURNS, windows[w], out, LONG, in[w], outside);
    int differ = 0, weighed = 0;
    double spe = 0, sp = 0, se = 0, spp = 0, see = 0;
    for (int i = 0; i < LONG; i++) {
        double a, b;
        imd_branch_input(&c->branch[IMD_RISING], out[i], &a);
        imd_branch_input(&c->branch[IMD_FALLING], out[i], &b);
        weighed += in[1][i] != a && in[1][i] != b && in[1][i] != 0.5 * (a + b);
        differ += !imd_test_same_bits(in[0][i], in[1][i]) ||
                  !imd_test_same_bits(in[2][i], in[1][i]);
        double p = in[1][i] - (rising[i] ? a : b), e = drawn[i]; /* the error the branch adds */
        spe += p * e, sp += p, se += e, spp += p * p, see += e * e;
    }
    /* its own noise does not choose a reading's branch (the noise is 0.35 of the loop: no
     * reading's own value joins its chance, step 6): the error the branch adds is not
     * correlated with the reading's noise */
    double own = (spe - sp * se / LONG) / sqrt((spp - sp * sp / LONG) * (see - se * se / LONG));
    /* measured: 15041 weighed, a correlation of 0.034; with the chain's own noise estimate
     * in the test of a doubtful reading's own value (2026-12-15, night) 11168 and 0.295 */
    printf("window: %d of %d readings weighed; %d differ between the windows; the branch's error"
           " correlated with the reading's own noise %.3f\n", weighed, LONG, differ, own);
    CHECK(weighed > LONG / 2);
    CHECK_INT(differ, 0);
    CHECK(fabs(own) < 0.1);
}

/* The memo of both branches' inputs (imd_curve.h): each reading's inputs as
 * the branches give them, to the bit, whatever the memo held.  More distinct
 * outputs than the memo has slots (so that outputs share slots and push each
 * other out), each met several times in a scrambled order, with outputs
 * outside the branches, both zeros, and none (NAN) among them. */
static void test_memo(const imd_curve *c)
{
    enum { DISTINCT = 3 << IMD_SERIES_MEMO_BITS, PUSHES = 8 * DISTINCT };
    const imd_branch *up = &c->branch[IMD_RISING], *down = &c->branch[IMD_FALLING];
    double lo = fmin(up->out_lo, down->out_lo), hi = fmax(up->out_hi, down->out_hi);
    imd_series s;
    imd_err err = {0};
    CHECK_INT(imd_series_init(&s, c, IMD_DIRECTION_TURNS, 0, 1.218, &err), IMD_OK);
    uint64_t state = 12345;
    long same = 0;
    for (long k = 0; k < PUSHES; k++) {
        state = state * 6364136223846793005u + 1442695040888963407u;
        long v = (long)((state >> 33) % DISTINCT);
        /* the values spread a little beyond both branches' outputs */
        double out = v == 0 ? NAN : v == 1 ? 0.0 : v == 2 ? -0.0
                     : lo - 0.05 * (hi - lo) + 1.1 * (hi - lo) * (double)v / DISTINCT;
        imd_series_push(&s, out);
        size_t i = (size_t)((s.pushed - 1) & (s.ring - 1));
        double r, f;
        imd_branch_input(up, out, &r);
        imd_branch_input(down, out, &f);
        same += imd_test_same_bits(s.r[i], r) && imd_test_same_bits(s.f[i], f);
        while (imd_series_ready(&s, 0)) {
            double in;
            imd_series_pop(&s, &in);
        }
    }
    printf("memo: %ld of %d readings inverted as the branches give them\n", same, PUSHES);
    CHECK_INT(same, PUSHES);
    imd_series_free(&s);
}

/* The still signal of bench_calib (bench/bench_still.h; docs/calib.md, "Speed"), here
 * through this test's set: every inertial channel at mid-scale with Gaussian noise of
 * 1.5 codes, where the noise hides the loops, so that the zigzag turns at the
 * noise's extremes, most of those turns are left unplaced (step 5) and the rest
 * placed, and the chain weighs the hidden readings.  The curve work's output is
 * pinned by a hash of its bits (FNV-1a): the shortcuts that spare work there (the
 * placement's bounds, docs/calib.md "Speed") must leave every reading as it was.  A
 * change that means to move these readings prints the new hash here. */
static void test_still_signal(imd_calib_set *set, const imd_layout *layout)
{
    enum { FRAMES = 100000 };
    imd_series series[NCH];
    const imd_sensor *sen[NCH];
    int mux[NCH];
    imd_err err = {0};
    for (int c = 0; c < NCH; c++) {
        sen[c] = imd_calib_sensor(set, chname[c]);
        mux[c] = layout->mux[imd_layout_channel(layout, chname[c])];
        double step = set->mV_per_code[mux[c]] * 1e-3 * sen[c]->curve_per_volt;
        CHECK_INT(imd_series_init(&series[c], &sen[c]->curve, IMD_DIRECTION_TURNS,
                                  IMD_CALIB_WINDOW, step, &err),
                  IMD_OK);
    }
    uint64_t state = BENCH_STILL_SEED, hash = 0xcbf29ce484222325u, turns = 0, unplaced = 0;
    long popped = 0;
    for (long k = 0; k <= FRAMES; k++)
        for (int c = 0; c < NCH; c++) {
            if (k < FRAMES) {
                int code = bench_still_code(&state);
                imd_series_push(&series[c],
                                imd_calib_volts(set, mux[c], code) * sen[c]->curve_per_volt);
            } else {
                imd_series_end(&series[c]);
            }
            while (imd_series_ready(&series[c], k == FRAMES)) {
                double in;
                imd_series_pop(&series[c], &in);
                unsigned char b[sizeof in];
                memcpy(b, &in, sizeof in);
                for (size_t i = 0; i < sizeof in; i++)
                    hash = (hash ^ b[i]) * 0x100000001b3u;
                popped++;
            }
        }
    for (int c = 0; c < NCH; c++) {
        turns += series[c].turns, unplaced += series[c].unplaced;
        imd_series_free(&series[c]);
    }
    printf("still signal: %ld readings, hash %016llx; %llu turns, %llu of them unplaced\n",
           popped, (unsigned long long)hash, (unsigned long long)turns,
           (unsigned long long)unplaced);
    CHECK_INT(popped, (long)FRAMES * NCH);
    /* (the noise's turns: most of them; with none, this signal's curve work ran at 16
     * M readings/s, against 21) */
    CHECK(unplaced > turns / 2 && unplaced < turns);
    CHECK(hash == 0x542730612baac4e9u);
}

int main(void)
{
    gsl_set_error_handler_off();
    imd_err err = {0};
    imd_calib_set set;
    imd_layout layout;
    imd_kin_config drop;
    if (imd_calib_read(&set, IMD_CALIB_DIR "/accel-pre-gyro-post.ini", &err) ||
        imd_layout_read(&layout, IMD_CALIB_DIR "/f8-layout.ini", &err) ||
        imd_kin_config_read(&drop, IMD_SOURCE_DIR "/tests/data/e2e/motion-drop.ini", &err)) {
        fprintf(stderr, "%s:%ld: %s\n", err.file, err.line, err.msg);
        return 1;
    }
    /* synth's key for the converter's noise */
    imd_synth_config cfg;
    const char *file = imd_test_file("imd_test_synth.ini", "[sensors]\nadc_noise_r_mV = 0.6\n");
    CHECK_INT(imd_synth_config_read(&cfg, file, &err), IMD_OK);
    CHECK_NEAR(cfg.adc_noise_V[IMD_KIN_R], 0.0006, 1e-15);
    CHECK_NEAR(cfg.adc_noise_V[IMD_KIN_P], 0, 0);

    test_edges(&imd_calib_sensor(&set, "p")->curve);
    test_hidden(&imd_calib_sensor(&set, "p")->curve);
    test_hidden_runs(&imd_calib_sensor(&set, "p")->curve);
    test_hidden_swing(&imd_calib_sensor(&set, "p")->curve);
    test_still(&imd_calib_sensor(&set, "p")->curve);
    test_hidden_closed();
    test_window(&imd_calib_sensor(&set, "p")->curve);
    test_memo(&imd_calib_sensor(&set, "p")->curve);
    test_still_signal(&set, &layout);
    test_table(&set, &layout, &drop, 0);
    test_table(&set, &layout, &drop, 1);
    imd_calib_free(&set);
    return TEST_REPORT();
}
