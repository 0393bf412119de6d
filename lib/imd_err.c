#include "imd_err.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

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
