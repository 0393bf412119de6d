/* decode: tape listing -> frames of raw 12-bit codes (docs/decode.md). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "imd_decode.h"
#include "imd_tool.h"

static const imd_opt options[] = {
    {"layout", 'l', "FILE", IMD_DATADIR "calib/f8-layout.ini",
     "recorder layout: memory, reserved regions, scan order, rate, fault filter"},
    {"rate", 'r', "HZ", NULL, "frame rate, instead of the layout's rate_hz"},
    {"reserved", 0, "RANGES", NULL,
     "reserved regions, instead of the layout's: FIRST-LAST,... or 'none'"},
    {"no-fault-filter", 0, NULL, NULL, "leave the binary fault uncorrected"},
    {"fault-threshold", 0, "COUNTS", NULL,
     "counts above the reference that mark a fault, instead of the layout's"},
    {"quiet", 'q', NULL, NULL, "no summary on standard error"},
};

static const imd_tool_doc doc = {
    .name = "decode",
    .version = IMD_VERSION,
    .purpose = "decode - unpack a recorder tape listing into frames of raw 12-bit codes",
    .synopsis = "[OPTION]... [LISTING]",
    .description =
        "Reads a tape listing of the recorder's memory (LISTING, or standard input) and writes "
        "one row per frame to standard output: t_s, one column NAME_code per channel with the "
        "raw 12-bit ADC code, and a flags column. Codes stay codes: calib converts them.\n\n"
        "Every dump in the listing (the main dump and its copies) is read into its own memory "
        "image; the images are reconciled byte by byte. A byte no dump shows leaves the "
        "readings built from it empty and flagged M; a byte two dumps disagree on makes them "
        "suspect, flagged S; with three or more dumps a majority decides, flagged V.\n\n"
        "The binary fault filter (seed Sec. 3.8.1) is on by default: a reading of a fault "
        "channel built from a byte in the fault region that stands more than the threshold "
        "above the last good reading of its channel is corrected by the fault's counts and "
        "flagged F.\n\n"
        "A summary goes to standard error and, as '#@ decode.*' lines, into the stream, with "
        "the layout's rate, channel names and multiplexer numbers for calib." IMD_DATADIR_DOC,
    .exit_status = "0 every reading recovered\n"
                   "1 some readings missing or suspect: the output is complete, and flagged\n" IMD_EXIT_STATUS_COMMON,
    .examples = "$ decode drops/demo/demo.lst > demo.codes.csv\n"
                "$ decode --no-fault-filter --layout calib/f8-layout.ini < drops/demo/demo.lst > raw.csv",
    .operand = "listing",
    .see_also = "encode(1), docs/decode.md, docs/formats.md",
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

static void print_summary(const imd_decode *dec, const char *name)
{
    const imd_tape *t = &dec->tape;
    const imd_layout *L = dec->layout;
    fprintf(stderr, "decode: %s: %ld lines: %ld data, %ld noise, %zu damaged\n", name, t->lines,
            t->data_lines, t->noise_lines, t->ndamaged);
    for (size_t i = 0; i < t->ndamaged; i++) {
        if (i == 50) {
            fprintf(stderr, "decode: %s: and %zu more damaged lines\n", name, t->ndamaged - i);
            break;
        }
        fprintf(stderr, "decode: %s:%ld: damaged line: %s\n", name, t->damaged[i].line,
                t->damaged[i].why);
    }
    fprintf(stderr, "decode: dumps: %d, frames: %llu, trailing bytes: %llu\n", t->ndumps,
            (unsigned long long)dec->geometry.frames,
            (unsigned long long)dec->geometry.trailing_bytes);
    const struct { const char *what; const imd_range_list *list; } lists[] = {
        {"conflicting bytes (suspect)", &dec->image.suspect},
        {"bytes decided by majority", &dec->image.voted},
        {"missing bytes", &dec->image.missing}};
    imd_buf ranges = {0};
    for (size_t i = 0; i < 3; i++) {
        imd_buf_reset(&ranges);
        imd_range_list_format(lists[i].list, &ranges, 8);
        fprintf(stderr, "decode: %s: %llu%s%s%s\n", lists[i].what,
                (unsigned long long)lists[i].list->total, lists[i].list->n ? " (" : "",
                imd_buf_str(&ranges), lists[i].list->n ? ")" : "");
    }
    imd_buf_free(&ranges);
    fprintf(stderr, "decode: readings missing: %ld, suspect: %ld\n", dec->readings_missing,
            dec->readings_suspect);
    if (!dec->fault_filter) {
        fprintf(stderr, "decode: fault filter off\n");
        return;
    }
    fprintf(stderr, "decode: fault corrections:");
    for (int c = 0; c < L->nchannels; c++)
        if (L->fault_channel[c])
            fprintf(stderr, " %s=%ld", L->channel[c], dec->fault.corrected[c]);
    fprintf(stderr, " (threshold %d counts, region 0x%04llX-0x%04llX)\n", L->fault_threshold,
            (unsigned long long)L->fault_region.first, (unsigned long long)L->fault_region.last);
}

static imd_status apply_overrides(imd_layout *L, const imd_args *args, imd_err *err)
{
    if (imd_arg_given(&doc, args, "no-fault-filter") && imd_arg_given(&doc, args, "fault-threshold"))
        return imd_err_set(err, IMD_EUSAGE, NULL, 0,
                           "--fault-threshold sets the fault filter that --no-fault-filter "
                           "turns off: give one");
    imd_status s = imd_arg_double(&doc, args, "rate", 1e-6, 1e9, &L->rate_hz, err);
    long threshold = L->fault_threshold;
    if (!s)
        s = imd_arg_long(&doc, args, "fault-threshold", 1, IMD_CODE_MAX, &threshold, err);
    L->fault_threshold = (int)threshold;
    const char *reserved = imd_arg_str(&doc, args, "reserved");
    if (s || !reserved)
        return s;
    L->nreserved = 0;
    if (strcmp(reserved, "none") != 0) {
        char *copy = strdup(reserved); /* a list of any length, whole */
        if (!copy)
            return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
        for (char *save, *tok = strtok_r(copy, ",", &save); tok && !s;
             tok = strtok_r(NULL, ",", &save)) {
            imd_range r;
            if (L->nreserved == IMD_MAX_RANGES || imd_parse_range(tok, &r) != 0 ||
                r.first < L->data.first || r.last > L->data.last ||
                (L->nreserved && r.first <= L->reserved[L->nreserved - 1].last))
                s = imd_err_set(err, IMD_EUSAGE, NULL, 0,
                                "option '--reserved': '%s' is not an ascending range inside "
                                "the data range (%d at most)",
                                tok, IMD_MAX_RANGES);
            else
                L->reserved[L->nreserved++] = r;
        }
        free(copy);
    }
    imd_err why;
    if (!s && imd_layout_check(L, NULL, &why) != IMD_OK) /* the data must still hold a frame */
        s = imd_err_set(err, IMD_EUSAGE, NULL, 0, "option '--reserved': %s", why.msg);
    return s;
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_layout layout;
    imd_decode dec = {0};
    imd_out out = {0};
    FILE *in = NULL;
    const char *path = args.noperands ? args.operand[0] : "-";
    const char *name = strcmp(path, "-") == 0 ? "(standard input)" : path;
    char *layout_path = imd_tool_path(&doc, &args, "layout", &err);

    if (!layout_path || imd_layout_read(&layout, layout_path, &err) ||
        apply_overrides(&layout, &args, &err))
        goto fail;
    in = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
    if (!in) {
        imd_err_set(&err, IMD_EIO, path, 0, "cannot open: %s", strerror(errno));
        goto fail;
    }
    int fault_filter = !imd_arg_given(&doc, &args, "no-fault-filter");
    if (imd_decode_read(&dec, &layout, fault_filter, in, name, &err))
        goto fail;
    if (imd_out_init(&out, stdout, NULL, &err))
        goto fail;
    char summary[512];
    imd_decode_summary(&dec, summary, sizeof summary);
    imd_out_history(&out, doc.name, doc.version, args.history, summary);
    imd_decode_write(&dec, &out, name);
    if (imd_out_flush(&out, &err))
        goto fail;
    if (!imd_arg_given(&doc, &args, "quiet"))
        print_summary(&dec, name);
    status = imd_decode_partial(&dec) ? IMD_EXIT_PARTIAL : IMD_EXIT_OK;
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    free(layout_path);
    imd_out_free(&out);
    imd_decode_free(&dec);
    if (in && in != stdin)
        fclose(in);
    imd_args_free(&args);
    return status;
}
