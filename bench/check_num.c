/* The long check of imd_num (docs/performance.md): imd_num_format against
 * snprintf's "%.15g, else %.17g" byte for byte, and imd_num_strtod against
 * strtod (the same double and the same end) on what both formatters write,
 * over N values (default 300 million) drawn from six families in turn:
 *   any bit pattern (every exponent, subnormals, infinities, NaNs);
 *   subnormals alone;
 *   values of the streams' size (uniform in +-100, and the same / 1000);
 *   tenths (times: k / 10);
 *   powers of ten and their neighbours within 8 ulps (10^-330 .. 10^310);
 *   halfway and exact cases: n / 2^j, n odd, j < 64 (decimals that end in 5
 *   at the 16th or 18th digit, where a rounding tie is decided).
 * Prints the counts, the mismatches (the first few in full), how many went
 * to the fallback, and the time per value of each side.  Exit status 1 on
 * any mismatch.  A check, not a test: it runs for minutes (target check-num).
 * Usage: check_num [N [SEED]]   (runs with different seeds draw different values) */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "imd_num.h"

static uint64_t state = 0x243F6A8885A308D3ULL;

static uint64_t next(void) /* splitmix64 */
{
    uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double from_bits(uint64_t b)
{
    double d;
    memcpy(&d, &b, sizeof d);
    return d;
}

static uint64_t bits_of(double d)
{
    uint64_t b;
    memcpy(&b, &d, sizeof b);
    return b;
}

/* argument i as a whole number into *v, which keeps its default where there is none;
 * 0 where the argument is not one */
static int number_arg(int argc, char **argv, int i, long *v)
{
    if (argc <= i)
        return 1;
    char *end;
    *v = strtol(argv[i], &end, 10);
    return end != argv[i] && !*end;
}

static double value(long i)
{
    switch (i % 6) {
    case 0:
        return from_bits(next());
    case 1:
        return from_bits(next() & 0x800FFFFFFFFFFFFFULL);
    case 2: {
        double v = ((double)(next() >> 11) / 9007199254740992.0 - 0.5) * 200;
        return next() & 1 ? v : v / 1000;
    }
    case 3:
        return (double)(int64_t)(next() >> 34) / 10;
    case 4: {
        int q = (int)(next() % 641) - 330;
        char s[16];
        snprintf(s, sizeof s, "1e%d", q);
        uint64_t b;
        double p = strtod(s, NULL);
        memcpy(&b, &p, sizeof b);
        return from_bits(b + (uint64_t)((int64_t)(next() % 17) - 8));
    }
    default: {
        int j = (int)(next() % 64);
        return ldexp((double)(next() >> (11 + next() % 40) | 1), -j);
    }
    }
}

int main(int argc, char **argv)
{
    long n = 300000000L, seed = 0;
    if (!number_arg(argc, argv, 1, &n) || !number_arg(argc, argv, 2, &seed)) {
        fprintf(stderr, "usage: check_num [N [SEED]] (whole numbers)\n");
        return 2;
    }
    state += 0x9E3779B97F4A7C15ULL * (uint64_t)seed;
    long bad_format = 0, bad_read = 0, fallback = 0, reads = 0;
    double t_ours = 0, t_libc = 0;
    char a[IMD_NUM_BUF], b[IMD_NUM_BUF];
    for (long i = 0; i < n; i++) {
        double v = value(i);
        double t0 = bench_now();
        int la = imd_num_format(a, v);
        double t1 = bench_now();
        int lb = imd_num_format_printf(b, v);
        double t2 = bench_now();
        t_ours += t1 - t0;
        t_libc += t2 - t1;
        if (la != lb || memcmp(a, b, (size_t)la + 1) != 0) {
            if (bad_format++ < 10)
                printf("format %a: \"%s\", printf \"%s\"\n", v, a, b);
        }
        if (isfinite(v) && i % 64 == 0) {
            char c[IMD_NUM_BUF];
            fallback += imd_num_format_fast(c, v) == 0;
        }
        /* reading back: our text, and printf's %.17g */
        const char *texts[2] = {a, b};
        if (i % 2)
            snprintf(b, sizeof b, "%.17g", v);
        for (int k = 0; k < 2; k++) {
            char *e1, *e2;
            double x = imd_num_strtod(texts[k], &e1), y = strtod(texts[k], &e2);
            reads++;
            if (bits_of(x) != bits_of(y) || e1 != e2) {
                if (bad_read++ < 10)
                    printf("read \"%s\": %a, strtod %a\n", texts[k], x, y);
            }
        }
        if (i && i % 50000000 == 0) {
            printf("#   %ld values so far, %ld and %ld mismatches\n", i, bad_format, bad_read);
            fflush(stdout);
        }
    }
    printf("check_num: %ld values formatted, %ld mismatches; %ld strings read, %ld mismatches\n",
           n, bad_format, reads, bad_read);
    long sampled = n / 64 + 1; /* every 64th value */
    printf("check_num: %.5f%% of the sampled values went to the fallback\n",
           100.0 * (double)fallback / (double)sampled);
    printf("check_num: imd_num_format %.1f ns a value, snprintf and strtod %.1f ns (with the "
           "clock's overhead)\n",
           1e9 * t_ours / (double)n, 1e9 * t_libc / (double)n);
    return bad_format || bad_read;
}
