#include "imd_tool.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

static int start(const imd_tool_doc *doc, int argc, char **argv, imd_args *args)
{
    /* lib/ checks every GSL status itself; GSL's default handler would abort */
    gsl_set_error_handler_off();
    imd_err err = {0};
    if (imd_args_parse(doc, argc, argv, args, &err) != IMD_OK) {
        fprintf(stderr, "%s: %s (try '%s --help')\n", doc->name, err.msg, doc->name);
        return IMD_EXIT_USAGE;
    }
    if (args->help || args->version || args->man) {
        if (args->help)
            imd_help_write(stdout, doc);
        else if (args->version)
            printf("%s (imudrop) %s\n", doc->name, doc->version);
        else
            imd_man_write(stdout, doc);
        if (fflush(stdout) != 0 || ferror(stdout)) { /* --help > /dev/full */
            fprintf(stderr, "%s: (standard output): write failed: %s\n", doc->name,
                    strerror(errno));
            return IMD_EXIT_IO;
        }
        return IMD_EXIT_OK;
    }
    if (doc->operands > 1 && args->noperands != doc->operands) {
        fprintf(stderr, "%s: %d %ss wanted, %d given (try '%s --help')\n", doc->name,
                doc->operands, doc->operand, args->noperands, doc->name);
        return IMD_EXIT_USAGE;
    }
    /* a picture's name goes to gnuplot, whose strings cannot hold a control character: such a
     * name is refused, not changed into another (imd_gnuplot_string) */
    if (imd_arg_given(doc, args, "plot")) /* 0 for a tool without --plot */
        for (const char *c = imd_arg_str(doc, args, "plot"); *c; c++)
            if ((unsigned char)*c < ' ' || *c == 0x7f) {
                fprintf(stderr, "%s: option '--plot': the name holds a control character "
                                "(try '%s --help')\n", doc->name, doc->name);
                return IMD_EXIT_USAGE;
            }
    int most = doc->operands > 1 ? doc->operands : doc->operand ? 1 : 0;
    if (args->noperands > most) {
        if (most)
            fprintf(stderr, "%s: one %s at most, %d given (try '%s --help')\n", doc->name,
                    doc->operand, args->noperands, doc->name);
        else
            fprintf(stderr, "%s: no operands taken, '%s' given (try '%s --help')\n", doc->name,
                    args->operand[0], doc->name);
        return IMD_EXIT_USAGE;
    }
    return -1;
}

imd_status imd_tool_write_listing(const imd_layout *layout, const uint8_t *ram,
                                  const imd_listing_style *style, imd_err *err)
{
    errno = 0;
    imd_status s = imd_listing_write(stdout, layout, ram, style, err);
    if (s == IMD_EIO)
        imd_err_set(err, IMD_EIO, "(standard output)", 0, "write failed: %s",
                    errno ? strerror(errno) : "error");
    return s;
}

/* The folder the running tool is in, malloc'd: /proc/self/exe's, whatever the PATH. */
static char *tool_folder(imd_err *err)
{
    for (size_t size = 256;; size *= 2) {
        char *buf = malloc(size);
        if (!buf) {
            imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
            return NULL;
        }
        ssize_t n = readlink("/proc/self/exe", buf, size);
        if (n < 0) {
            imd_err_set(err, IMD_EIO, "/proc/self/exe", 0,
                        "cannot find the tool's folder, for the data folder: %s", strerror(errno));
            free(buf);
            return NULL;
        }
        if ((size_t)n < size) {
            buf[n] = '\0';
            char *slash = strrchr(buf, '/');
            if (slash)
                *slash = '\0';
            return buf;
        }
        free(buf);
    }
}

char *imd_tool_path(const imd_tool_doc *doc, const imd_args *args, const char *name,
                    imd_err *err)
{
    const char *value = imd_arg_str(doc, args, name);
    const size_t prefix = strlen(IMD_DATADIR);
    if (!value)
        value = "";
    if (imd_arg_given(doc, args, name) || strncmp(value, IMD_DATADIR, prefix) != 0) {
        char *copy = strdup(value);
        if (!copy)
            imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        return copy;
    }
    char *folder = tool_folder(err);
    if (!folder)
        return NULL;
    size_t n = strlen(folder) + strlen(IMD_DATA_REL) + strlen(value + prefix) + 3;
    char *path = malloc(n);
    if (path)
        snprintf(path, n, "%s/%s/%s", folder, IMD_DATA_REL, value + prefix);
    else
        imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    free(folder);
    return path;
}

int imd_tool_start(const imd_tool_doc *doc, int argc, char **argv, imd_args *args)
{
    int status = start(doc, argc, argv, args);
    if (status >= 0)
        imd_args_free(args); /* the tool returns at once: it will not */
    return status;
}

int imd_tool_fail(const imd_tool_doc *doc, const imd_err *err)
{
    char msg[640];
    fprintf(stderr, "%s: %s\n", doc->name, imd_err_format(err, msg, sizeof msg));
    return imd_exit_code(err->status);
}

FILE *imd_tool_file_open(const char *path, imd_err *err)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        imd_err_set(err, IMD_EIO, path, 0, "cannot write: %s", strerror(errno));
    return fp;
}

imd_status imd_tool_file_close(FILE *fp, const char *path, imd_err *err)
{
    errno = 0;
    int failed = fflush(fp) != 0 || ferror(fp), cause = errno;
    if (fclose(fp) != 0 && !failed)
        failed = 1, cause = errno;
    if (failed)
        return imd_err_set(err, IMD_EIO, path, 0, "write failed: %s",
                           cause ? strerror(cause) : "error");
    return IMD_OK;
}

FILE *imd_gnuplot_open(imd_err *err)
{
    /* gnuplot writes a picture to its standard output when it cannot open the
     * file: never into our stream.  Its messages would be many lines: the one
     * line is ours (imd_gnuplot_close), and the file is checked before (imd_writable). */
    /* a gnuplot that is not there, or dies, closes the pipe: the writes to it then
     * fail (EPIPE) instead of ending the tool by SIGPIPE, silently, before
     * imd_gnuplot_close can say why (the default is back after it) */
    signal(SIGPIPE, SIG_IGN);
    FILE *gp = popen("exec gnuplot >/dev/null 2>&1", "w");
    if (!gp) {
        signal(SIGPIPE, SIG_DFL);
        imd_err_set(err, IMD_EIO, NULL, 0, "cannot run gnuplot (Debian: gnuplot-nox)");
        return NULL;
    }
    fprintf(gp, "set datafile separator ','\nset datafile commentschars '#'\n");
    return gp;
}

imd_status imd_gnuplot_close(FILE *gp, const char *target, imd_err *err)
{
    int status = pclose(gp);
    signal(SIGPIPE, SIG_DFL);
    if (status == -1)
        return imd_err_set(err, IMD_EIO, target, 0, "gnuplot: %s", strerror(errno));
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) /* the shell found no gnuplot */
        return imd_err_set(err, IMD_EIO, target, 0, "cannot run gnuplot (Debian: gnuplot-nox)");
    if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
        return imd_err_set(err, IMD_EIO, target, 0, "gnuplot failed (exit status %d)",
                           WEXITSTATUS(status));
    if (WIFSIGNALED(status))
        return imd_err_set(err, IMD_EIO, target, 0, "gnuplot failed (signal %d)",
                           WTERMSIG(status));
    return IMD_OK;
}

const char *const imd_plot_kinematics_files[] = {".angles.svg", ".speeds.svg", ".trajectory.svg",
                                                 NULL};

imd_status imd_tool_plot_check(const imd_tool_doc *doc, const imd_args *args,
                               const char *const *suffixes, imd_err *err)
{
    if (!imd_arg_given(doc, args, "plot"))
        return IMD_OK;
    const char *prefix = imd_arg_str(doc, args, "plot");
    imd_status s = IMD_OK;
    for (int i = 0; !s && suffixes[i]; i++) {
        size_t n = strlen(prefix) + strlen(suffixes[i]) + 1;
        char *path = malloc(n);
        if (!path)
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        snprintf(path, n, "%s%s", prefix, suffixes[i]);
        s = imd_writable(path, "the picture", err);
        free(path);
    }
    return s;
}

imd_status imd_tmp_stream_open(char *path, FILE **fp, imd_out *out, imd_err *err)
{
    int fd = mkstemp(path);
    *fp = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!*fp)
        return imd_err_set(err, IMD_EIO, path, 0, "cannot write a temporary file");
    imd_status s = imd_out_init(out, *fp, path, err);
    if (s) {
        fclose(*fp);
        *fp = NULL;
        remove(path);
    }
    return s;
}

void imd_gnuplot_string(FILE *gp, const char *a, const char *b)
{
    /* gnuplot's single-quoted strings know no escapes but '' for ': nothing in them runs */
    fputc('\'', gp);
    for (int part = 0; part < 2; part++)
        for (const char *c = part ? b : a; c && *c; c++) {
            if (*c == '\'')
                fputc('\'', gp);
            fputc((unsigned char)*c < ' ' ? ' ' : *c, gp);
        }
    fputc('\'', gp);
}

imd_status imd_plot_kinematics(const char *data, const char *prefix, const char *title,
                               imd_err *err)
{
    FILE *gp = imd_gnuplot_open(err);
    if (!gp)
        return err->status;
    static const struct { const char *ylabel, *what, *col[4]; } fig[2] = {
        {"angle (deg)", "Euler angles and attitude: ",
         {"phi_deg", "theta_deg", "psi_deg", "attitude_deg"}},
        {"speed (m/s)", "Velocity of P in body axes and airspeed at the canopy cp: ",
         {"u_P_m_s", "v_P_m_s", "w_P_m_s", "V_cp_m_s"}}};
    fprintf(gp, "set terminal svg size 1000,640 dynamic\nset key autotitle columnhead noenhanced\n"
                "set grid\nset xlabel 'time t (s)'\n");
    for (int f = 0; f < 2; f++) {
        fputs("set output ", gp);
        imd_gnuplot_string(gp, prefix, imd_plot_kinematics_files[f]);
        fprintf(gp, "\nset ylabel '%s'\nset title ", fig[f].ylabel);
        imd_gnuplot_string(gp, fig[f].what, title);
        fputs(" noenhanced\nplot ", gp);
        imd_gnuplot_string(gp, data, NULL);
        for (int i = 0; i < 4; i++)
            fprintf(gp, "%s using 't_s':'%s' with lines", i ? ", ''" : "", fig[f].col[i]);
        fputc('\n', gp);
    }
    fputs("set output ", gp);
    imd_gnuplot_string(gp, prefix, imd_plot_kinematics_files[2]);
    fputs("\nset xlabel 'X (m)'\nset ylabel 'Y (m)'\nset zlabel 'height, -Z (m)' rotate\n"
          "set view 60, 30\nset xyplane relative 0\nset title ", gp);
    imd_gnuplot_string(gp, "Trajectory of P in inertial axes: ", title);
    fputs(" noenhanced\nsplot ", gp);
    imd_gnuplot_string(gp, data, NULL);
    fputs(" using 'X_P_m':'Y_P_m':(-column('Z_P_m')) with lines title 'P'\n", gp);
    return imd_gnuplot_close(gp, prefix, err);
}
