/* encode: frames of raw codes -> a tape listing; the inverse of decode (docs/encode.md). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "imd_listing.h"
#include "imd_stream.h"
#include "imd_tool.h"

static const imd_opt options[] = {
    {"layout", 'l', "FILE", IMD_DATADIR "calib/f8-layout.ini", "recorder layout to pack by"},
    {"copies", 'c', "N", "2", "dumps of the memory in the listing: the main dump and N-1 copies"},
    {"eol", 0, "END", "crlfnul", "line end: crlfnul (the monitor's), crlf, lf, cr or lfcr"},
    {"parity", 0, "KIND", "none", "parity bit the terminal keeps: none, even, odd or mark"},
    {"leader", 0, "N", "40", "characters of tape leader before and after the dumps"},
    {"title", 't', "TEXT", NULL, "a title line typed before the dump"},
    {"no-prompt", 0, NULL, NULL, "leave out the monitor's command echo before each dump"},
    {"addr-digits", 0, "N", "4", "hex digits of each line's address, 3 to 8"},
    {"colon", 0, NULL, NULL, "write 'ADDR: BYTES' instead of 'ADDR BYTES'"},
    {"lower", 0, NULL, NULL, "lower-case hex digits"},
    {"damage", 'd', "LIST", NULL,
     "damage lines: DUMP:ADDR:KIND,... with KIND nonhex, short, long, cut or toomany"},
};

static const imd_tool_doc doc = {
    .name = "encode",
    .version = IMD_VERSION,
    .purpose = "encode - pack frames of raw 12-bit codes into a recorder tape listing",
    .synopsis = "[OPTION]... [STREAM]",
    .description =
        "Reads a stream of frames (STREAM, or standard input) with a column NAME_code for "
        "every channel of the layout, packs the codes into the recorder's memory as the logger "
        "did (two readings in three bytes, seed Fig. C3.4), and writes the memory as a tape "
        "listing to standard output: leader, title, the monitor's command echo and the dumps. "
        "decode reads the listing back to the same codes.\n\n"
        "Data bytes after the last frame are written as 00, as are the reserved regions. "
        "Damage (--damage) breaks chosen lines of chosen dumps the ways docs/formats.md lists, "
        "for testing. A missing code cannot be encoded and is an error." IMD_DATADIR_DOC,
    .exit_status = "0 the listing was written\n" IMD_EXIT_STATUS_COMMON,
    .examples = "$ decode drops/demo/demo.lst | encode --copies 1 --eol lf > copy.lst",
    .operand = "stream",
    .see_also = "decode(1), docs/encode.md, docs/formats.md",
    .opts = options,
    .nopts = sizeof options / sizeof options[0],
};

/* Read every frame's codes: frame-major, layout->nchannels each. */
static imd_status read_codes(imd_in *in, const imd_layout *L, int **codes, uint64_t *nframes,
                             imd_err *err)
{
    int col[IMD_MAX_CHANNELS];
    for (int c = 0; c < L->nchannels; c++) {
        char name[IMD_NAME_MAX + 8];
        snprintf(name, sizeof name, "%s_code", L->channel[c]);
        if ((col[c] = imd_in_col(in, name)) < 0)
            return imd_err_set(err, IMD_EINPUT, in->name, 0, "no column '%s'", name);
    }
    size_t cap = 0;
    int row, t_col = imd_in_col(in, "t_s"), have_t = 0;
    double t_prev = 0;
    while ((row = imd_in_row(in, err)) > 0) {
        /* frames are packed in the order read: it must be the order of time */
        if (t_col >= 0 && imd_in_time_order(in, t_col, &t_prev, &have_t, err) != IMD_OK)
            return err->status;
        if ((*nframes + 1) * (uint64_t)L->nchannels > cap) {
            cap = cap ? 2 * cap : 1024 * (size_t)L->nchannels;
            int *grown = realloc(*codes, cap * sizeof *grown);
            if (!grown)
                return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
            *codes = grown;
        }
        for (int c = 0; c < L->nchannels; c++) {
            int code, got = imd_code_cell(in, col[c], &code, err); /* calib's reading */
            if (got < 0)
                return err->status;
            if (!got)
                return imd_err_set(err, IMD_EINPUT, in->name, in->row_line,
                                   "column '%s': '' is not a code 0-" IMD_CODE_MAX_TEXT
                                   ": a missing reading cannot be encoded",
                                   IMD_QUOTE(in->cols[col[c]]));
            (*codes)[*nframes * (uint64_t)L->nchannels + (uint64_t)c] = code;
        }
        (*nframes)++;
    }
    if (row < 0)
        return err->status;
    if (*nframes == 0)
        return imd_err_set(err, IMD_EINPUT, in->name, in->line, "no data rows after the header");
    return IMD_OK;
}

int main(int argc, char **argv)
{
    imd_args args;
    int status = imd_tool_start(&doc, argc, argv, &args);
    if (status >= 0)
        return status;

    imd_err err = {0};
    imd_layout layout;
    imd_in in = {0};
    int *codes = NULL;
    uint8_t *ram = NULL;
    uint64_t nframes = 0;
    imd_damage damage[64];
    imd_listing_style style = imd_listing_style_f8();
    long copies = 2, leader = 40, digits = 4;
    int eol = 0, parity = 0;
    char *layout_path = imd_tool_path(&doc, &args, "layout", &err);

    if (imd_arg_long(&doc, &args, "copies", 1, 16, &copies, &err) ||
        imd_arg_long(&doc, &args, "leader", 0, 100000, &leader, &err) ||
        imd_arg_long(&doc, &args, "addr-digits", 3, 8, &digits, &err) ||
        imd_arg_choice(&doc, &args, "eol", imd_eol_words, &eol, &err) ||
        imd_arg_choice(&doc, &args, "parity", imd_parity_words, &parity, &err))
        goto fail;
    if (imd_arg_given(&doc, &args, "damage") &&
        imd_damage_parse(imd_arg_str(&doc, &args, "damage"), damage, 64, &style.ndamage, &err))
        goto fail;
    style.copies = (int)copies;
    style.leader = (int)leader;
    style.fill = leader ? 4 : 0;
    style.addr_digits = (int)digits;
    style.eol = (imd_eol)eol;
    style.parity = (imd_parity)parity;
    style.title = imd_arg_str(&doc, &args, "title");
    style.prompt = !imd_arg_given(&doc, &args, "no-prompt");
    style.colon = imd_arg_given(&doc, &args, "colon");
    style.lower = imd_arg_given(&doc, &args, "lower");
    style.damage = damage;

    /* the title and the damage are checked against the layout before the stream is read */
    if (!layout_path || imd_layout_read(&layout, layout_path, &err) ||
        imd_listing_style_check(&layout, &style, &err) ||
        imd_in_open(&in, args.noperands ? args.operand[0] : NULL, &err) ||
        read_codes(&in, &layout, &codes, &nframes, &err))
        goto fail;
    ram = calloc(layout.ram.last - layout.ram.first + 1, 1);
    if (!ram) {
        imd_err_set(&err, IMD_ENOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    if (imd_pack_frames(&layout, codes, nframes, ram, &err)) {
        if (!err.file[0]) /* the frames are the input's */
            snprintf(err.file, sizeof err.file, "%s", in.name);
        goto fail;
    }
    if (imd_tool_write_listing(&layout, ram, &style, &err))
        goto fail;
    status = IMD_EXIT_OK;
    goto done;
fail:
    status = imd_tool_fail(&doc, &err);
done:
    free(layout_path);
    imd_in_close(&in);
    free(codes);
    free(ram);
    imd_args_free(&args);
    return status;
}
