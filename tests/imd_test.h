/* A tiny test harness in the manner of redis' testhelp.h: each CHECK counts,
 * a failure prints where and what, and the program ends with
 * "N passed, N failed" and a non-zero status when anything failed. */
#ifndef IMD_TEST_H
#define IMD_TEST_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int imd_test_passed, imd_test_failed;

/* a and b the same to the bit (a NaN the same as the same NaN): the tests' comparisons of
 * results that must not move at all */
static inline int imd_test_same_bits(double a, double b)
{
    uint64_t x, y;
    memcpy(&x, &a, sizeof x);
    memcpy(&y, &b, sizeof y);
    return x == y;
}

#define CHECK(cond)                                                                            \
    do {                                                                                       \
        if (cond) {                                                                            \
            imd_test_passed++;                                                                 \
        } else {                                                                               \
            imd_test_failed++;                                                                 \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);           \
        }                                                                                      \
    } while (0)

#define CHECK_INT(got, want)                                                                   \
    do {                                                                                       \
        long long g_ = (long long)(got), w_ = (long long)(want);                               \
        if (g_ == w_) {                                                                        \
            imd_test_passed++;                                                                 \
        } else {                                                                               \
            imd_test_failed++;                                                                 \
            fprintf(stderr, "%s:%d: %s is %lld, want %lld\n", __FILE__, __LINE__, #got, g_,    \
                    w_);                                                                       \
        }                                                                                      \
    } while (0)

#define CHECK_STR(got, want)                                                                   \
    do {                                                                                       \
        const char *g_ = (got), *w_ = (want);                                                  \
        if (g_ && w_ && strcmp(g_, w_) == 0) {                                                 \
            imd_test_passed++;                                                                 \
        } else {                                                                               \
            imd_test_failed++;                                                                 \
            fprintf(stderr, "%s:%d: %s is \"%s\", want \"%s\"\n", __FILE__, __LINE__, #got,    \
                    g_ ? g_ : "(null)", w_ ? w_ : "(null)");                                   \
        }                                                                                      \
    } while (0)

#define CHECK_NEAR(got, want, tol)                                                             \
    do {                                                                                       \
        double g_ = (got), w_ = (want);                                                        \
        if (fabs(g_ - w_) <= (tol)) {                                                          \
            imd_test_passed++;                                                                 \
        } else {                                                                               \
            imd_test_failed++;                                                                 \
            fprintf(stderr, "%s:%d: %s is %.17g, want %.17g +- %g\n", __FILE__, __LINE__,      \
                    #got, g_, w_, (double)(tol));                                              \
        }                                                                                      \
    } while (0)

/* Write `text` to a file named `name` in the test's working folder (CTest's:
 * the build tree's tests/, so that two builds tested at once, the sanitizers'
 * beside the plain one, never write the same file); returns its path, valid
 * until the next call. */
static inline const char *imd_test_file(const char *name, const char *text)
{
    static char path[512];
    snprintf(path, sizeof path, "./%s", name);
    FILE *fp = fopen(path, "wb");
    if (fp) {
        fputs(text, fp);
        fclose(fp);
    }
    return path;
}

#define TEST_REPORT()                                                                          \
    (printf("%s: %d passed, %d failed\n", __FILE__, imd_test_passed, imd_test_failed),         \
     imd_test_failed ? 1 : 0)

#endif
