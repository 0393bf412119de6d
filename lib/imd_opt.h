/* imd_opt: one option table per tool, from which the parser, --help and the
 * man page are all generated (so they cannot disagree).
 *
 * Every tool also accepts --help (-h), --version and --man (the man page in
 * roff, which the build installs as TOOL.1). */
#ifndef IMD_OPT_H
#define IMD_OPT_H

#include <stdio.h>

#include "imd_err.h"

#define IMD_OPT_MAX 32
#define IMD_OPERAND_MAX 8

typedef struct imd_opt {
    const char *name;  /* long name, without the dashes */
    char letter;       /* short letter, 0 for none */
    const char *arg;   /* metavariable of the value; NULL for a flag */
    const char *deflt; /* default shown in the help, NULL for none */
    const char *help;  /* one sentence */
} imd_opt;

typedef struct imd_tool_doc {
    const char *name;
    const char *version;
    const char *purpose;     /* the NAME line: "tool - purpose" */
    const char *synopsis;    /* after the tool name: "[OPTION]... [LISTING]" */
    const char *description; /* paragraphs separated by blank lines; the first one is in --help */
    const char *exit_status; /* one "CODE text" per line */
    const char *examples;    /* one "$ command" or comment per line */
    const char *see_also;
    const char *operand; /* noun of the one optional operand ("listing"); NULL: none taken */
    int operands;        /* 2 or more: exactly that many operands, each an `operand` */
    const imd_opt *opts;
    int nopts;
} imd_tool_doc;

typedef struct imd_args {
    const char *value[IMD_OPT_MAX]; /* last value given; "" for a flag; NULL when absent */
    int count[IMD_OPT_MAX];         /* how often each option was given */
    const char *operand[IMD_OPERAND_MAX];
    int noperands;
    int help, version, man;
    char *history; /* "--opt=value --flag operand", canonical, for the history line: whole,
                      of any length (it must re-run the command); "" when nothing was given */
} imd_args;

/* Parse argv against the table.  Accepts --name=value, --name value, -x value,
 * -xvalue, -x, "--" and "-" (standard input) as an operand.  The history is
 * allocated: imd_args_free() after (on failure nothing is left to free). */
imd_status imd_args_parse(const imd_tool_doc *doc, int argc, char **argv, imd_args *args,
                          imd_err *err);
void imd_args_free(imd_args *args);

/* Index of the option named `name` in the table; -1 if there is none. */
int imd_opt_index(const imd_tool_doc *doc, const char *name);

/* The option's value (or its table default when absent); NULL if neither. */
const char *imd_arg_str(const imd_tool_doc *doc, const imd_args *args, const char *name);
int imd_arg_given(const imd_tool_doc *doc, const imd_args *args, const char *name);

/* Parse the option's value (or default) as a number; IMD_EUSAGE naming the
 * option when it is not one, or is outside [lo, hi].  A number is a plain
 * decimal, as a stream's cells (imd_num_read: no hex, no spaces); a whole
 * number decimal digits after a sign at most (not 0x10, not octal 010). */
imd_status imd_arg_double(const imd_tool_doc *doc, const imd_args *args, const char *name,
                          double lo, double hi, double *out, imd_err *err);
imd_status imd_arg_long(const imd_tool_doc *doc, const imd_args *args, const char *name,
                        long lo, long hi, long *out, imd_err *err);

/* Index of the word w[0..len) among space-separated `words`, or -1. */
int imd_word_index(const char *words, const char *w, size_t len);

/* Pick one of the words in `choices` (space-separated); returns its index. */
imd_status imd_arg_choice(const imd_tool_doc *doc, const imd_args *args, const char *name,
                          const char *choices, int *out, imd_err *err);

void imd_help_write(FILE *out, const imd_tool_doc *doc);
void imd_man_write(FILE *out, const imd_tool_doc *doc);

#endif
