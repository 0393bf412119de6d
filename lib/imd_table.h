/* imd_table: a whole stream in memory, for the tools that need every sample
 * at once (a Fourier transform does).  The cells are kept as read, and each
 * numeric cell as the number it was read as (it is read once: checked,
 * handed to the tool and passed through from that double), so that columns
 * a tool does not change pass through (the same numbers, in the strict form;
 * text to the byte). */
#ifndef IMD_TABLE_H
#define IMD_TABLE_H

#include <stddef.h>

#include "imd_stream.h"

typedef struct imd_table {
    imd_in in;       /* the provenance, metadata and header, still held */
    size_t nrows;
    char *arena;     /* every cell, NUL-terminated */
    size_t arena_len, arena_cap;
    size_t *cell;    /* nrows * in.ncols offsets into arena */
    double *num;     /* nrows * in.ncols: a numeric column's cells as numbers (NAN: blank),
                        a text column's NAN; 8 bytes a cell (docs/performance.md) */
    long *line;      /* the line each row starts on */
    size_t cap_cells, cap_nums, cap_lines;
} imd_table;

/* The stream whole.  Every cell of a column whose name carries a unit (a '_':
 * every column but flags) is blank or a finite number, or IMD_EINPUT names its
 * line and column (imd_in_double's message), whether the tool uses it or not. */
imd_status imd_table_read(imd_table *t, const char *path, imd_err *err);
void imd_table_free(imd_table *t);

const char *imd_table_cell(const imd_table *t, size_t row, size_t col);

/* A numeric column's cell as read (NAN: blank); a text column's is NAN. */
double imd_table_number(const imd_table *t, size_t row, size_t col);

/* Free the cells, text and numbers, once the numbers have been taken (the
 * header, metadata and line numbers stay); imd_table_cell, imd_table_number
 * and imd_table_numbers may not be called after. */
void imd_table_drop_cells(imd_table *t);

/* A column as numbers: empty cells are NAN and counted in *missing.  A numeric
 * column's are the numbers imd_table_read kept; a text column's cells are read
 * here, and one that is not a finite number is IMD_EINPUT naming the line. */
imd_status imd_table_numbers(const imd_table *t, size_t col, double *out, size_t *missing,
                             imd_err *err);

/* The time column t_s: present, every cell a number, strictly increasing,
 * uniformly spaced to within 1e-6 of a step (and the rounding of decimal
 * times far from 0: 1e9 + 0.1 k s).  *rate is 1 / step (or the
 * stream's "#@ rate_hz" when it agrees).  Times that are not uniform are
 * refused at the row where the step breaks against the median step (rows
 * missing, or a step of another length), else at the first row off the line. */
imd_status imd_table_times(const imd_table *t, double *times, double *rate, imd_err *err);

#endif
