/* Benchmark of decode (docs/performance.md): wall time, throughput and peak
 * memory of decode and of `xxd -r` (the reference the target is set
 * against) on one large memory of random bytes (26 MiB by default,
 * BENCH_DECODE_MIB) written as a listing in every shape the tape format
 * allows (../shared/formats/tape-listing.md): each line end, the colon
 * separator, lower-case hex, 7- and 8-digit addresses, parity bits, a title,
 * the command echo, leader and fill.  decode and xxd run in pairs, in
 * alternating order, BENCH_REPS times (default 5) on each shape; the ratio
 * is the median of the pairs' ratios, with their spread, and the worst shape
 * is named.  Then the F8 listing of a drop (5 KiB of memory, 2 dumps).
 * Usage: bench_decode DECODE [WORKDIR]   (xxd is looked up on PATH) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"

#include "imd_frames.h"
#include "imd_listing.h"

static int write_file(const char *path, const char *text)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return -1;
    fputs(text, fp);
    return fclose(fp);
}

static const char *layout_text(const char *ram, const char *data)
{
    static char text[1024];
    snprintf(text, sizeof text,
             "[memory]\nram = %s\ndata = %s\nreserved =\n"
             "[scan]\nrate_hz = 10\nadc_bits = 12\nchannels = p q r ax ay az dp spare\n"
             "mux = 8 9 10 11 12 13 14 15\n"
             "[fault]\nregion = 0x0800-0x09FF\nchannels = r ax az\nthreshold_counts = 160\n"
             "added_counts = 256\n",
             ram, data);
    return text;
}

typedef struct shape {
    const char *name;
    imd_eol eol;
    imd_parity parity;
    int digits, colon, lower, title, leader;
} shape;

/* Shapes `xxd -r` does not read (lone CR: the file is one line to it; parity bits: not
 * hex digits to it), and what it needs first to read them */
static const char *xxd_needs(const shape *s)
{
    if (s->eol == IMD_EOL_CR)
        return "tr '\\r' '\\n'";
    if (s->parity != IMD_PARITY_NONE)
        return "tr '\\200-\\377' '\\000-\\177'";
    return NULL;
}

static int same_file(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int same = fa && fb;
    while (same) {
        int x = getc(fa), y = getc(fb);
        same = x == y;
        if (x == EOF)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

/* Every shape of the format; the first is the F8 monitor's, widened to 8 digits. */
static const shape shapes[] = {
    {"CR LF NUL, 8-digit addresses (F8 style)", IMD_EOL_CRLF_NUL, IMD_PARITY_NONE, 8, 0, 0, 0, 0},
    {"LF", IMD_EOL_LF, IMD_PARITY_NONE, 8, 0, 0, 0, 0},
    {"CR LF", IMD_EOL_CRLF, IMD_PARITY_NONE, 8, 0, 0, 0, 0},
    {"lone CR", IMD_EOL_CR, IMD_PARITY_NONE, 8, 0, 0, 0, 0},
    {"LF CR (an empty line after each)", IMD_EOL_LFCR, IMD_PARITY_NONE, 8, 0, 0, 0, 0},
    {"colon: ADDR: XX XX", IMD_EOL_CRLF_NUL, IMD_PARITY_NONE, 8, 1, 0, 0, 0},
    {"lower-case hex", IMD_EOL_CRLF_NUL, IMD_PARITY_NONE, 8, 0, 1, 0, 0},
    {"7-digit addresses", IMD_EOL_CRLF_NUL, IMD_PARITY_NONE, 7, 0, 0, 0, 0},
    {"even parity", IMD_EOL_CRLF_NUL, IMD_PARITY_EVEN, 8, 0, 0, 0, 0},
    {"mark parity", IMD_EOL_CRLF_NUL, IMD_PARITY_MARK, 8, 0, 0, 0, 0},
    {"title, command echo, leader and fill", IMD_EOL_CRLF_NUL, IMD_PARITY_NONE, 8, 0, 0, 1, 1},
    {"issue 15's: colon, CR LF, title, echo", IMD_EOL_CRLF, IMD_PARITY_NONE, 8, 1, 0, 1, 0},
};
enum { NSHAPES = sizeof shapes / sizeof shapes[0] };

typedef struct job {
    const char *layout, *listing;
    const shape *shape;
} job;

static int make_shape(void *arg)
{
    const job *j = arg;
    imd_listing_style st = imd_listing_style_f8();
    st.copies = 1;
    st.eol = j->shape->eol;
    st.parity = j->shape->parity;
    st.addr_digits = j->shape->digits;
    st.colon = j->shape->colon;
    st.lower = j->shape->lower;
    st.title = j->shape->title ? "DROP 99  14 DEC 26  2100  BENCHMARK" : NULL;
    st.prompt = j->shape->title;
    st.leader = j->shape->leader ? 40 : 0;
    st.fill = j->shape->leader ? 6 : 0;
    return bench_write_listing(j->layout, j->listing, &st, 0, 0, 0, 15, NULL);
}

static int make_f8(void *arg)
{
    const job *j = arg;
    return bench_make_listing(j->layout, j->listing, 2, 4, 2048, 1500, 0.01, NULL);
}

static double file_mb(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return 0;
    fseek(fp, 0, SEEK_END);
    double mb = (double)ftell(fp) / 1e6;
    fclose(fp);
    return mb;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_decode DECODE [WORKDIR]\n");
        return 2;
    }
    if (!getenv("BENCH_NO_HEADER"))
        bench_header();
    char *decode = argv[1];
    const char *dir = argc > 2 ? argv[2] : "/tmp";
    const char *mib_env = getenv("BENCH_DECODE_MIB");
    char *mib_end = NULL;
    long mib = mib_env ? strtol(mib_env, &mib_end, 10) : 26;
    if ((mib_env && (mib_end == mib_env || *mib_end)) || mib < 1 || mib > 200)
        mib = 26; /* not a number of MiB it takes */
    char big_layout[512], big[512], f8_layout[512], f8[512], ram[64], data[64], ref[512],
        fixed[512], fix_cmd[1024];
    snprintf(ref, sizeof ref, "%s/bench-xxd-ref.bin", dir);
    snprintf(fixed, sizeof fixed, "%s/bench-xxd-fixed.bin", dir);
    snprintf(big_layout, sizeof big_layout, "%s/bench-big.ini", dir);
    snprintf(big, sizeof big, "%s/bench-big.lst", dir);
    snprintf(f8_layout, sizeof f8_layout, "%s/bench-f8.ini", dir);
    snprintf(f8, sizeof f8, "%s/bench-f8.lst", dir);
    snprintf(ram, sizeof ram, "0x00000000-0x%08lX", 2 * mib * 1048576 - 1);
    snprintf(data, sizeof data, "0x00000000-0x%08lX", mib * 1048576 - 1);
    if (write_file(big_layout, layout_text(ram, data)) ||
        write_file(f8_layout, layout_text("0x0000-0x13FF", "0x00E0-0x13FF"))) {
        fprintf(stderr, "bench: cannot write the layouts in %s\n", dir);
        return 1;
    }
    int reps = bench_reps(5), bad = 0, worst = -1, worst_job = -1, have_xxd = 1;
    double worst_ratio = 0, worst_job_ratio = 0;
    for (int s = 0; s < NSHAPES; s++) {
        job j = {big_layout, big, &shapes[s]};
        if (bench_in_child(make_shape, &j) != 0) {
            fprintf(stderr, "bench: cannot write the listing in %s\n", dir);
            return 1;
        }
        char *dec[] = {decode, "-q", "-l", big_layout, big, NULL};
        char *xxd[] = {"xxd", "-r", big, "/dev/null", NULL};
        bench_pairs pr = bench_paired(dec, xxd, reps);
        bad |= pr.bad;
        have_xxd &= pr.have_b;
        double mb = file_mb(big);
        char label[96];
        snprintf(label, sizeof label, "%s, %ld MiB", shapes[s].name, mib);
        bench_row("decode", label, mb, "MB", pr.a_s, pr.a_rss);
        if (have_xxd) {
            bench_row("xxd -r", "the same listing", mb, "MB", pr.b_s, pr.b_rss);
            printf("#   decode / xxd -r: %.2f (median of %d pairs, %.2f-%.2f; CPU time: %.2f; "
                   "target: 2 or more)\n",
                   pr.ratio, reps, pr.lo, pr.hi, pr.cpu_ratio);
            if (worst < 0 || pr.ratio < worst_ratio)
                worst = s, worst_ratio = pr.ratio;
            if (s == 0) { /* the memory as xxd reads it, to check the shapes it needs help with */
                char *keep[] = {"xxd", "-r", big, ref, NULL};
                bad |= bench_exec(keep, NULL, NULL).status != 0;
            }
            const char *needs = xxd_needs(&shapes[s]);
            if (needs) {
                /* xxd -r wrote garbage or nothing: the job compared is xxd's with the help it
                 * needs, checked to give the memory it gives from the F8 shape */
                snprintf(fix_cmd, sizeof fix_cmd, "%s < \"$0\" | xxd -r - \"$1\"", needs);
                char *fix[] = {"sh", "-c", fix_cmd, big, fixed, NULL};
                bench_run once = bench_exec(fix, NULL, NULL);
                int same = once.status == 0 && same_file(ref, fixed);
                char *fix_null[] = {"sh", "-c", fix_cmd, big, "/dev/null", NULL};
                bench_pairs pf = bench_paired(dec, fix_null, reps);
                bad |= pf.bad;
                bench_row("xxd -r", needs, mb, "MB", pf.b_s, pf.b_rss);
                printf("#   decode / (%s | xxd -r): %.2f (median of %d pairs, %.2f-%.2f; CPU "
                       "time: %.2f); its memory %s xxd's of the F8 shape\n",
                       needs, pf.ratio, reps, pf.lo, pf.hi, pf.cpu_ratio,
                       same ? "the same as" : "DIFFERS from");
                if (worst_job < 0 || (same && pf.ratio < worst_job_ratio))
                    worst_job = s, worst_job_ratio = pf.ratio;
            } else if (worst_job < 0 || pr.ratio < worst_job_ratio) {
                worst_job = s, worst_job_ratio = pr.ratio;
            }
        }
    }
    remove(ref);
    remove(fixed);
    if (have_xxd && worst >= 0) {
        printf("#   worst shape: %s, %.2f times xxd -r (target: 2 or more)\n", shapes[worst].name,
               worst_ratio);
        printf("#   worst shape where xxd does the job (with tr first where it needs it): %s, "
               "%.2f times (target: 2 or more)\n",
               shapes[worst_job].name, worst_job_ratio);
    }
    else
        printf("#   no xxd on PATH: no ratios\n");
    remove(big);
    /* the drop listing is small: 50 runs, the mean */
    job j = {f8_layout, f8, NULL};
    if (bench_in_child(make_f8, &j) != 0)
        return 1;
    char *dec_f8[] = {decode, "-q", "-l", f8_layout, f8, NULL};
    double t0 = bench_now(), rss = 0;
    int status = 0;
    for (int i = 0; i < 50; i++) {
        bench_run r = bench_exec(dec_f8, NULL, NULL);
        rss = r.rss_mb > rss ? r.rss_mb : rss;
        status |= r.status;
    }
    bench_row("decode", "F8 drop listing (5 KiB memory, 2 dumps)", file_mb(f8), "MB",
              (bench_now() - t0) / 50, rss);
    if (bad || status)
        fprintf(stderr, "bench_decode: decode failed\n");
    remove(f8);
    remove(big_layout);
    remove(f8_layout);
    return bad == 0 && status == 0 ? 0 : 1;
}
