/* The skeleton every tool shares (GMT-style): parse the option table, answer
 * --help/--version/--man, and report a failure as one line on stderr with
 * the documented exit code.  Only tools print; lib/ never does. */
#ifndef IMD_TOOL_H
#define IMD_TOOL_H

#include "imd_err.h"
#include "imd_listing.h"
#include "imd_opt.h"
#include "imd_stream.h"

/* IMD_VERSION ("0.1.0", from CMake's project(VERSION)) and IMD_DATA_REL come from the build. */

/* Option defaults that begin with this are taken in the data folder (imd_tool_path). */
#define IMD_DATADIR "DATADIR/"
/* What DATADIR is, for the man page of a tool that has such a default. */
#define IMD_DATADIR_DOC                                                                        \
    "\n\nDATADIR, in the defaults, is the data folder that holds calib/ and drops/: "           \
    IMD_DATA_REL " from the folder the tool is in, which is PREFIX/share/imudrop once "          \
    "installed (in the build tree it links to the source tree's folders)."

#define IMD_EXIT_STATUS_COMMON                                                                 \
    "2 usage error: unknown option, bad option value, too many operands\n"                    \
    "3 unusable input: malformed or empty stream, bad configuration file\n"                   \
    "4 I/O failure or out of memory"

/* Turn GSL's aborting error handler off, parse argv and check the operands
 * against doc->operand (one at most, or none).  Returns -1 when the tool should go on, else the exit code
 * (0 after --help, --version, --man; IMD_EXIT_USAGE after a bad command line).  When it
 * returns -1 the tool owns `args` and calls imd_args_free() at its end. */
int imd_tool_start(const imd_tool_doc *doc, int argc, char **argv, imd_args *args);

/* The listing to standard output (encode, synth); a failed write is IMD_EIO
 * naming standard output, never the input. */
imd_status imd_tool_write_listing(const imd_layout *layout, const uint8_t *ram,
                                  const imd_listing_style *style, imd_err *err);

/* The path option `name` names: the value given, or its default with a
 * leading DATADIR/ replaced by the data folder.  Malloc'd (the caller frees
 * it); NULL with IMD_EIO or IMD_ENOMEM in err. */
char *imd_tool_path(const imd_tool_doc *doc, const imd_args *args, const char *name,
                    imd_err *err);

/* Print "tool: FILE:LINE: cause" and return the exit code of err->status. */
int imd_tool_fail(const imd_tool_doc *doc, const imd_err *err);

/* A small file a tool writes after its work (kin's --ic, kinfit's --bias): opened, IMD_EIO
 * "cannot write: CAUSE" when it cannot be; closed, IMD_EIO "write failed: CAUSE" when any of
 * it could not be written.  Check the path with imd_writable before the work. */
FILE *imd_tool_file_open(const char *path, imd_err *err);
imd_status imd_tool_file_close(FILE *fp, const char *path, imd_err *err);

/* gnuplot on a pipe, already told how an imudrop stream reads (commas, '#'
 * lines are comments); NULL with err set when it cannot be run. */
FILE *imd_gnuplot_open(imd_err *err);
/* Write a + b (b may be NULL) as one gnuplot string literal: text from input (a
 * title, a file's name) can then never be read as gnuplot commands. */
void imd_gnuplot_string(FILE *gp, const char *a, const char *b);
/* Figures like the seed's 2.2/2.3, 3.62/3.63: the Euler angles and attitude, the speeds of
 * P and at the cp, the trajectory of P, from a stream of kin's or sim's columns (`data`),
 * into PREFIX.angles.svg, PREFIX.speeds.svg, PREFIX.trajectory.svg. */
imd_status imd_plot_kinematics(const char *data, const char *prefix, const char *title,
                               imd_err *err);
/* The files imd_plot_kinematics draws after PREFIX, NULL-ended. */
extern const char *const imd_plot_kinematics_files[];
/* The pictures --plot PREFIX will draw, PREFIX followed by each of `suffixes` (NULL-ended),
 * checked before any input is read as imd_writable checks a file (a missing folder, a
 * directory): IMD_EIO naming the first that cannot be written, before anything goes to
 * standard output.  IMD_OK when --plot is not given. */
imd_status imd_tool_plot_check(const imd_tool_doc *doc, const imd_args *args,
                               const char *const *suffixes, imd_err *err);
/* Close the pipe; IMD_EIO naming `target` (the picture) when gnuplot failed. */
imd_status imd_gnuplot_close(FILE *gp, const char *target, imd_err *err);

/* A temporary file to write a stream into, for gnuplot to read: `path` is a
 * mkstemp template ("/tmp/TOOL-XXXXXX") and holds the name after.  On failure
 * nothing is left open. */
imd_status imd_tmp_stream_open(char *path, FILE **fp, imd_out *out, imd_err *err);

#endif
