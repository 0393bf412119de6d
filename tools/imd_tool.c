#include "imd_tool.h"

#include <stdio.h>

#include <gsl/gsl_errno.h>

int imd_tool_start(const imd_tool_doc *doc, int argc, char **argv, imd_args *args)
{
    /* lib/ checks every GSL status itself; GSL's default handler would abort */
    gsl_set_error_handler_off();
    imd_err err = {0};
    if (imd_args_parse(doc, argc, argv, args, &err) != IMD_OK) {
        fprintf(stderr, "%s: %s (try '%s --help')\n", doc->name, err.msg, doc->name);
        return IMD_EXIT_USAGE;
    }
    if (args->help) {
        imd_help_write(stdout, doc);
        return IMD_EXIT_OK;
    }
    if (args->version) {
        printf("%s (imudrop) %s\n", doc->name, doc->version);
        return IMD_EXIT_OK;
    }
    if (args->man) {
        imd_man_write(stdout, doc);
        return IMD_EXIT_OK;
    }
    int most = doc->operand ? 1 : 0;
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

int imd_tool_fail(const imd_tool_doc *doc, const imd_err *err)
{
    char msg[640];
    fprintf(stderr, "%s: %s\n", doc->name, imd_err_format(err, msg, sizeof msg));
    return imd_exit_code(err->status);
}
