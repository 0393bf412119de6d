/* "err may be NULL" (imd_err.h), for every library function that takes one:
 * each is given a bad input and NULL, and must return its status (thirteen
 * sites read err->status after a failed call; imd_table_read of a truncated
 * stream with NULL was a segfault). */
#include <stdlib.h>

#include "imd_calib.h"
#include "imd_curve.h"
#include "imd_decode.h"
#include "imd_kin.h"
#include "imd_model.h"
#include "imd_synth.h"
#include "imd_table.h"
#include "imd_test.h"

#define BAD IMD_SOURCE_DIR "/tests/data/bad/"

static void test_readers(void)
{
    imd_table t;
    CHECK_INT(imd_table_read(&t, BAD "truncated.csv", NULL), IMD_EINPUT);
    CHECK_INT(imd_table_read(&t, BAD "duplicate.csv", NULL), IMD_OK); /* order is checked later */
    CHECK_INT(imd_table_times(&t, (double[64]){0}, &(double){0}, NULL), IMD_EINPUT);
    imd_table_free(&t);
    imd_in in;
    CHECK_INT(imd_in_open(&in, BAD "binary.csv", NULL), IMD_EINPUT);
    CHECK_INT(imd_in_open(&in, BAD "empty.csv", NULL), IMD_EINPUT);
    CHECK_INT(imd_in_open(&in, BAD "nonexistent.csv", NULL), IMD_EIO);
    CHECK_INT(imd_in_open(&in, BAD "truncated.csv", NULL), IMD_OK);
    int r;
    while ((r = imd_in_row(&in, NULL)) > 0)
        ;
    CHECK_INT(r, -1);
    imd_in_close(&in);

    const char *not_ini = IMD_SOURCE_DIR "/tests/data/bad-layout.ini";
    imd_layout L;
    CHECK_INT(imd_layout_read(&L, not_ini, NULL), IMD_EINPUT);
    imd_calib_set set;
    CHECK_INT(imd_calib_read(&set, not_ini, NULL), IMD_EINPUT);
    imd_curve curve;
    CHECK_INT(imd_curve_read(&curve, BAD "truncated.csv", NULL), IMD_EINPUT);
    imd_kin_config kin;
    CHECK_INT(imd_kin_config_read(&kin, not_ini, NULL), IMD_EINPUT);
    imd_synth_config syn;
    CHECK_INT(imd_synth_config_read(&syn, not_ini, NULL), IMD_EINPUT);
    imd_model model;
    CHECK_INT(imd_model_read(&model, not_ini, NULL), IMD_EINPUT);
    imd_model_free(&model);
    CHECK_INT(imd_model_read(&model, IMD_SOURCE_DIR "/tests/data/tiny.lst", NULL), IMD_EINPUT);
    imd_model_free(&model);
    imd_sim_ic ic;
    CHECK_INT(imd_sim_ic_read(&ic, not_ini, NULL), IMD_EINPUT);
    imd_canopy_table canopy;
    CHECK_INT(imd_canopy_read(&canopy, BAD "truncated.csv", NULL), IMD_EINPUT);
    CHECK_INT(imd_model_read(&model, IMD_SOURCE_DIR "/drops/models/baseline.ini", NULL), IMD_OK);
    CHECK_INT(imd_model_set(&model, "nosuch.key=1", NULL), IMD_EUSAGE);
    CHECK_INT(imd_model_set(&model, "run.integrator=wobble", NULL), IMD_EUSAGE);
    imd_model_free(&model);
}

static void test_calib(void)
{
    imd_calib_set set;
    imd_err err = {0};
    CHECK_INT(imd_calib_read(&set, IMD_SOURCE_DIR "/tests/data/tinyset/tiny-set.ini", &err),
              IMD_OK);
    double volts;
    long n;
    CHECK_INT(imd_calib_mean_volts(&set, BAD "truncated.csv", "p", &volts, &n, NULL), IMD_EINPUT);
    imd_in in;
    CHECK_INT(imd_in_open(&in, BAD "truncated.csv", &err), IMD_OK);
    imd_channel_map map;
    CHECK_INT(imd_channel_map_read(&in, &map, &err), IMD_OK);
    char *buf = NULL;
    size_t len;
    FILE *fp = open_memstream(&buf, &len);
    imd_out out;
    imd_out_init(&out, fp, "memory", NULL);
    imd_calib_stats stats = {0};
    CHECK_INT(imd_calib_stream(&set, &map, &in, &out, IMD_DIRECTION_TURNS, &stats, NULL),
              IMD_EINPUT);
    imd_out_free(&out);
    fclose(fp);
    free(buf);
    imd_in_close(&in);
    imd_calib_free(&set);
}

static void test_decode(void)
{
    imd_layout L;
    imd_err err = {0};
    CHECK_INT(imd_layout_read(&L, IMD_SOURCE_DIR "/tests/data/tiny-layout.ini", &err), IMD_OK);
    FILE *fp = fopen(IMD_SOURCE_DIR "/tests/data/not-a-listing.txt", "rb");
    imd_decode dec;
    CHECK_INT(imd_decode_read(&dec, &L, 1, fp, "x", NULL), IMD_EINPUT);
    imd_decode_free(&dec);
    fclose(fp);
}

/* imd_err_quote: input text quoted into a message keeps it one line and short */
static void test_quote(void)
{
    char buf[IMD_QUOTE_BUF];
    CHECK_STR(imd_err_quote(buf, sizeof buf, "plain 1.5"), "plain 1.5");
    CHECK_STR(IMD_QUOTE("3\n"), "3\\n");
    CHECK_STR(IMD_QUOTE("a\r\tb\x01\x1f\x7f"), "a\\r\\tb\\x01\\x1F\\x7F");
    CHECK_STR(IMD_QUOTE("caf\xc3\xa9"), "caf\xc3\xa9"); /* UTF-8 as it is */
    char longer[200];
    memset(longer, 'x', sizeof longer - 1);
    longer[sizeof longer - 1] = '\0';
    const char *q = IMD_QUOTE(longer);
    CHECK_INT(strlen(q), IMD_QUOTE_MAX + 3);
    CHECK(strcmp(q + IMD_QUOTE_MAX, "...") == 0);
    memset(longer, '\n', sizeof longer - 1); /* the longest: every byte escaped */
    CHECK_INT(strlen(IMD_QUOTE(longer)), 2 * IMD_QUOTE_MAX + 3);
    memset(longer, 1, sizeof longer - 1);
    CHECK_INT(strlen(IMD_QUOTE(longer)), 4 * IMD_QUOTE_MAX + 3);
    memset(longer, 'x', sizeof longer - 1);
    memcpy(longer + IMD_QUOTE_MAX - 1, "\xc3\xa9", 2); /* a character across the cut: left out */
    q = IMD_QUOTE(longer);
    CHECK_INT(strlen(q), IMD_QUOTE_MAX - 1 + 3);
    CHECK(strcmp(q + IMD_QUOTE_MAX - 1, "...") == 0);
    CHECK_STR(imd_err_quote(buf, 6, "abcdefgh"), "ab..."); /* a small buffer: cut, marked */
    /* what no call site quoted is made one line all the same */
    imd_err err = {0};
    imd_err_set(&err, IMD_EINPUT, "a\nb.csv", 3, "'%s' is not %s", "x\ny", "z\r");
    CHECK_STR(err.file, "a?b.csv");
    CHECK_STR(err.msg, "'x?y' is not z?");
}

int main(void)
{
    test_quote();
    test_readers();
    test_calib();
    test_decode();
    return TEST_REPORT();
}
