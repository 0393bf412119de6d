/* imd_stream: the one stream convention of every imudrop tool (docs/formats.md).
 *
 *   # provenance lines, copied in order; each tool appends one history line
 *   #@ key value          metadata (a later line with the same key wins)
 *   t_s,p_code,...,flags  one header row; every column name carries its unit
 *   0,2085,...,           data rows, C locale, numbers that round-trip
 *
 * Reading is lenient (CR LF, blank lines, spaces around cells, quoted cells);
 * writing is strict (LF, no padding, quotes only where CSV needs them).  The
 * CSV part goes through libcsv; the '#' lines are routed here. */
#ifndef IMD_STREAM_H
#define IMD_STREAM_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "imd_err.h"

/* ---- writing ---------------------------------------------------------------------------- */

typedef struct imd_out {
    FILE *fp;
    char name[256]; /* for messages */
    char *buf;
    size_t len, cap;
    int fields_in_row;
    int failed; /* a write failed; reported by imd_out_flush */
    int oom;    /* ... because memory ran out */
    imd_err refused; /* a stream the format forbids (a repeated column name): status set,
                        nothing more is written, imd_out_flush reports it */
    /* imd_out_time's last value, so that the next frame's time is one addition */
    uint64_t time_k, time_whole, time_frac, time_step, time_scale;
    double time_rate;
    /* imd_out_codes' text of the codes 0..4095 (the digits in a word, their count), made
     * once a stream has written enough codes to pay for it */
    uint32_t *code_word;
    unsigned char *code_len;
    uint64_t codes_written;
} imd_out;

imd_status imd_out_init(imd_out *out, FILE *fp, const char *name, imd_err *err);
void imd_out_free(imd_out *out);

/* A whole line, verbatim, and a newline. */
void imd_out_line(imd_out *out, const char *text);
/* "#@ key value" */
void imd_out_meta(imd_out *out, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* "# TOOL VERSION | ARGS | SUMMARY": the one history line a tool appends. */
void imd_out_history(imd_out *out, const char *tool, const char *version, const char *args,
                     const char *summary);
/* The header row.  Writing is strict: an empty or repeated name is refused
 * (out->refused, IMD_EINPUT: the names come from the input or options) and
 * nothing of the stream is written after. */
void imd_out_header(imd_out *out, const char *const *names, size_t n);

void imd_out_int(imd_out *out, long value);
/* n cells of non-negative codes, each as imd_out_int writes it; a negative code is
 * a missing (empty) cell.  decode's hot path: one buffer check a row, no
 * branch on the number of digits. */
void imd_out_codes(imd_out *out, const int *codes, size_t n);
/* A decimal that reads back to the same double (imd_format_double); a
 * non-finite value is written as an empty (missing) cell.  A number passed
 * through is written so, from the double read, never copied: 0.40000000000000002
 * is written 0.4. */
void imd_out_double(imd_out *out, double value);
void imd_out_missing(imd_out *out);
void imd_out_text(imd_out *out, const char *text);
/* A column without a unit (no '_' in its name: flags) holds text (docs/formats.md):
 * its cells pass through as they are. */
int imd_col_is_text(const char *name);
void imd_out_end_row(imd_out *out);

/* Write what is buffered; IMD_EIO if anything failed on the way (IMD_ENOMEM
 * when memory ran out), or the refusal of a header. */
imd_status imd_out_flush(imd_out *out, imd_err *err);

/* A file a tool will write after its work (a picture, FFTW's wisdom),
 * checked before any input is read: IMD_EIO naming `what` when it is a
 * directory or not a regular file (/dev/full), or when it is missing and
 * its directory is missing or cannot be written. */
imd_status imd_writable(const char *path, const char *what, imd_err *err);
/* The same for a small file written at the end that may be a device or a pipe (kin's --ic
 * /dev/stderr): refused when it is a directory, or missing with its directory missing or
 * not writable. */
imd_status imd_writable_any(const char *path, const char *what, imd_err *err);

/* "%.15g" when that reads back as `value`, else "%.17g"; returns the length. */
int imd_format_double(char *buf, size_t size, double value);

/* ---- reading ---------------------------------------------------------------------------- */

/* Limits of what is read as a stream (docs/formats.md).  A line (or a row
 * spanning lines in quotes) holds at most IMD_STREAM_LINE_MAX bytes: a
 * command line is shorter (Linux's ARG_MAX is 2 MiB), so every history
 * line a tool writes reads back.  The leading '#' lines hold at most
 * IMD_STREAM_PROVENANCE_MAX bytes in all.  Past either, the input is
 * refused at once, without reading on. */
#define IMD_STREAM_LINE_MAX (4 << 20)
#define IMD_STREAM_PROVENANCE_MAX (16 << 20)

typedef struct imd_meta {
    char *key;
    char *value;
    long line; /* the line it is on */
} imd_meta;

typedef struct imd_in {
    FILE *fp;
    int own_fp;
    char name[256];
    long line; /* lines read so far */
    char **comments; /* every leading '#' line, verbatim, in order */
    size_t ncomments;
    imd_meta *meta; /* the "#@" lines, parsed */
    size_t nmeta;
    char **cols; /* header row */
    size_t ncols;
    char **fields; /* the current row: ncols C strings, valid until the next call */
    size_t nfields;
    long row_line; /* the line the current row starts on */
    /* private */
    void *priv;
} imd_in;

/* Open a stream (path NULL or "-" for stdin) and read its '#' lines and header. */
imd_status imd_in_open(imd_in *in, const char *path, imd_err *err);
/* The same on a stream the caller opened (and closes, after imd_in_close). */
imd_status imd_in_open_file(imd_in *in, FILE *fp, const char *name, imd_err *err);
void imd_in_close(imd_in *in);

/* Next data row: 1 when a row is ready, 0 at the end, -1 on error (err filled). */
int imd_in_row(imd_in *in, imd_err *err);

/* A name that appears twice among names[0..n) (n log n), or NULL; *oom set
 * when the check ran out of memory. */
const char *imd_names_repeated(const char *const *names, size_t n, int *oom);

/* Column index of `name`, or -1. */
int imd_in_col(const imd_in *in, const char *name);
/* Value of the last "#@ key" line, or NULL. */
const char *imd_in_meta(const imd_in *in, const char *key);
/* The last "#@ key" line's value as a number: *line is its line (0, *value NAN, when there is
 * none).  A value that is not exactly one finite number ("-8.114 m", "abc") is IMD_EINPUT
 * naming that line. */
imd_status imd_in_meta_double(const imd_in *in, const char *key, double *value, long *line,
                              imd_err *err);

/* A cell's text s, of column `col` on line `line` of `file`, as a number: the one
 * place where a cell is taken as numeric.  An empty cell is missing (*missing = 1,
 * *value = NAN); anything else that is not a plain decimal of finite value
 * (imd_num_read: not hex, not "inf") is an IMD_EINPUT error naming the file,
 * the line, the column and the cause, the cell quoted by imd_err_quote. */
imd_status imd_cell_double(const char *s, const char *file, long line, const char *col,
                           double *value, int *missing, imd_err *err);

/* Cell `col` of the current row as a number (imd_cell_double). */
imd_status imd_in_double(const imd_in *in, size_t col, double *value, int *missing,
                         imd_err *err);

/* Cell `col` of the current row as a raw code (calib and encode read codes by it):
 * 1 and *code when it is a code 0-4095 in decimal digits (leading zeros, and a
 * fraction of zeros, allowed: 02048, 2048.000), 0 when empty; else IMD_EINPUT via
 * err and -1: "0x60C", "1.548e3", "2048.5", "-1", "+1" and "4096" are not codes,
 * "abc" and "inf" not numbers (imd_cell_double's causes). */
int imd_code_cell(const imd_in *in, int col, int *code, imd_err *err);

/* Times must increase from row to row: the current row's cell `col` (t_s)
 * against *previous (kept up to date; *have 0 before the first row).  An
 * empty, non-numeric, repeated or decreasing time is IMD_EINPUT with its line. */
imd_status imd_in_time_order(const imd_in *in, int col, double *previous, int *have,
                             imd_err *err);

/* Copy every provenance and metadata line of `in` to `out`, in order. */
void imd_out_provenance(imd_out *out, const imd_in *in);


/* t = k / rate_hz, as a decimal that reads back to the double
 * k / rate_hz.  Rates whose period is a finite decimal (10 Hz, 20 Hz, 8 Hz...)
 * take an exact integer path: the exact decimal and the division round to the
 * same double. */
void imd_out_time(imd_out *out, uint64_t k, double rate_hz);

#endif
