/* Benchmark of decode (docs/performance.md): prints wall time, throughput
 * and peak memory for
 *   - a large listing: a 26 MiB memory with 8-digit addresses, ~100 MB of text,
 *   - xxd -r on the same listing, the reference the target is set against,
 *   - the F8 listing of a drop: 5 KiB of memory, main dump and copy.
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

static int make_both(void *arg)
{
    char **paths = arg;
    return bench_make_listing(paths[0], paths[1], 1, 8, 2048, 1500, 0.01, NULL) ||
           bench_make_listing(paths[2], paths[3], 2, 4, 2048, 1500, 0.01, NULL);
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

static bench_run best_of(int n, char *const argv[])
{
    bench_run best = bench_exec(argv, NULL, NULL);
    for (int i = 1; i < n; i++) {
        bench_run r = bench_exec(argv, NULL, NULL);
        if (r.wall_s < best.wall_s)
            best = r;
    }
    return best;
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
    char big_layout[512], big[512], f8_layout[512], f8[512];
    snprintf(big_layout, sizeof big_layout, "%s/bench-big.ini", dir);
    snprintf(big, sizeof big, "%s/bench-big.lst", dir);
    snprintf(f8_layout, sizeof f8_layout, "%s/bench-f8.ini", dir);
    snprintf(f8, sizeof f8, "%s/bench-f8.lst", dir);
    char *paths[4] = {big_layout, big, f8_layout, f8};
    if (write_file(big_layout, layout_text("0x00000000-0x01FFFFFF", "0x00000000-0x019FFFFF")) ||
        write_file(f8_layout, layout_text("0x0000-0x13FF", "0x00E0-0x13FF")) ||
        bench_in_child(make_both, paths) != 0) {
        fprintf(stderr, "bench: cannot write the inputs in %s\n", dir);
        return 1;
    }
    char *dec_big[] = {decode, "-q", "-l", big_layout, big, NULL};
    bench_run d = best_of(3, dec_big);
    bench_row("decode", "listing, 26 MiB memory, 8-digit addresses", file_mb(big), "MB", d.wall_s,
              d.rss_mb);
    char *xxd[] = {"xxd", "-r", big, "/dev/null", NULL};
    bench_run x = best_of(3, xxd);
    bench_row("xxd -r", "the same listing (the reference)", file_mb(big), "MB", x.wall_s, x.rss_mb);
    /* the drop listing is small: 50 runs, the mean */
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
    if (x.status == 0)
        printf("#   decode throughput / xxd -r throughput: %.2f (target: 2 or more)\n",
               x.wall_s / d.wall_s);
    if (d.status || status)
        fprintf(stderr, "bench_decode: decode failed\n");
    remove(big);
    remove(f8);
    remove(big_layout);
    remove(f8_layout);
    return d.status == 0 && status == 0 ? 0 : 1;
}
