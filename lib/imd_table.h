/* imd_table: a whole stream in memory, for the tools that need every sample
 * at once (a Fourier transform does).  A numeric column's cells are kept as
 * the numbers they were read as (each read once: checked, handed to the tool
 * and passed through from that double), a text column's (flags) as read, so
 * that columns a tool does not change pass through (the same numbers, in the
 * strict form; text to the byte).  A numeric cell's text is not kept. */
#ifndef IMD_TABLE_H
#define IMD_TABLE_H

#include <stddef.h>

#include "imd_stream.h"

typedef struct imd_table {
    imd_in in;       /* the provenance, metadata and header, still held */
    size_t nrows;
    size_t ntext, nnum; /* the text columns (imd_col_is_text) and the numeric ones */
    unsigned char *text; /* in.ncols: 1 for a text column */
    size_t *slot;    /* in.ncols: a column's place in a row of its kind's (cell or num) */
    char *arena;     /* the text columns' cells, NUL-terminated */
    size_t arena_len, arena_cap;
    size_t *cell;    /* nrows * ntext offsets into arena */
    double *num;     /* nrows * nnum: the numeric columns' cells as numbers (NAN: blank);
                        8 bytes a cell, their text dropped (docs/performance.md) */
    long *line;      /* the line each row starts on */
    size_t cap_cells, cap_nums, cap_lines;
} imd_table;

/* The stream whole.  Every cell of a column whose name carries a unit (a '_':
 * every column but flags) is blank or a finite number, or IMD_EINPUT names its
 * line and column (imd_in_double's message), whether the tool uses it or not. */
imd_status imd_table_read(imd_table *t, const char *path, imd_err *err);
void imd_table_free(imd_table *t);

/* A text column's cell as read; a numeric column's text is not kept: NULL. */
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
