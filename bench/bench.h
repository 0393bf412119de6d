/* What the benchmark programs share: running a command with its standard
 * streams redirected, measuring its wall time and peak RSS, and printing one
 * row of the common table:
 *   tool  input  size  wall_s  throughput  peak_RSS_MB */
#ifndef IMD_BENCH_H
#define IMD_BENCH_H

#include <fcntl.h>
#include <math.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "imd_frames.h"
#include "imd_listing.h"

typedef struct bench_run {
    double wall_s, rss_mb;
    int status;
    double cpu_s; /* the child's user and system time, which a loaded machine does not inflate */
} bench_run;

static inline double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* argv with stdin from `in` (NULL: /dev/null) and stdout to `out` (NULL:
 * /dev/null); stderr to /dev/null.  posix_spawn (a vfork in glibc) copies no
 * pages of this process, so the child's peak RSS is its own. */
static inline bench_run bench_exec(char *const argv[], const char *in, const char *out)
{
    extern char **environ;
    bench_run r = {0, 0, -1, 0};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, in ? in : "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, out ? out : "/dev/null",
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    double t0 = bench_now();
    pid_t pid;
    int rc = posix_spawnp(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    int st;
    struct rusage ru;
    if (rc != 0 || wait4(pid, &st, 0, &ru) < 0)
        return r;
    r.wall_s = bench_now() - t0;
    r.rss_mb = (double)ru.ru_maxrss / 1024;
    r.cpu_s = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
              (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

/* What a stream writer run by bench_in_child is given: the path, the rows. */
typedef struct bench_job {
    const char *path;
    long n;
} bench_job;

/* Run fn(arg) in a child process and return its result: inputs are made
 * there, so that this process stays small.  (A spawned command's peak RSS
 * counts the pages of its parent until it execs, even with vfork.) */
static inline int bench_in_child(int (*fn)(void *), void *arg)
{
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0)
        _exit(fn(arg) == 0 ? 0 : 1);
    int st;
    if (pid < 0 || waitpid(pid, &st, 0) < 0)
        return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* A listing of the layout's data in `style`: smooth made-up codes, mid +
 * amplitude sin(step k + c), or (seed != 0) random bytes (bench_decode,
 * bench_pipeline).  0 on success. */
static inline int bench_write_listing(const char *layout_path, const char *listing_path,
                                      const imd_listing_style *style, int mid, double amplitude,
                                      double step, uint64_t seed, uint64_t *nframes)
{
    imd_layout L;
    imd_err err = {0};
    if (imd_layout_read(&L, layout_path, &err) != IMD_OK) {
        fprintf(stderr, "bench: %s\n", err.msg);
        return -1;
    }
    uint64_t frames = imd_frame_geometry_of(&L).frames, n = frames * (uint64_t)L.nchannels;
    uint64_t size = L.ram.last - L.ram.first + 1;
    int *codes = seed ? NULL : malloc(sizeof(int) * n);
    uint8_t *ram = calloc(size, 1);
    int rc = -1;
    if ((codes || seed) && ram) {
        if (seed) {
            for (uint64_t i = 0; i < size; i++) { /* splitmix64, a byte at a time */
                uint64_t z = (seed += 0x9E3779B97F4A7C15ULL);
                z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
                z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
                ram[i] = (uint8_t)((z ^ (z >> 31)) >> 56);
            }
        } else {
            for (uint64_t i = 0; i < n; i++) {
                uint64_t k = i / (uint64_t)L.nchannels, c = i % (uint64_t)L.nchannels;
                codes[i] = mid + (int)lround(amplitude * sin(step * (double)k + (double)c));
            }
            imd_pack_frames(&L, codes, frames, ram, NULL);
        }
        FILE *fp = fopen(listing_path, "wb");
        rc = fp && imd_listing_write(fp, &L, ram, style, NULL) == IMD_OK ? 0 : -1;
        if (fp && fclose(fp) != 0)
            rc = -1;
    }
    free(codes);
    free(ram);
    if (nframes)
        *nframes = frames;
    return rc;
}

/* The F8 style (CR LF NUL) with `copies` dumps and `digits`-digit addresses. */
static inline int bench_make_listing(const char *layout_path, const char *listing_path,
                                     int copies, int digits, int mid, double amplitude,
                                     double step, uint64_t *nframes)
{
    imd_listing_style style = imd_listing_style_f8();
    style.copies = copies;
    style.addr_digits = digits;
    return bench_write_listing(layout_path, listing_path, &style, mid, amplitude, step, 0,
                               nframes);
}

/* The median of n values (sorted in place). */
static inline double bench_median(double *v, int n)
{
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && v[j] < v[j - 1]; j--) {
            double t = v[j];
            v[j] = v[j - 1];
            v[j - 1] = t;
        }
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

/* Repetitions of paired runs: BENCH_REPS, or `dflt`. */
static inline int bench_reps(int dflt)
{
    const char *e = getenv("BENCH_REPS");
    int n = e ? atoi(e) : dflt;
    return n >= 1 && n <= 99 ? n : dflt;
}

/* The median wall times and RSS of `a` and `b` run in pairs, in alternating
 * order, `reps` times (at most 99), and the median of the pairs' ratios
 * b / a with their spread; bad: a failed; have_b: b ran every time. */
typedef struct bench_pairs {
    double a_s, b_s, ratio, lo, hi, a_rss, b_rss;
    int bad, have_b;
    double cpu_ratio; /* the median of the pairs' CPU-time ratios, which load inflates less */
} bench_pairs;

static inline bench_pairs bench_paired(char *const a[], char *const b[], int reps)
{
    double ta[99] = {0}, tb[99] = {0}, ratio[99] = {0}, cpu[99] = {0};
    bench_pairs p = {0, 0, 0, 0, 0, 0, 0, 0, 1, 0};
    for (int r = 0; r < reps; r++) {
        bench_run x, y;
        if (r % 2) {
            y = bench_exec(b, NULL, NULL);
            x = bench_exec(a, NULL, NULL);
        } else {
            x = bench_exec(a, NULL, NULL);
            y = bench_exec(b, NULL, NULL);
        }
        p.bad |= x.status != 0;
        p.have_b &= y.status == 0;
        ta[r] = x.wall_s, tb[r] = y.wall_s, ratio[r] = y.wall_s / x.wall_s;
        cpu[r] = x.cpu_s > 0 ? y.cpu_s / x.cpu_s : 0;
        p.a_rss = x.rss_mb > p.a_rss ? x.rss_mb : p.a_rss;
        p.b_rss = y.rss_mb > p.b_rss ? y.rss_mb : p.b_rss;
    }
    p.lo = p.hi = ratio[0];
    for (int r = 1; r < reps; r++) {
        p.lo = ratio[r] < p.lo ? ratio[r] : p.lo;
        p.hi = ratio[r] > p.hi ? ratio[r] : p.hi;
    }
    p.a_s = bench_median(ta, reps);
    p.b_s = bench_median(tb, reps);
    p.ratio = bench_median(ratio, reps);
    p.cpu_ratio = bench_median(cpu, reps);
    return p;
}

static inline void bench_header(void)
{
    printf("%-9s %-56s %17s %9s %22s %11s\n", "tool", "input", "size", "wall_s", "throughput",
           "peak_RSS_MB");
}

/* size and throughput in `unit` (MB, frames, readings, samples) */
static inline void bench_row(const char *tool, const char *input, double size, const char *unit,
                             double wall_s, double rss_mb)
{
    char s[32], t[32], m[16];
    snprintf(s, sizeof s, "%.4g %s", size, unit);
    snprintf(t, sizeof t, "%.4g %s/s", size / wall_s, unit);
    if (rss_mb > 0)
        snprintf(m, sizeof m, "%.1f", rss_mb);
    else
        snprintf(m, sizeof m, "-");
    printf("%-9s %-56s %17s %9.3f %22s %11s\n", tool, input, s, wall_s, t, m);
    fflush(stdout);
}

#endif
