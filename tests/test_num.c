/* imd_num: the formatter byte for byte against snprintf ("%.15g" when it
 * reads back, else "%.17g") and the reader against strtod, on known hard
 * values and a sample of each family that bench/check_num.c runs by the
 * hundred million. */
#include <float.h>
#include <stdint.h>

#include "imd_num.h"
#include "imd_test.h"

static uint64_t rng = 0x9E3779B97F4A7C15ULL;

static uint64_t next(void) /* splitmix64 */
{
    uint64_t z = (rng += 0x9E3779B97F4A7C15ULL);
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

static long mismatches, fast_misses, checked;

static void check_format(double v)
{
    char got[IMD_NUM_BUF], want[IMD_NUM_BUF], fast[IMD_NUM_BUF];
    int n = imd_num_format(got, v), m = imd_num_format_printf(want, v);
    checked++;
    if (n != m || strcmp(got, want) != 0) {
        if (mismatches++ < 10)
            fprintf(stderr, "format %a: \"%s\", printf \"%s\"\n", v, got, want);
    }
    if (isfinite(v) && !imd_num_format_fast(fast, v)) {
        fast_misses++;
        if (getenv("IMD_TEST_VERBOSE"))
            fprintf(stderr, "fallback: %a %s\n", v, want);
    }
}

static void check_read(const char *s)
{
    char *e1, *e2;
    double a = imd_num_strtod(s, &e1), b = strtod(s, &e2);
    checked++;
    if (memcmp(&a, &b, sizeof a) != 0 || e1 != e2) {
        if (mismatches++ < 10)
            fprintf(stderr, "read \"%s\": %a (end +%td), strtod %a (end +%td)\n", s, a, e1 - s, b,
                    e2 - s);
    }
}

static void test_known(void)
{
    char buf[IMD_NUM_BUF];
    CHECK_STR((imd_num_format(buf, 0.1), buf), "0.1");
    CHECK_STR((imd_num_format(buf, 0.1 + 0.2), buf), "0.30000000000000004");
    CHECK_STR((imd_num_format(buf, 1.0 / 3), buf), "0.33333333333333331");
    CHECK_STR((imd_num_format(buf, 5e-324), buf), "4.94065645841247e-324");
    CHECK_STR((imd_num_format(buf, 1e22), buf), "1e+22");
    CHECK_STR((imd_num_format(buf, 5e22), buf), "5e+22");
    CHECK_STR((imd_num_format(buf, 1e15), buf), "1e+15");
    CHECK_STR((imd_num_format(buf, 123456789012345.0), buf), "123456789012345");
    CHECK_STR((imd_num_format(buf, 1234567890123456.0), buf), "1234567890123456");
    CHECK_STR((imd_num_format(buf, 0.0001), buf), "0.0001");
    CHECK_STR((imd_num_format(buf, 0.00001), buf), "1e-05");
    CHECK_STR((imd_num_format(buf, -2.5), buf), "-2.5");
    CHECK_STR((imd_num_format(buf, -0.0), buf), "-0");
    CHECK_STR((imd_num_format(buf, DBL_MAX), buf), "1.7976931348623157e+308");
    CHECK_STR((imd_num_format(buf, 125000000000000.125), buf), "125000000000000.12");
    CHECK_STR((imd_num_format(buf, 9007199254740993.0), buf), "9007199254740992");
    /* the fast path answers the common cases itself */
    CHECK(imd_num_format_fast(buf, 0.1) == 3);
    CHECK(imd_num_format_fast(buf, -17.049173411513173) == 19);
    CHECK_STR((imd_num_format(buf, 0.000012345678901234567), buf), "1.2345678901234568e-05");
    CHECK(imd_num_format_fast(buf, INFINITY) == 0);

    double v;
    CHECK(imd_num_parse_fast("0.30000000000000004", &v) && v == 0.1 + 0.2);
    CHECK(imd_num_parse_fast("-17.049173411513173", &v) && v == -17.049173411513173);
    CHECK(imd_num_parse_fast("-0", &v) && v == 0 && signbit(v));
    CHECK(imd_num_parse_fast("1e5", &v) && v == 1e5);
    CHECK(!imd_num_parse_fast("1e", &v));
    CHECK(!imd_num_parse_fast(" 1", &v));
    CHECK(!imd_num_parse_fast("0x10", &v));
    CHECK(!imd_num_parse_fast("1e-400", &v)); /* underflow: strtod's (and its errno) */
}

/* the exponent estimates, over every exponent they serve */
static void test_log_estimates(void)
{
    for (int n = -1650; n <= 1650; n++) {
        long double l = (long double)n * 0.301029995663981195213738894724493027L;
        CHECK_INT(imd_num_log10_pow2(n), (int)floorl(l));
    }
    for (int q = -642; q <= 642; q++) {
        long double l = (long double)q * 3.32192809488736234787031942948939018L;
        CHECK_INT(imd_num_log2_pow10(q), (int)floorl(l));
    }
}

static void test_families(void)
{
    mismatches = fast_misses = checked = 0;
    long per = 200000;
    for (long i = 0; i < per; i++) { /* any bit pattern: every exponent, subnormals, nan */
        check_format(from_bits(next()));
        check_format(from_bits(next() & 0x800FFFFFFFFFFFFFULL)); /* subnormals */
    }
    for (long i = 0; i < per; i++) { /* values of the streams' size */
        double v = ((double)(next() >> 11) / 9007199254740992.0 - 0.5) * 200;
        check_format(v);
        check_format(v / 1000);
        check_format((double)(int64_t)(next() >> 40) / 10); /* tenths: times */
    }
    for (int q = -330; q <= 310; q++) { /* powers of ten and their neighbours */
        char s[32];
        snprintf(s, sizeof s, "1e%d", q);
        double p = strtod(s, NULL);
        for (int d = -3; d <= 3; d++) {
            uint64_t b;
            memcpy(&b, &p, sizeof b);
            check_format(from_bits(b + (uint64_t)d));
        }
    }
    for (long i = 0; i < per; i++) { /* halfway and exact cases: n / 2^j */
        int j = (int)(next() % 64);
        check_format(ldexp((double)(next() >> (11 + next() % 40) | 1), -j));
    }
    CHECK_INT(mismatches, 0);
    printf("format: %ld values, %ld to the fallback\n", checked, fast_misses);
    /* the fallback is for ties and edges, not for ordinary values */
    CHECK(fast_misses < checked / 1000);
}

static void test_reading(void)
{
    mismatches = checked = 0;
    char s[64];
    static const char *const fmts[] = {"%.17g", "%.15g", "%.16g", "%.3g", "%.19e", "%.8f"};
    for (long i = 0; i < 200000; i++) {
        double v = from_bits(next());
        for (size_t f = 0; f < sizeof fmts / sizeof fmts[0]; f++) {
            snprintf(s, sizeof s, fmts[f], v);
            check_read(s);
        }
        imd_num_format(s, v);
        check_read(s);
        double w = ((double)(next() >> 11) / 9007199254740992.0 - 0.5) * 200;
        snprintf(s, sizeof s, "%.17g", w);
        check_read(s);
        imd_num_format(s, w);
        check_read(s);
    }
    for (long i = 0; i < 200000; i++) { /* random digit strings, up to 21 digits */
        int nd = 1 + (int)(next() % 21), dot = (int)(next() % (unsigned)(nd + 1)), n = 0;
        if (next() & 1)
            s[n++] = '-';
        for (int d = 0; d < nd; d++) {
            if (d == dot)
                s[n++] = '.';
            s[n++] = (char)('0' + next() % 10);
        }
        if (next() & 1)
            n += snprintf(s + n, sizeof s - (size_t)n, "e%d", (int)(next() % 700) - 350);
        s[n] = '\0';
        check_read(s);
    }
    for (long i = 0; i < 100000; i++) { /* exact midpoints between neighbours, as integers */
        uint64_t m = (next() >> 11) | 1ULL << 52;
        int sh = (int)(next() % 11);
        uint64_t mid = (2 * m + 1) << sh >> 1; /* (2m+1) 2^(sh-1), integer for sh >= 1 */
        if (sh == 0 || mid >> 63)
            continue;
        snprintf(s, sizeof s, "%llu", (unsigned long long)mid);
        check_read(s);
    }
    static const char *const odd[] = {"", "-", "+", ".", "1e", "1e+", "e5", " 1", "1 ", "0x1p3",
                                      "inf", "nan", "1e400", "-1e400", "1e-400", "4.9e-324",
                                      "2.2250738585072011e-308", "1.7976931348623159e308",
                                      "00000000000000000000000000000001", "1.", ".5", "+.5e-3",
                                      "123456789012345678901234567890", "0e999999999"};
    for (size_t i = 0; i < sizeof odd / sizeof odd[0]; i++)
        check_read(odd[i]);
    CHECK_INT(mismatches, 0);
    printf("read: %ld strings\n", checked);
}

int main(void)
{
    test_known();
    test_log_estimates();
    test_families();
    test_reading();
    return TEST_REPORT();
}
