#include "imd_decode.h"

#include "imd_flags.h"

#include <stdlib.h>
#include <string.h>

enum { CHUNK = 1 << 20 };

imd_status imd_decode_read(imd_decode *dec, const imd_layout *layout, int fault_filter, FILE *in,
                           const char *name, imd_err *err)
{
    memset(dec, 0, sizeof *dec);
    dec->layout = layout;
    dec->fault_filter = fault_filter;
    imd_status s = imd_tape_init(&dec->tape, layout, err);
    if (s)
        return s;
    char *chunk = malloc(CHUNK);
    if (!chunk)
        return imd_err_set(err, IMD_ENOMEM, NULL, 0, "out of memory");
    size_t n;
    while ((n = fread(chunk, 1, CHUNK, in)) > 0)
        if ((s = imd_tape_feed(&dec->tape, chunk, n, err)) != IMD_OK)
            break;
    free(chunk);
    if (s) {
        if (err && !err->file[0]) /* the tape's limits: name the listing */
            snprintf(err->file, sizeof err->file, "%s", name);
        return s;
    }
    if (ferror(in))
        return imd_err_set(err, IMD_EIO, name, 0, "read failed");
    if ((s = imd_tape_finish(&dec->tape, err)) != IMD_OK)
        return s;
    if (dec->tape.data_lines == 0 && dec->tape.ndamaged)
        return imd_err_set(err, IMD_EINPUT, name, 0, "no intact data line (%zu damaged)",
                           dec->tape.ndamaged);
    if (dec->tape.data_lines == 0)
        return imd_err_set(err, IMD_EINPUT, name, 0, "no data line: this is not a tape listing");
    if ((s = imd_tape_reconcile(&dec->tape, &dec->image, err)) != IMD_OK)
        return s;

    /* A first pass over the frames counts what the header must report.  It
     * can stop after the last frame that holds a flagged byte or lies in the
     * fault region: after that no reading is flagged or corrected. */
    imd_frame_reader r;
    imd_frame_reader_init(&r, layout, &dec->image, fault_filter);
    dec->geometry = r.geometry;
    uint64_t last_frame = 0;
    const imd_range_list *lists[] = {&dec->image.missing, &dec->image.suspect, &dec->image.voted};
    for (int i = 0; i < 3; i++)
        if (lists[i]->n) {
            uint64_t f = imd_frame_of_address(layout, lists[i]->r[lists[i]->n - 1].last);
            last_frame = f > last_frame ? f : last_frame;
        }
    if (fault_filter) {
        uint64_t f = imd_frame_of_address(layout, layout->fault_region.last);
        last_frame = f > last_frame ? f : last_frame;
    }
    last_frame++; /* with an odd channel count a pair's second reading opens the next frame */
    int code[IMD_MAX_CHANNELS], flags[IMD_MAX_CHANNELS];
    while (r.frame <= last_frame && imd_frame_next(&r, code, flags))
        for (int c = 0; !r.clean && c < layout->nchannels; c++) {
            dec->readings_missing += (flags[c] & IMD_FLAG_MISSING) != 0;
            dec->readings_suspect += (flags[c] & IMD_FLAG_SUSPECT) != 0;
            dec->readings_voted += (flags[c] & IMD_FLAG_VOTED) != 0;
        }
    dec->fault = r.stats;
    return IMD_OK;
}

void imd_decode_free(imd_decode *dec)
{
    imd_tape_free(&dec->tape);
    imd_image_free(&dec->image);
}

int imd_decode_partial(const imd_decode *dec)
{
    return dec->readings_missing > 0 || dec->readings_suspect > 0;
}

static long total_corrections(const imd_decode *dec)
{
    long n = 0;
    for (int c = 0; c < dec->layout->nchannels; c++)
        n += dec->fault.corrected[c];
    return n;
}

void imd_decode_summary(const imd_decode *dec, char *buf, size_t size)
{
    snprintf(buf, size,
             "frames=%llu dumps=%d damaged_lines=%zu conflicting_bytes=%llu missing_bytes=%llu "
             "readings_missing=%ld readings_suspect=%ld fault_corrections=%ld",
             (unsigned long long)dec->geometry.frames, dec->tape.ndumps, dec->tape.ndamaged,
             (unsigned long long)dec->image.suspect.total,
             (unsigned long long)dec->image.missing.total, dec->readings_missing,
             dec->readings_suspect, total_corrections(dec));
}

/* "#@ key TEXT", and the buffer emptied for the next list; an allocation
 * that failed on the way is the stream's failure (imd_out_flush says so). */
static void write_list(imd_out *out, const char *key, imd_buf *b)
{
    if (b->failed)
        out->failed = out->oom = 1;
    imd_out_meta(out, key, "%s", imd_buf_str(b));
    imd_buf_reset(b);
}

static void write_ranges(imd_out *out, const char *key, const imd_range_list *list, imd_buf *b)
{
    imd_buf_printf(b, "%llu", (unsigned long long)list->total);
    imd_range_list_format(list, b, 100);
    write_list(out, key, b);
}

void imd_flags_format(const imd_layout *L, const int *flags, char *buf, size_t size)
{
    static const struct { int bit; char letter; } letters[] = {
        {IMD_FLAG_MISSING, IMD_LETTER_MISSING}, {IMD_FLAG_SUSPECT, IMD_LETTER_SUSPECT},
        {IMD_FLAG_VOTED, IMD_LETTER_VOTED}, {IMD_FLAG_FAULT, IMD_LETTER_FAULT}};
    size_t n = 0;
    for (int c = 0; c < L->nchannels; c++) {
        if (!flags[c])
            continue;
        size_t len = strlen(L->channel[c]);
        if (n + len + 7 > size) /* "name:" + four letters + separator */
            break;
        if (n)
            buf[n++] = ' ';
        memcpy(buf + n, L->channel[c], len);
        n += len;
        buf[n++] = ':';
        for (size_t k = 0; k < sizeof letters / sizeof letters[0]; k++)
            if (flags[c] & letters[k].bit)
                buf[n++] = letters[k].letter;
    }
    buf[n] = '\0';
}

void imd_decode_write(const imd_decode *dec, imd_out *out, const char *source)
{
    const imd_layout *L = dec->layout;
    const imd_tape *t = &dec->tape;
    imd_buf list = {0};

    imd_out_meta(out, "source", "%s", source);
    if (t->title)
        imd_out_meta(out, "title", "%s", t->title);
    imd_out_meta(out, "rate_hz", "%.17g", L->rate_hz);
    imd_out_meta(out, "adc_bits", "%d", L->adc_bits);
    for (int c = 0; c < L->nchannels; c++) {
        imd_buf_sep(&list, " ");
        imd_buf_puts(&list, L->channel[c]);
    }
    write_list(out, "channels", &list);
    for (int c = 0; c < L->nchannels; c++)
        imd_buf_printf(&list, "%s%d", c ? " " : "", L->mux[c]);
    write_list(out, "mux", &list);

    for (int i = 0; i < L->nreserved; i++)
        imd_buf_printf(&list, "%s0x%04llX-0x%04llX", i ? " " : "",
                       (unsigned long long)L->reserved[i].first,
                       (unsigned long long)L->reserved[i].last);
    if (!L->nreserved)
        imd_buf_puts(&list, "none");
    write_list(out, "decode.reserved", &list);
    imd_out_meta(out, "decode.lines_read", "%ld", t->lines);
    imd_out_meta(out, "decode.data_lines", "%ld", t->data_lines);
    imd_out_meta(out, "decode.noise_lines", "%ld", t->noise_lines);
    imd_buf_printf(&list, "%zu", t->ndamaged);
    for (size_t i = 0; i < t->ndamaged; i++) {
        if (i == 200) {
            imd_buf_printf(&list, " and %zu more", t->ndamaged - i);
            break;
        }
        imd_buf_printf(&list, " %ld", t->damaged[i].line);
    }
    write_list(out, "decode.damaged_lines", &list);
    imd_out_meta(out, "decode.dumps", "%d", t->ndumps);
    write_ranges(out, "decode.conflicting_bytes", &dec->image.suspect, &list);
    write_ranges(out, "decode.majority_bytes", &dec->image.voted, &list);
    write_ranges(out, "decode.missing_bytes", &dec->image.missing, &list);
    imd_out_meta(out, "decode.frames", "%llu", (unsigned long long)dec->geometry.frames);
    imd_out_meta(out, "decode.trailing_bytes", "%llu",
                 (unsigned long long)dec->geometry.trailing_bytes);
    imd_out_meta(out, "decode.readings_missing", "%ld", dec->readings_missing);
    imd_out_meta(out, "decode.readings_suspect", "%ld", dec->readings_suspect);
    if (dec->fault_filter) {
        for (int c = 0; c < L->nchannels; c++)
            if (L->fault_channel[c]) {
                imd_buf_sep(&list, ",");
                imd_buf_puts(&list, L->channel[c]);
            }
        if (list.failed)
            out->failed = out->oom = 1;
        imd_out_meta(out, "decode.fault_filter", "on region=0x%04llX-0x%04llX channels=%s "
                     "threshold_counts=%d added_counts=%d",
                     (unsigned long long)L->fault_region.first,
                     (unsigned long long)L->fault_region.last, imd_buf_str(&list),
                     L->fault_threshold, L->fault_added);
        imd_buf_reset(&list);
        for (int c = 0; c < L->nchannels; c++)
            if (L->fault_channel[c]) {
                imd_buf_sep(&list, " ");
                imd_buf_printf(&list, "%s=%ld", L->channel[c], dec->fault.corrected[c]);
            }
        write_list(out, "decode.fault_corrections", &list);
        imd_out_meta(out, "decode.fault_unchecked", "%ld", dec->fault.unchecked);
    } else {
        imd_out_meta(out, "decode.fault_filter", "off");
    }
    imd_buf_free(&list);

    const char *names[IMD_MAX_CHANNELS + 2];
    char colnames[IMD_MAX_CHANNELS][IMD_NAME_MAX + 8];
    names[0] = "t_s";
    for (int c = 0; c < L->nchannels; c++) {
        snprintf(colnames[c], sizeof colnames[c], "%s_code", L->channel[c]);
        names[c + 1] = colnames[c];
    }
    names[L->nchannels + 1] = "flags";
    imd_out_header(out, names, (size_t)L->nchannels + 2);

    imd_frame_reader r;
    imd_frame_reader_init(&r, L, &dec->image, dec->fault_filter);
    int code[IMD_MAX_CHANNELS], flags[IMD_MAX_CHANNELS];
    char cell[IMD_MAX_CHANNELS * (IMD_NAME_MAX + 8)];
    for (uint64_t k = 0; imd_frame_next(&r, code, flags); k++) {
        imd_out_time(out, k, L->rate_hz);
        int any = 0;
        imd_out_codes(out, code, (size_t)L->nchannels); /* a missing code is negative */
        for (int c = 0; c < L->nchannels; c++)
            any |= flags[c];
        if (any) {
            imd_flags_format(L, flags, cell, sizeof cell);
            imd_out_text(out, cell);
        } else {
            imd_out_missing(out);
        }
        imd_out_end_row(out);
    }
}
