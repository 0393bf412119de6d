#include "imd_num.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

__extension__ typedef unsigned __int128 u128;

/* 10^q ~ imd_num_pow10[q - IMD_NUM_POW10_MIN] * 2^(imd_num_log2_pow10(q) - 127), the
 * 128-bit mantissa {high 64, low 64} rounded down: generated at build time by
 * lib/imd_num_gen.c, exact for 0 <= q <= 55 */
extern const uint64_t imd_num_pow10[IMD_NUM_POW10_MAX - IMD_NUM_POW10_MIN + 1][2];

static const uint64_t pow10_u64[20] = {1ULL,
                                       10ULL,
                                       100ULL,
                                       1000ULL,
                                       10000ULL,
                                       100000ULL,
                                       1000000ULL,
                                       10000000ULL,
                                       100000000ULL,
                                       1000000000ULL,
                                       10000000000ULL,
                                       100000000000ULL,
                                       1000000000000ULL,
                                       10000000000000ULL,
                                       100000000000000ULL,
                                       1000000000000000ULL,
                                       10000000000000000ULL,
                                       100000000000000000ULL,
                                       1000000000000000000ULL,
                                       10000000000000000000ULL};

static const char two_digits[] = "00010203040506070809101112131415161718192021222324252627282930"
                                 "31323334353637383940414243444546474849505152535455565758596061"
                                 "6263646566676869707172737475767778798081828384858687888990919293"
                                 "949596979899";

/* ---- writing ---------------------------------------------------------------------------- */

int imd_num_format_printf(char *buf, double value)
{
    int n = snprintf(buf, IMD_NUM_BUF, "%.15g", value);
    if (strtod(buf, NULL) != value)
        n = snprintf(buf, IMD_NUM_BUF, "%.17g", value);
    return n;
}

/* y / 10^r rounded to nearest, ties to even, where y = yint + frac / 2^64 when
 * exact, else y lies in (yint + frac / 2^64, yint + (frac + 2) / 2^64).
 * 1 when rounded up, 0 when down, -1 in doubt; *f is the part of y below
 * 10^r (yint / 10^r), in 2^-64 units.  Inlined with r constant, so that the
 * divisions are multiplications. */
static inline __attribute__((always_inline)) int round_div(uint64_t yint, uint64_t frac,
                                                           int exact, int r, u128 *f)
{
    uint64_t div = pow10_u64[r];
    u128 ff = (u128)(yint % div) << 64 | frac, half = (u128)div << 63;
    *f = ff;
    if (exact)
        return ff > half || (ff == half && (yint / div & 1));
    if (ff >= half)
        return 1;
    return ff + 2 > half ? -1 : 0;
}

/* the 8 digits of v < 10^8, with the SWAR trick of Lemire's "Faster
 * integer to string" (one 64-bit word, two 4-digit halves, then pairs, then
 * digits; 10486 / 2^20 and 103 / 2^10 divide by 100 and 10 in range) */
static inline void eight_digits(char *d, uint32_t v)
{
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    uint64_t x = (uint64_t)(v % 10000) << 32 | v / 10000;
    uint64_t y = (x * 10486 >> 20) & 0x0000007F0000007FULL;
    x = (x - y * 100) << 16 | y;
    y = (x * 103 >> 10) & 0x000F000F000F000FULL;
    x = (x - y * 10) << 8 | y;
    x |= 0x3030303030303030ULL;
    memcpy(d, &x, 8);
#else
    uint32_t a = v / 10000, b = v % 10000;
    memcpy(d, two_digits + 2 * (a / 100), 2);
    memcpy(d + 2, two_digits + 2 * (a % 100), 2);
    memcpy(d + 4, two_digits + 2 * (b / 100), 2);
    memcpy(d + 6, two_digits + 2 * (b % 100), 2);
#endif
}

/* q's `digits` (15 or 17) digits, q < 10^digits, in %g's layout of
 * q 10^(x - digits + 1).  Copies are of fixed sizes (inlined moves), so
 * that it writes up to 36 bytes past p whatever the length. */
static inline __attribute__((always_inline)) char *write_g(char *p, uint64_t q, const int digits,
                                                           int x)
{
    char buf[49], *d = buf + 1;
    uint32_t hi = (uint32_t)(q / 100000000), lo = (uint32_t)(q % 100000000);
    if (digits == 17) { /* 1 + 8 + 8 */
        d[0] = (char)('0' + hi / 100000000);
        eight_digits(d + 1, hi % 100000000);
    } else { /* 7 + 8: the first 8 from hi < 10^7, its leading 0 before d */
        eight_digits(buf, hi);
    }
    eight_digits(d + digits - 8, lo);
    memset(d + digits, '0', sizeof buf - 1 - (size_t)digits);
    int nd = digits;
    while (nd > 1 && d[nd - 1] == '0') /* %g drops trailing zeros */
        nd--;
    if (x < -4 || x >= digits) { /* d.ddde+XX */
        p[0] = d[0];
        if (nd > 1) {
            p[1] = '.';
            memcpy(p + 2, d + 1, 16);
            p += nd + 1;
        } else {
            p++;
        }
        *p++ = 'e';
        *p++ = x < 0 ? '-' : '+';
        int ax = x < 0 ? -x : x;
        if (ax >= 100) {
            *p++ = (char)('0' + ax / 100);
            ax %= 100;
        }
        memcpy(p, two_digits + 2 * ax, 2);
        p += 2;
    } else if (x >= 0) { /* x + 1 digits before the point (zeros where d has no more) */
        int ni = x + 1;
        memcpy(p, d, 17);
        if (nd <= ni) {
            p += ni;
        } else {
            p[ni] = '.';
            memcpy(p + ni + 1, d + ni, 16);
            p += nd + 1;
        }
    } else { /* 0.000ddd */
        memcpy(p, "0.000", 5);
        p += 1 - x;
        memcpy(p, d, 17);
        p += nd;
    }
    *p = '\0';
    return p;
}

/* The rest of imd_num_format_fast, for y of L digits (inlined with L constant).
 *
 * Does the correctly rounded 15-digit decimal read back to the value?  It
 * does when its distance from the value is below half the gap to the
 * neighbouring double (ties: when m is even, as strtod rounds them).  Half
 * the gap is 2^(e-1) 10^k in units of y: T 2^(lz-1) units of M T, half_gap =
 * T >> (65 + t - lz) in units of frac; below a power of two the gap is half
 * as wide.  The end of the text, or NULL in doubt. */
static inline __attribute__((always_inline)) char *finish(char *p, uint64_t yint, uint64_t frac,
                                                          int exact, const int L, int k,
                                                          u128 half_gap, int below_power_of_two)
{
    u128 f15, f17;
    int up15 = round_div(yint, frac, exact, L - 15, &f15);
    if (up15 < 0)
        return NULL;
    u128 dist = up15 ? ((u128)pow10_u64[L - 15] << 64) - f15 : f15;
    if (!up15 && below_power_of_two)
        half_gap >>= 1;
    /* dist is exact, or low by less than 2; half_gap low by less than 1 */
    uint64_t q;
    int digits, r;
    if (dist + 2 <= half_gap) {
        digits = 15, r = L - 15;
        q = yint / pow10_u64[L - 15] + (uint64_t)up15;
    } else if (dist >= half_gap + 3) {
        digits = 17, r = L - 17;
        int up17 = round_div(yint, frac, exact, L - 17, &f17);
        if (up17 < 0)
            return NULL;
        q = yint / pow10_u64[L - 17] + (uint64_t)up17;
    } else {
        return NULL; /* on the edge: strtod decides */
    }
    int x = digits - 1 + r - k; /* value ~ q 10^(x - digits + 1) */
    if (q == pow10_u64[digits]) { /* rounded up to a power of ten */
        q = pow10_u64[digits - 1];
        x++;
    }
    return digits == 15 ? write_g(p, q, 15, x) : write_g(p, q, 17, x);
}

int imd_num_format_fast(char *buf, double value)
{
    uint64_t bits;
    memcpy(&bits, &value, sizeof bits);
    int bexp = (int)(bits >> 52 & 0x7FF);
    uint64_t m = bits & ((1ULL << 52) - 1);
    char *p = buf;
    if (bexp == 0x7FF)
        return 0; /* inf and nan: printf's words */
    if (bits >> 63)
        *p++ = '-';
    if (bexp == 0 && m == 0) {
        *p++ = '0';
        *p = '\0';
        return (int)(p - buf);
    }
    /* value = m 2^e = M 2^E with M's top bit set */
    int e = bexp ? bexp - 1075 : -1074;
    if (bexp)
        m |= 1ULL << 52;
    int lz = __builtin_clzll(m);
    uint64_t M = m << lz;
    int E = e - lz;
    /* y = value 10^k in [10^16, 10^18): 17 or 18 digits before the point */
    int k = 16 - imd_num_log10_pow2(E + 63);
    const uint64_t *T = imd_num_pow10[k - IMD_NUM_POW10_MIN];
    /* M T, 192 bits, = hi 2^64 + lo; y = M T 2^-(128 + t): its integer part is
     * hi >> (64 + t), the next 64 bits (frac, in units of 2^-64) hi >> t */
    u128 a = (u128)M * T[0], b = (u128)M * T[1];
    u128 hi = a + (b >> 64);
    uint64_t lo = (uint64_t)b;
    int t = -(E + imd_num_log2_pow10(k) - 127) - 128;
    if (t < 1 || t > 63)
        return 0;
    uint64_t yint = (uint64_t)(hi >> (64 + t)), frac = (uint64_t)(hi >> t);
    /* exact: y = yint + frac / 2^64.  Else the table's truncation (below one unit
     * of M T, 2^-t of frac's) and the bits below frac put y above that, by less
     * than 2 units of frac. */
    int exact = k >= 0 && k <= 55 && (hi & ((1ULL << t) - 1)) == 0 && lo == 0;
    if (k < 0 && e >= 0 && e <= 70 && k >= -19) {
        /* an integer of up to 124 bits: y = value / 10^-k exactly, where the
         * table's 10^k is not (integers that are multiples of ten would all go
         * to the fallback) */
        u128 X = (u128)m << e, rem = X % pow10_u64[-k] << 64;
        yint = (uint64_t)(X / pow10_u64[-k]);
        frac = (uint64_t)(rem / pow10_u64[-k]);
        exact = rem % pow10_u64[-k] == 0;
    }
    if ((!exact && frac >= UINT64_MAX - 2) || yint < pow10_u64[16] || yint >= pow10_u64[18])
        return 0;
    u128 half_gap = ((u128)T[0] << 64 | T[1]) >> (65 + t - lz);
    int below_power_of_two = bexp > 1 && m == 1ULL << 52;
    char *end = yint < pow10_u64[17]
                    ? finish(p, yint, frac, exact, 17, k, half_gap, below_power_of_two)
                    : finish(p, yint, frac, exact, 18, k, half_gap, below_power_of_two);
    return end ? (int)(end - buf) : 0;
}

int imd_num_format(char *buf, double value)
{
    int n = imd_num_format_fast(buf, value);
    return n ? n : imd_num_format_printf(buf, value);
}

/* ---- reading ---------------------------------------------------------------------------- */

static const double exact_pow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                       1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                       1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* w 10^q (w != 0) correctly rounded, by Eisel and Lemire's algorithm: 1 and
 * *out, or 0 where it cannot be sure or the result is subnormal or infinite. */
static int eisel_lemire(uint64_t w, long q, double *out)
{
    if (q < IMD_NUM_POW10_MIN || q > 308)
        return 0;
    int lz = __builtin_clzll(w);
    w <<= lz;
    const uint64_t *T = imd_num_pow10[q - IMD_NUM_POW10_MIN];
    u128 x = (u128)w * T[0];
    uint64_t xhi = (uint64_t)(x >> 64), xlo = (uint64_t)x;
    if ((xhi & 0x1FF) == 0x1FF && xlo + w < w) {
        /* the bits below might carry into the mantissa: the table's low half */
        u128 y = (u128)w * T[1];
        uint64_t yhi = (uint64_t)(y >> 64), ylo = (uint64_t)y;
        uint64_t mlo = xlo + yhi, mhi = xhi + (mlo < xlo);
        if ((mhi & 0x1FF) == 0x1FF && mlo == UINT64_MAX && ylo + w < w)
            return 0;
        xhi = mhi;
        xlo = mlo;
    }
    int upper = (int)(xhi >> 63);
    uint64_t mant = xhi >> (upper + 9); /* 54 bits: the mantissa and the rounding bit */
    int be = imd_num_log2_pow10((int)q) + 1086 + upper - lz;
    if (xlo == 0 && (xhi & 0x1FF) == 0 && (mant & 3) == 1)
        return 0; /* perhaps exactly half way: ties go to even, which this cannot see */
    mant += mant & 1;
    mant >>= 1;
    if (mant >> 53) {
        mant >>= 1;
        be++;
    }
    if (be <= 0 || be >= 0x7FF)
        return 0;
    uint64_t bits = (uint64_t)be << 52 | (mant & ((1ULL << 52) - 1));
    memcpy(out, &bits, sizeof bits);
    return 1;
}

/* The plain decimal s ([+-]digits[.digits][(e|E)[+-]digits], digits on at least
 * one side of the point) and nothing else: 1 and *value when read here, exactly;
 * 0 when it is one that strtod must read (more significant digits than 64 bits
 * hold, an exponent of more than 6 digits, a result the fast paths cannot be
 * sure of); -1 when s is not wholly a plain decimal. */
static int parse(const char *s, double *value)
{
    const char *p = s;
    int neg = 0, nd = 0, any = 0, exact = 1;
    if (*p == '-' || *p == '+')
        neg = *p++ == '-';
    uint64_t w = 0;
    long q = 0;
    for (; *p == '0'; p++)
        any = 1;
    for (; *p >= '0' && *p <= '9'; p++, any = 1) {
        if (nd < 19)
            w = w * 10 + (uint64_t)(*p - '0'), nd++;
        else if (*p != '0')
            exact = 0; /* more digits than 64 bits hold */
        else
            q++;
    }
    if (*p == '.') {
        p++;
        if (!nd)
            for (; *p == '0'; p++, any = 1)
                q--;
        for (; *p >= '0' && *p <= '9'; p++, any = 1) {
            if (nd < 19)
                w = w * 10 + (uint64_t)(*p - '0'), nd++, q--;
            else if (*p != '0')
                exact = 0;
        }
    }
    if (!any)
        return -1;
    if (*p == 'e' || *p == 'E') {
        p++;
        int eneg = 0, ne = 0;
        long ev = 0;
        if (*p == '-' || *p == '+')
            eneg = *p++ == '-';
        if (!(*p >= '0' && *p <= '9'))
            return -1;
        for (; *p >= '0' && *p <= '9'; p++) {
            if (++ne > 6)
                exact = 0;
            else
                ev = ev * 10 + (*p - '0');
        }
        q += eneg ? -ev : ev;
    }
    if (*p)
        return -1; /* a cell is a number and nothing else */
    if (!exact)
        return 0;
    double v;
    if (w == 0) {
        v = 0;
    } else if (w <= 1ULL << 53 && q >= -22 && q <= 22) {
        /* Clinger: both exact, so one correctly rounded operation */
        v = q < 0 ? (double)w / exact_pow10[-q] : (double)w * exact_pow10[q];
    } else if (!eisel_lemire(w, q, &v)) {
        return 0;
    }
    *value = neg ? -v : v;
    return 1;
}

int imd_num_parse_fast(const char *s, double *value)
{
    return parse(s, value) > 0;
}

double imd_num_strtod(const char *s, char **end)
{
    double v;
    if (parse(s, &v) <= 0)
        return strtod(s, end);
    if (end)
        *end = (char *)(uintptr_t)(s + strlen(s));
    return v;
}

imd_num_cause imd_num_read(const char *s, double *value)
{
    double v;
    int r = parse(s, &v);
    if (r == 0) /* a plain decimal all the same: strtod reads the same text, in the C locale */
        v = strtod(s, NULL);
    if (r >= 0) {
        if (!isfinite(v))
            return IMD_NUM_NOT_FINITE; /* 1e999 */
        *value = v;
        return IMD_NUM_OK;
    }
    /* not a plain decimal: say why */
    const char *p = s + (*s == '-' || *s == '+');
    if (p[0] == '0' && (p[1] == 'x' || p[1] == 'X'))
        return IMD_NUM_HEX; /* 0x10, 0x1p-3: strtod's, not the format's */
    char *end;
    v = strtod(s, &end);
    if (end != s && !*end && !isfinite(v))
        return IMD_NUM_NOT_FINITE; /* inf, nan, infinity, nan(...) */
    return IMD_NUM_NOT_NUMBER;
}

imd_num_cause imd_num_read_span(const char *s, size_t len, double *value)
{
    char *copy = malloc(len + 1);
    if (!copy)
        return IMD_NUM_NOT_NUMBER;
    memcpy(copy, s, len);
    copy[len] = '\0';
    imd_num_cause cause = imd_num_read(copy, value);
    free(copy);
    return cause;
}

const char *imd_num_cause_text(imd_num_cause cause)
{
    switch (cause) {
    case IMD_NUM_OK: break;
    case IMD_NUM_HEX: return "is hex, not a decimal number";
    case IMD_NUM_NOT_FINITE: return "is not a finite number";
    case IMD_NUM_NOT_NUMBER: return "is not a number";
    }
    return "is a number";
}
