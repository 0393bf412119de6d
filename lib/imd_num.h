/* imd_num: the number text of the streams, fast and exact (docs/formats.md:
 * "numbers that round-trip").
 *
 * Writing: imd_num_format writes the bytes of "%.15g" when they read back to
 * the same double, else those of "%.17g", byte for byte what printf writes,
 * without printf: the value times a power of ten from a table of 128-bit
 * mantissas, correctly rounded to 15 and 17 digits, and the round trip of the
 * 15 decided against the double's rounding interval.  Where the table's
 * truncation leaves a decision in doubt (ties, a 15-digit decimal on the
 * interval's edge), it falls back to snprintf and strtod, which define it.
 *
 * Reading: imd_num_read takes a plain decimal and nothing else (no hex, no
 * "inf" or "nan", no leading space: strtod's extensions are not the format's),
 * exactly: one of at most 19 significant digits is read by Clinger's fast path
 * (an exact double times an exact power of ten) or Eisel and Lemire's (the
 * same table; Lemire 2021, "Number parsing at a gigabyte per second"); a
 * longer one, and the rare case the second cannot be sure of, goes to strtod.
 * imd_num_strtod is strtod itself, by the same paths where they apply. */
#ifndef IMD_NUM_H
#define IMD_NUM_H

#include <stddef.h>

/* The table: 10^q for q in this range (the reader needs -342..308, the
 * formatter -292..340: subnormals). */
#define IMD_NUM_POW10_MIN (-342)
#define IMD_NUM_POW10_MAX 340

/* the buffer of imd_num_format: its longest result (24 bytes and the NUL)
 * and room for its fixed-size moves */
#define IMD_NUM_BUF 48

/* floor(n a / 2^s) for a, s > 0, without shifting a negative number */
static inline int imd_num_floor_scaled(int n, int a, int s)
{
    return n >= 0 ? (n * a) >> s : -((-n * a + (1 << s) - 1) >> s);
}

/* floor(log2(10^q)) for |q| <= 642 (217706 / 2^16 ~ log2(10); checked by the
 * table's generator and tests/test_num.c) */
static inline int imd_num_log2_pow10(int q)
{
    return imd_num_floor_scaled(q, 217706, 16);
}

/* floor(log10(2^n)) for |n| <= 1650 (78913 / 2^18 ~ log10(2); tests/test_num.c) */
static inline int imd_num_log10_pow2(int n)
{
    return imd_num_floor_scaled(n, 78913, 18);
}

/* "%.15g" of value when that reads back as value, else "%.17g", into buf
 * (IMD_NUM_BUF bytes); returns the length. */
int imd_num_format(char *buf, double value);

/* The same by snprintf and strtod: the definition, and the fallback. */
int imd_num_format_printf(char *buf, double value);

/* The fast path alone: the length, or 0 where it cannot be sure (then buf
 * holds nothing). */
int imd_num_format_fast(char *buf, double value);

/* Why a cell is not a number, for the message that refuses it. */
typedef enum imd_num_cause {
    IMD_NUM_OK = 0,
    IMD_NUM_NOT_NUMBER, /* "abc", "", " 1", "1,5", ".", "1e" */
    IMD_NUM_HEX,        /* "0x10", "0x1p-3": strtod reads them; the format does not */
    IMD_NUM_NOT_FINITE  /* "inf", "nan", "1e999" */
} imd_num_cause;

/* The number text s of a stream's cell: IMD_NUM_OK and *value when s is wholly
 * a plain decimal, [+-]digits[.digits][(e|E)[+-]digits] with digits on at least
 * one side of the point ("+1", ".5" and "5." included), of finite value (one
 * below the smallest double reads as 0 or a subnormal, as strtod rounds it);
 * else the cause, and *value untouched. */
imd_num_cause imd_num_read(const char *s, double *value);

/* imd_num_read of the len bytes at s (a number within a longer text: an option's
 * NAME=VALUE, LEN:STEP); IMD_NUM_NOT_NUMBER as well when out of memory (a copy is read). */
imd_num_cause imd_num_read_span(const char *s, size_t len, double *value);

/* The cause in words, to follow the quoted cell: "is not a number", ... */
const char *imd_num_cause_text(imd_num_cause cause);

/* strtod(s, end), the same result and end, faster on plain decimals. */
double imd_num_strtod(const char *s, char **end);

/* The fast path alone: 1 and *value when s is wholly a plain decimal
 * ([+-]digits[.digits][(e|E)[+-]digits]) read exactly; 0 when strtod must. */
int imd_num_parse_fast(const char *s, double *value);

#endif
