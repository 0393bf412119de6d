/* Benchmark of hostile inputs (docs/quality.md, docs/performance.md): what an
 * enormous or endless input costs before it is read or refused.
 *   - fftspec on a stream of 100,000 columns (one analysed): read in n log n
 *     (the pairwise check of the names took 27 s);
 *   - fftspec given a 100 MB line: refused at 4 MiB (it took 4.6 s and 394 MB);
 *   - decode given 0.8 MB of "00E0 00" lines: refused at the 17th dump (each
 *     line was a dump: 32 s and 570 MB);
 *   - decode given /dev/zero: refused after 17.25 MiB (it never ended).
 * Each row's status is checked: the first must succeed, the others be refused (3).
 * Usage: bench_hostile TOOLS_DIR [WORKDIR] */
#include <stdio.h>
#include <stdlib.h>

#include "bench.h"

static int make_wide(void *path)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return -1;
    fputs("t_s", fp);
    for (int i = 0; i < 100000; i++)
        fprintf(fp, ",c%d_m", i);
    for (int k = 0; k < 4; k++) {
        fprintf(fp, "\n%g", k / 10.0);
        for (int i = 0; i < 100000; i++)
            fprintf(fp, ",%d", (i + k) % 3);
    }
    fputs("\n", fp);
    return fclose(fp);
}

static int make_long_line(void *path)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return -1;
    for (int i = 0; i < 100000000; i++)
        putc('a', fp);
    fputs("\n0\n", fp);
    return fclose(fp);
}

static int make_dumps(void *path)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return -1;
    for (int i = 0; i < 100000; i++)
        fputs("00E0 00\n", fp);
    return fclose(fp);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_hostile TOOLS_DIR [WORKDIR]\n");
        return 2;
    }
    if (!getenv("BENCH_NO_HEADER"))
        bench_header();
    const char *dir = argc > 2 ? argv[2] : "/tmp";
    char fftspec[1024], decode[1024], wide[1024], line[1024], dumps[1024];
    snprintf(fftspec, sizeof fftspec, "%s/fftspec", argv[1]);
    snprintf(decode, sizeof decode, "%s/decode", argv[1]);
    snprintf(wide, sizeof wide, "%s/bench-hostile-wide.csv", dir);
    snprintf(line, sizeof line, "%s/bench-hostile-line.csv", dir);
    snprintf(dumps, sizeof dumps, "%s/bench-hostile-dumps.lst", dir);
    if (bench_in_child(make_wide, wide) || bench_in_child(make_long_line, line) ||
        bench_in_child(make_dumps, dumps))
        return 1;
    int bad = 0;
    char *a[] = {fftspec, "-q", "-c", "c99999_m", wide, NULL};
    bench_run r = bench_exec(a, NULL, NULL);
    bad |= r.status != 0;
    bench_row("fftspec", "stream of 100,000 columns, one analysed", 1e5, "columns", r.wall_s,
              r.rss_mb);
    char *b[] = {fftspec, line, NULL};
    r = bench_exec(b, NULL, NULL);
    bad |= r.status != 3;
    bench_row("fftspec", "a 100 MB line: refused at 4 MiB", 100, "MB", r.wall_s, r.rss_mb);
    char *c[] = {decode, "-q", dumps, NULL};
    r = bench_exec(c, NULL, NULL);
    bad |= r.status != 3;
    bench_row("decode", "0.8 MB of '00E0 00' lines: refused at the 17th dump", 0.8, "MB",
              r.wall_s, r.rss_mb);
    char *d[] = {decode, "-q", NULL};
    r = bench_exec(d, "/dev/zero", NULL);
    bad |= r.status != 3;
    bench_row("decode", "/dev/zero: refused after 17.25 MiB", 18.09, "MB", r.wall_s, r.rss_mb);
    remove(wide);
    remove(line);
    remove(dumps);
    if (bad)
        printf("#   a tool did not end as it should (bench_hostile checks each status)\n");
    return bad;
}
