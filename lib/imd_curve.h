/* imd_curve: a sensor's calibration curve with hysteresis (seed Sec. 3.8.1,
 * App. C4): two branches, one for a rising input and one for a falling input,
 * each a monotone piecewise cubic without spurious extrema (GSL's Steffen
 * method, which serves the purpose of the seed's TRPLV/TRPLS), inverted to
 * give the input from the output. */
#ifndef IMD_CURVE_H
#define IMD_CURVE_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include <gsl/gsl_interp.h>

#include "imd_err.h"

/* A branch is the function input(output): calib's direction, evaluated
 * directly.  The forward direction (for encoders) is its exact inverse,
 * found by bisection, so that encoding and calibrating undo each other. */
typedef struct imd_branch {
    size_t n;
    double *in;  /* ascending */
    double *out; /* strictly monotone in `in` */
    double *out_sorted, *in_by_out; /* the same nodes, output ascending */
    gsl_interp *inverse;            /* input of output: GSL's Steffen (checks the nodes; the
                                       tests' reference for the evaluation below) */
    double *coef;                   /* per interval of out_sorted: the cubic's a, b, c, d */
    size_t *cell, ncell;            /* a table of the output range: the interval at each cell */
    double cell_scale;              /* cells per output unit */
    double in_lo, in_hi, out_lo, out_hi;
} imd_branch;

enum { IMD_FALLING = 0, IMD_RISING = 1 };

typedef struct imd_curve {
    char path[256];
    imd_branch branch[2]; /* [IMD_FALLING], [IMD_RISING]: by the input's direction */
    int slope;            /* +1: the output rises with the input; -1: it falls (the gyros) */
    int merged;           /* readings merged at turning points (loop files) */
} imd_curve;

/* Read a curve file.  Two shapes (docs/calib.md):
 *   a loop, as measured:  step,INPUT_unit,OUTPUT_unit   (rows in the order taken)
 *   two branches:         INPUT_unit,output_rising_unit,output_falling_unit
 * In a loop a point joins the rising branch when the input rose into it or
 * rises out of it, the falling branch likewise; the two readings of a turning
 * point (inputs closer than a tenth of the median step) are merged by
 * averaging.  Empty cells are left out (unreadable values).  A branch that is
 * not strictly monotone after that is refused, naming the file and row. */
imd_status imd_curve_read(imd_curve *curve, const char *path, imd_err *err);
void imd_curve_free(imd_curve *curve);

/* One branch: the input for an output, or the output for an input.
 * Returns 0, or 1 when the argument lies outside the branch (nothing is
 * extrapolated; *result is then NAN). */
int imd_branch_input(const imd_branch *b, double out, double *in);
int imd_branch_output(const imd_branch *b, double in, double *out);

/* The hysteresis rule (seed Sec. 3.8.1): each reading is compared with the
 * previous present reading of the same series to tell whether the input was
 * rising or falling, and that branch is used.  The output's change is turned
 * into the input's by the curve's slope (a gyro's voltage falls as the rate
 * rises).  A reading equal to the previous one keeps the last direction.
 * Until a direction is known (the first reading) the mean of both branches
 * is used. */
typedef struct imd_hysteresis {
    int direction; /* IMD_RISING, IMD_FALLING, or -1: not known yet */
    int have_previous;
    double previous;
} imd_hysteresis;

void imd_hysteresis_init(imd_hysteresis *h);

/* The input for output `out`; returns 0, or 1 when out of range (*in = NAN). */
int imd_curve_input(const imd_curve *c, imd_hysteresis *h, double out, double *in);

/* The forward direction, for encoders: the output for input `in` reached
 * from `previous_in` (equal inputs keep *direction). */
int imd_curve_output(const imd_curve *c, int *direction, double previous_in, double in,
                     double *out);

/* ---- a series: one channel's readings in time order, each on its branch -------------- */

/* How a reading's branch is chosen. */
typedef enum imd_direction_rule {
    IMD_DIRECTION_TURNS,   /* the default: the input's turning points, from the record */
    IMD_DIRECTION_PREVIOUS /* the seed's: each reading against the previous (imd_curve_input) */
} imd_direction_rule;

/* The turning-point rule (docs/calib.md).  Each reading is inverted on both
 * branches; their midpoint m follows the input, but jumps by the loop's width
 * at every branch change, onward, so that the input's turns are the extremes
 * of m.  A turn is confirmed when m falls back from its running extreme by
 * more than tau (its own hysteresis: a few times the noise of m, estimated as
 * the record goes, or a converter step or two); the turn is then placed near
 * the extreme and the readings from there on take the other branch.  Where
 * the noise hides the loop (the threshold wider than it, and the input
 * making no swing of its own), or the input stands still while its branch
 * changes (one step of m, which the zigzag reads as motion), each reading
 * weighs both branches by its chance of each, read from its neighbours'
 * readings by a two-state Markov chain over the branch (the zigzag's
 * branches where the readings show the input's own motion, the mean of both
 * where they fit no chain).
 * Decisions wait for a lookahead window: a reading is final `window - 1`
 * readings later, and memory is twice the window's, whatever the record's
 * length. */
#define IMD_SERIES_ORDERS 7
/* The memo of both branches' inputs for an output (IMD_DIRECTION_TURNS):
 * IMD_SERIES_MEMO_SLOTS slots, one output each, chosen by a hash of its bits.
 * A channel's outputs are its converter's codes, at most 4094; an output met
 * again is not inverted again unless another took its slot in between.  Of
 * a signal's n codes, a share of about (1 - 1/4096)^(n - 1) has a slot to
 * itself: 93 % of 300, 75 % of 1200. */
#define IMD_SERIES_MEMO_BITS 12
#define IMD_SERIES_MEMO_SLOTS ((size_t)1 << IMD_SERIES_MEMO_BITS)
typedef struct imd_memo {
    uint64_t bits; /* the output's bits; an empty slot holds NAN's, with NAN inputs */
    double r, f;   /* its inputs on the rising and the falling branch (NAN: outside) */
} imd_memo;

typedef struct imd_series {
    const imd_curve *curve;
    imd_direction_rule rule;
    imd_hysteresis seed;  /* IMD_DIRECTION_PREVIOUS */
    size_t window;        /* the readings a decision waits for: a power of 2; 1 for the seed's
                             rule */
    size_t ring;          /* the readings kept: twice the window (the chain over hidden
                             readings looks back past the oldest one not yet taken); 1 */
    double *out;          /* each reading's output (NAN: none) */
    double *r, *f;        /* it on the rising and the falling branch (NAN: outside); for
                             IMD_DIRECTION_PREVIOUS, r is the seed's answer */
    signed char *branch;  /* IMD_RISING, IMD_FALLING, or -1: not known (the mean of both) */
    unsigned char *blind; /* 1: the noise hides the loop there: both branches weighed */
    imd_memo *memo;       /* both branches' inputs of outputs seen (IMD_DIRECTION_TURNS) */
    double *rising;       /* there, the chance of the rising branch (imd_series_hidden) */
    uint64_t hidden_end;  /* the readings before it have their chance */
    uint64_t pushed, judged, popped;
    int direction;        /* of the open segment; -1 before the first turn */
    int have_m;           /* a value of m has been judged */
    double ext, lo, hi;   /* the running extreme of m (lo and hi before the first turn) */
    uint64_t ext_k, lo_k, hi_k; /* their readings */
    uint64_t seg_k;       /* where the last turn put the change of branch (placed or not) */
    int seg_blind;        /* the segment that ended there was marked blind */
    int pending;          /* the direction of a turn found but not yet placed, or -1 */
    uint64_t pending_j;   /* the extreme of m it was found at */
    uint64_t turns;       /* turns placed (or left unplaced: below) */
    uint64_t unplaced;    /* of them, left at m's extreme: the noise's (docs/calib.md, step 5) */
    double gap;           /* readings between turns placed, a running mean (0: none yet) */
    double step_in;       /* a converter step in the curve's input units */
    double mh[16];        /* the last values of m, for the differences */
    double spread[IMD_SERIES_ORDERS];  /* medians of |difference| of order 2 to 8 */
    uint64_t nm;          /* values of m seen */
    double sigma;         /* the noise of m */
} imd_series;

/* `step_out` is one converter step in the curve's output units (the
 * acquisition table's scale times curve_per_volt); `window` is rounded up to
 * a power of 2 (the seed's rule needs none: 1). */
imd_status imd_series_init(imd_series *s, const imd_curve *c, imd_direction_rule rule,
                           size_t window, double step_out, imd_err *err);
void imd_series_free(imd_series *s);
/* The next reading's output in the curve's units, or NAN for a reading that
 * has none (missing, saturated): it is skipped by the rule. */
void imd_series_push(imd_series *s, double out);
/* The record has ended: decide its last readings. */
void imd_series_end(imd_series *s);
/* 1 when the oldest reading not yet taken is final (all of them when the
 * record has ended: `end`).  (Inline, as the next one: called for every
 * reading.) */
static inline int imd_series_ready(const imd_series *s, int end)
{
    if (s->pushed == s->popped)
        return 0;
    return end || s->pushed - s->popped >= s->window;
}

/* The input of hidden reading k (both branches hold its output): each
 * branch weighed by its chance from the neighbours' readings (or, in a
 * hidden swing, the branch of the span's smoothest sequence).  Internal to
 * imd_series_pop (k the reading being taken, in order): not for callers. */
double imd_series_hidden(imd_series *s, uint64_t k);

/* Take it: its input (NAN when none, or outside its branch); returns 0, or 1
 * when the reading had an output but it lies outside the branch (flag R). */
static inline int imd_series_pop(imd_series *s, double *in)
{
    uint64_t k = s->popped++;
    size_t i = (size_t)(k & (s->ring - 1));
    if (isnan(s->out[i])) {
        *in = NAN;
        return 0;
    }
    double r = s->r[i], f;
    if (s->rule == IMD_DIRECTION_PREVIOUS) {
        *in = r;
        return isnan(r);
    }
    f = s->f[i];
    /* (where the noise hides the loop, both branches weighed where both hold
     * the output; the branch found where only one does) */
    if (s->blind[i] && !isnan(r) && !isnan(f)) {
        *in = imd_series_hidden(s, k);
        return 0;
    }
    signed char b = s->branch[i];
    *in = b == IMD_RISING ? r : b == IMD_FALLING ? f : isnan(r) || isnan(f) ? NAN : 0.5 * (r + f);
    return isnan(*in);
}

#endif
