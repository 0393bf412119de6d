/* imd_num: the formatter byte for byte against snprintf ("%.15g" when it
 * reads back, else "%.17g") and the reader against strtod, on known hard
 * values and deterministic sweeps of each family that bench/check_num.c
 * draws at random by the hundred million. */
#include <float.h>
#include <stdint.h>

#include "imd_num.h"
#include "imd_test.h"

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
    if (!imd_test_same_bits(a, b) || e1 != e2) {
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

/* A quasi-random value in [0, 1): the fractional parts of i times the golden ratio */
static double golden(long i)
{
    double x = (double)i * 0.6180339887498949;
    return x - floor(x);
}

/* Deterministic sweeps of the hard families (bench/check_num.c, run by CTest
 * on a million values as unit_num_sample, draws them at random) */
static void test_families(void)
{
    mismatches = fast_misses = checked = 0;
    for (int q = -330; q <= 310; q++) { /* powers of ten and their neighbours */
        char s[32];
        snprintf(s, sizeof s, "1e%d", q);
        double p = strtod(s, NULL), up = p, down = p;
        check_format(p);
        for (int d = 0; d < 3; d++) {
            check_format(up = nextafter(up, INFINITY));
            check_format(down = nextafter(down, 0));
        }
    }
    for (long n = 1; n < 4096; n += 2) /* halfway and exact cases: n / 2^j, n 2^52 / 2^j */
        for (int j = 0; j < 64; j++) {
            check_format(ldexp((double)n, -j));
            check_format(ldexp((double)n * 4503599627370497.0, -j - 12));
        }
    for (long i = 0; i < 200000; i++) {
        double v = (golden(i) - 0.5) * 200; /* values of the streams' size */
        check_format(v);
        check_format(v / 1000);
        check_format((double)(i * 7) / 10); /* tenths: times */
        check_format(ldexp(golden(i) * 4503599627370496.0, -1074)); /* subnormals */
        check_format(ldexp(golden(i) + 1, (int)(i % 2046) - 1022)); /* every exponent */
        check_format(floor(golden(i) * 1e19) * 1000); /* integers beyond 2^53 */
    }
    check_format(NAN);
    check_format(-INFINITY);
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
    for (long i = 0; i < 100000; i++) {
        double vs[3] = {(golden(i) - 0.5) * 200, ldexp(golden(i) + 1, (int)(i % 2046) - 1022),
                        ldexp(golden(i) * 4503599627370496.0, -1074)};
        for (int k = 0; k < 3; k++) {
            for (size_t f = 0; f < sizeof fmts / sizeof fmts[0]; f++) {
                snprintf(s, sizeof s, fmts[f], vs[k]);
                check_read(s);
            }
            imd_num_format(s, vs[k]);
            check_read(s);
        }
        snprintf(s, sizeof s, "%.*e", (int)(i % 21), vs[0] * 1e6); /* 1 to 21 digits */
        check_read(s);
        s[strcspn(s, "e")] = '\0'; /* the same digits, no exponent */
        check_read(s);
    }
    for (long i = 0; i < 100000; i++) { /* exact midpoints between neighbours, as integers */
        uint64_t m = (1ULL << 52) + (uint64_t)(golden(i) * 4503599627370496.0);
        int sh = 1 + (int)(i % 10);
        uint64_t mid = (2 * m + 1) << (sh - 1); /* (2m + 1) 2^(sh-1): half way, an integer */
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

/* imd_num_read: a plain decimal and nothing else (docs/formats.md, "Reading");
 * strtod's extensions refused with their cause */
static void test_strict(void)
{
    static const struct {
        const char *s;
        imd_num_cause cause;
        double value;
    } cases[] = {
        {"0", IMD_NUM_OK, 0},
        {"-0.5", IMD_NUM_OK, -0.5},
        {"+1", IMD_NUM_OK, 1},
        {".5", IMD_NUM_OK, 0.5},
        {"5.", IMD_NUM_OK, 5},
        {"2.0e-1", IMD_NUM_OK, 0.2},
        {"0.40000000000000002", IMD_NUM_OK, 0.4},
        {"1E3", IMD_NUM_OK, 1000},
        {"1e-400", IMD_NUM_OK, 0}, /* below the least subnormal: rounds to 0, as strtod */
        {"123456789012345678901234567890", IMD_NUM_OK, 1.2345678901234568e29}, /* strtod's */
        {"1e0000001", IMD_NUM_OK, 10},                                        /* strtod's */
        {"0x10", IMD_NUM_HEX, 0},
        {"0X1P-3", IMD_NUM_HEX, 0},
        {"-0x1p-3", IMD_NUM_HEX, 0},
        {"0x", IMD_NUM_HEX, 0},
        {"inf", IMD_NUM_NOT_FINITE, 0},
        {"-Infinity", IMD_NUM_NOT_FINITE, 0},
        {"nan", IMD_NUM_NOT_FINITE, 0},
        {"NAN(123)", IMD_NUM_NOT_FINITE, 0},
        {"1e999", IMD_NUM_NOT_FINITE, 0},
        {"-1e400", IMD_NUM_NOT_FINITE, 0},
        {"123456789012345678901234567890e300", IMD_NUM_NOT_FINITE, 0},
        {"", IMD_NUM_NOT_NUMBER, 0},
        {" 1", IMD_NUM_NOT_NUMBER, 0},
        {"1 ", IMD_NUM_NOT_NUMBER, 0},
        {"3\n", IMD_NUM_NOT_NUMBER, 0},
        {"1,5", IMD_NUM_NOT_NUMBER, 0},
        {".", IMD_NUM_NOT_NUMBER, 0},
        {"-", IMD_NUM_NOT_NUMBER, 0},
        {"1e", IMD_NUM_NOT_NUMBER, 0},
        {"1e+", IMD_NUM_NOT_NUMBER, 0},
        {"e5", IMD_NUM_NOT_NUMBER, 0},
        {"--1", IMD_NUM_NOT_NUMBER, 0},
        {"1.2.3", IMD_NUM_NOT_NUMBER, 0},
        {"information", IMD_NUM_NOT_NUMBER, 0},
        {"12345678901234567890123x", IMD_NUM_NOT_NUMBER, 0}, /* long, then not a number */
        {"1e12345678x", IMD_NUM_NOT_NUMBER, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double v = -42;
        imd_num_cause c = imd_num_read(cases[i].s, &v);
        if (c != cases[i].cause)
            fprintf(stderr, "  imd_num_read(\"%s\")\n", cases[i].s);
        CHECK_INT(c, cases[i].cause);
        CHECK(c == IMD_NUM_OK ? imd_test_same_bits(v, cases[i].value) : v == -42);
    }
    CHECK_STR(imd_num_cause_text(IMD_NUM_HEX), "is hex, not a decimal number");
    CHECK_STR(imd_num_cause_text(IMD_NUM_NOT_FINITE), "is not a finite number");
    CHECK_STR(imd_num_cause_text(IMD_NUM_NOT_NUMBER), "is not a number");
}

int main(void)
{
    test_strict();
    test_known();
    test_log_estimates();
    test_families();
    test_reading();
    return TEST_REPORT();
}
