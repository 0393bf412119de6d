/* The growable string: growth, printf of any length, the limit, the sticky failure. */
#include "imd_buf.h"
#include "imd_test.h"

static void test_grow(void)
{
    imd_buf b = {0};
    CHECK_STR(imd_buf_str(&b), ""); /* a zeroed buffer is empty */
    CHECK_INT(imd_buf_sep(&b, ", "), 0);
    CHECK_INT(b.len, 0); /* no separator before the first item */
    for (int i = 0; i < 10000; i++) {
        imd_buf_sep(&b, " ");
        imd_buf_printf(&b, "%d", i);
    }
    CHECK_INT(b.failed, 0);
    CHECK_INT(strlen(imd_buf_str(&b)), b.len);
    CHECK(strncmp(imd_buf_str(&b), "0 1 2 3", 7) == 0);
    CHECK_STR(imd_buf_str(&b) + b.len - 9, "9998 9999");
    /* one printf much longer than the buffer: printed again after growing */
    imd_buf_reset(&b);
    char big[5000];
    memset(big, 'y', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    CHECK_INT(imd_buf_printf(&b, "<%s|%s>", big, big), 0);
    CHECK_INT(b.len, 2 * (sizeof big - 1) + 3);
    CHECK(b.s[0] == '<' && b.s[b.len - 1] == '>' && b.s[sizeof big] == '|');
    CHECK_INT(imd_buf_putc(&b, '!'), 0);
    CHECK_INT(imd_buf_add(&b, "ab\0cd", 5), 0); /* bytes, NUL included */
    CHECK_INT(b.len, 2 * (sizeof big - 1) + 9);
    CHECK_INT(imd_buf_check(&b, "the list", NULL), IMD_OK);
    char *s = imd_buf_take(&b);
    CHECK(s && s[0] == '<' && strlen(s) == 2 * (sizeof big - 1) + 6);
    CHECK(b.s == NULL && b.len == 0);
    free(s);
    s = imd_buf_take(&b); /* an empty buffer gives "" */
    CHECK_STR(s, "");
    free(s);
    imd_buf_free(&b);
}

static void test_limit(void)
{
    imd_buf b;
    imd_buf_init(&b, 10);
    CHECK_INT(imd_buf_puts(&b, "0123456789"), 0); /* exactly the limit */
    CHECK_INT(imd_buf_putc(&b, 'x'), -1);
    CHECK_INT(b.failed, IMD_BUF_TOO_LONG);
    CHECK_STR(imd_buf_str(&b), "0123456789"); /* what fitted, never a part of an append */
    CHECK_INT(imd_buf_puts(&b, ""), -1);      /* sticky */
    CHECK_INT(imd_buf_sep(&b, " "), -1);
    imd_err err = {0};
    CHECK_INT(imd_buf_check(&b, "header row", &err), IMD_EINPUT);
    CHECK_STR(err.msg, "header row: longer than 10 bytes");
    CHECK_INT(imd_buf_check(&b, "header row", NULL), IMD_EINPUT); /* err may be NULL */
    CHECK(imd_buf_take(&b) == NULL); /* a failed text is not handed over as if whole */
    CHECK_INT(b.max, 10);
    imd_buf_reset(&b);
    CHECK_INT(imd_buf_printf(&b, "%s", "0123456789x"), -1); /* printf past the limit */
    CHECK_STR(imd_buf_str(&b), "");
    imd_buf_reset(&b);
    CHECK_INT(b.failed, 0);
    CHECK_INT(imd_buf_printf(&b, "%d", 42), 0);
    CHECK_STR(imd_buf_str(&b), "42");
    imd_buf_free(&b);
}

int main(void)
{
    test_grow();
    test_limit();
    return TEST_REPORT();
}
