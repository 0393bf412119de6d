#include "imd_err.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static int is_control(unsigned char c)
{
    return c < 0x20 || c == 0x7f;
}

static void one_line(char *s)
{
    for (; *s; s++)
        if (is_control((unsigned char)*s))
            *s = '?';
}

const char *imd_err_quote(char *buf, size_t size, const char *text)
{
    if (!size)
        return buf;
    size_t n = strlen(text), take = n, at = 0;
    int cut = 0;
    if (n > IMD_QUOTE_MAX) { /* cut where a character starts: not in a UTF-8 sequence */
        take = IMD_QUOTE_MAX;
        cut = 1;
        while (take > 0 && ((unsigned char)text[take] & 0xC0) == 0x80)
            take--;
    }
    for (size_t i = 0; i < take; i++) {
        unsigned char c = (unsigned char)text[i];
        char esc[5] = {(char)c, 0};
        if (is_control(c)) {
            if (c == '\n' || c == '\r' || c == '\t')
                snprintf(esc, sizeof esc, "\\%c", c == '\n' ? 'n' : c == '\r' ? 'r' : 't');
            else
                snprintf(esc, sizeof esc, "\\x%02X", c);
        }
        size_t len = strlen(esc);
        if (at + len + 4 > size) { /* (not with IMD_QUOTE_BUF bytes) room for "..." */
            cut = 1;
            break;
        }
        memcpy(buf + at, esc, len);
        at += len;
    }
    if (cut && at + 4 <= size) {
        memcpy(buf + at, "...", 3);
        at += 3;
    }
    buf[at] = '\0';
    return buf;
}

imd_status imd_err_set(imd_err *err, imd_status status, const char *file, long line,
                       const char *fmt, ...)
{
    if (err) {
        err->status = status;
        err->line = line;
        snprintf(err->file, sizeof err->file, "%s", file ? file : "");
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        one_line(err->file);
        one_line(err->msg);
    }
    return status;
}

const char *imd_err_format(const imd_err *err, char *buf, size_t size)
{
    if (err->file[0] && err->line > 0)
        snprintf(buf, size, "%s:%ld: %s", err->file, err->line, err->msg);
    else if (err->file[0])
        snprintf(buf, size, "%s: %s", err->file, err->msg);
    else
        snprintf(buf, size, "%s", err->msg);
    return buf;
}

int imd_exit_code(imd_status status)
{
    switch (status) {
    case IMD_OK: return IMD_EXIT_OK;
    case IMD_EUSAGE: return IMD_EXIT_USAGE;
    case IMD_EINPUT: return IMD_EXIT_INPUT;
    case IMD_EIO:
    case IMD_ENOMEM: return IMD_EXIT_IO;
    }
    return IMD_EXIT_IO;
}
