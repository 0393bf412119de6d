/* The still signal of bench_calib, which test_hysteresis's test_still_signal pins bit for bit:
 * an input at mid-scale with Gaussian noise of 1.5 codes (a sum of four uniforms, by
 * xorshift64*), where the noise hides every loop. */
#ifndef IMD_BENCH_STILL_H
#define IMD_BENCH_STILL_H

#include <math.h>
#include <stdint.h>

#define BENCH_STILL_SEED 0x9E3779B97F4A7C15u

/* the next code of the still signal, from the generator's state */
static inline int bench_still_code(uint64_t *state)
{
    double u = 0;
    for (int i = 0; i < 4; i++) {
        *state ^= *state >> 12, *state ^= *state << 25, *state ^= *state >> 27;
        u += (double)((*state * 0x2545F4914F6CDD1Du) >> 11) / 9007199254740992.0;
    }
    return 2064 + (int)lround((u - 2) * 1.5 * sqrt(3.0));
}

#endif
