/* Benchmark of the whole reduction (docs/performance.md): decode | calib |
 * fftspec (the Pitot low-pass) | kin, stage by stage through files, on the
 * bundled drop listing, beside bench/numpy_chain.py doing the same reduction
 * with NumPy and SciPy (in pairs, in alternating order, BENCH_REPS times,
 * default 5: the median ratio and its spread); and but for kin on a long
 * record (a 16 MiB memory, 1.4 million frames).
 * Usage: bench_pipeline TOOLS_DIR DEMO_LISTING CALIB_DIR [WORKDIR [NUMPY_CHAIN]] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench.h"
#include "imd_frames.h"
#include "imd_listing.h"

static int write_text(const char *path, const char *text)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return -1;
    fputs(text, fp);
    return fclose(fp);
}

/* A long record of smooth codes about the converter's mid-scale. */
typedef struct long_job {
    const char *layout, *listing;
} long_job;

static int make_long(void *arg)
{
    const long_job *job = arg;
    return bench_make_listing(job->layout, job->listing, 1, 8, 2064, 300, 0.02, NULL);
}

/* The stages' wall times of one run, in *total, and their CPU times, in *cpu
 * (and each stage's row when `what`); 0 when every stage ran as it should. */
static int pipeline(const char *tools, const char *listing, const char *layout,
                    const char *calib_dir, const char *dir, const char *what, double frames,
                    const char *drop, double *total, double *cpu)
{
    char decode[1024], calib[1024], fftspec[1024], codes[1024], si[1024], filtered[1024];
    snprintf(decode, sizeof decode, "%s/decode", tools);
    snprintf(calib, sizeof calib, "%s/calib", tools);
    snprintf(fftspec, sizeof fftspec, "%s/fftspec", tools);
    snprintf(codes, sizeof codes, "%s/bench-codes.csv", dir);
    snprintf(si, sizeof si, "%s/bench-si.csv", dir);
    snprintf(filtered, sizeof filtered, "%s/bench-filtered.csv", dir);
    char *d[] = {decode, "-q", "-l", (char *)layout, (char *)listing, NULL};
    char *c[] = {calib, "-q", "--calib-dir", (char *)calib_dir, "--dp-zero", "0.1", codes, NULL};
    char *f[] = {fftspec, "-q", "-m", "filter", "--lowpass", "dp_mmH2O=2.5", si, NULL};
    bench_run rd = bench_exec(d, NULL, codes);
    bench_run rc = bench_exec(c, NULL, si);
    bench_run rf = bench_exec(f, NULL, filtered);
    char kin[1024];
    snprintf(kin, sizeof kin, "%s/kin", tools);
    char *k[] = {kin, "-q", "--drop", (char *)drop, filtered, NULL};
    bench_run rk = {0};
    if (drop)
        rk = bench_exec(k, NULL, NULL);
    if (total)
        *total = rd.wall_s + rc.wall_s + rf.wall_s + rk.wall_s;
    if (cpu)
        *cpu = rd.cpu_s + rc.cpu_s + rf.cpu_s + rk.cpu_s;
    remove(codes);
    remove(si);
    remove(filtered);
    /* decode exits 1 where readings are missing; the demo has none */
    int bad = rd.status != 0 || rc.status > 1 || rf.status != 0 || rk.status > 1;
    if (!what)
        return bad;
    char label[96];
    snprintf(label, sizeof label, "%s: decode", what);
    bench_row("pipeline", label, frames, "frames", rd.wall_s, rd.rss_mb);
    snprintf(label, sizeof label, "%s: calib", what);
    bench_row("pipeline", label, frames, "frames", rc.wall_s, rc.rss_mb);
    snprintf(label, sizeof label, "%s: fftspec --lowpass dp_mmH2O=2.5", what);
    bench_row("pipeline", label, frames, "frames", rf.wall_s, rf.rss_mb);
    if (drop) {
        snprintf(label, sizeof label, "%s: kin", what);
        bench_row("pipeline", label, frames, "frames", rk.wall_s, rk.rss_mb);
    }
    snprintf(label, sizeof label, "%s: all stages", what);
    bench_row("pipeline", label, frames, "frames", rd.wall_s + rc.wall_s + rf.wall_s + rk.wall_s, 0);
    return bad;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: bench_pipeline TOOLS_DIR DEMO_LISTING CALIB_DIR [WORKDIR "
                        "[NUMPY_CHAIN]]\n");
        return 2;
    }
    const char *dir = argc > 4 ? argv[4] : "/tmp";
    if (!getenv("BENCH_NO_HEADER"))
        bench_header();
    char f8[1024], big_layout[1024], big[1024];
    snprintf(f8, sizeof f8, "%s/f8-layout.ini", argv[3]);
    char drop[1024];
    snprintf(drop, sizeof drop, "%s", argv[2]);
    char *dot = strrchr(drop, '.');
    if (dot)
        snprintf(dot, sizeof drop - (size_t)(dot - drop), ".ini"); /* the demo's configuration */
    int bad = pipeline(argv[1], argv[2], f8, argv[3], dir, "one drop (demo, 408 frames)", 408,
                       drop, NULL, NULL);
    if (argc > 5) { /* the NumPy/SciPy reduction of the same drop, paired */
        char *python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
        char set[1024], out[1024];
        snprintf(set, sizeof set, "%s/post-trial.ini", argv[3]);
        snprintf(out, sizeof out, "%s/bench-numpy-chain.csv", dir);
        char *theirs[] = {python, argv[5], argv[2], f8, set, drop, "0.1", NULL};
        int reps = bench_reps(5), have = 1;
        double ours[99] = {0}, peer[99] = {0}, ratio[99] = {0}, cpu[99] = {0}, rss = 0;
        for (int r = 0; r < reps; r++) {
            bench_run b = {0};
            if (r % 2)
                b = bench_exec(theirs, NULL, out);
            double ours_cpu = 0;
            bad |= pipeline(argv[1], argv[2], f8, argv[3], dir, NULL, 408, drop, &ours[r],
                            &ours_cpu);
            if (!(r % 2))
                b = bench_exec(theirs, NULL, out);
            have &= b.status == 0;
            peer[r] = b.wall_s, ratio[r] = b.wall_s / ours[r];
            cpu[r] = ours_cpu > 0 ? b.cpu_s / ours_cpu : 0;
            rss = b.rss_mb > rss ? b.rss_mb : rss;
        }
        remove(out);
        if (have) {
            double lo = ratio[0], hi = ratio[0];
            for (int r = 1; r < reps; r++) {
                lo = ratio[r] < lo ? ratio[r] : lo;
                hi = ratio[r] > hi ? ratio[r] : hi;
            }
            bench_row("pipeline", "one drop: all stages (median of the pairs)", 408, "frames",
                      bench_median(ours, reps), 0);
            bench_row("numpy", "the same drop: bench/numpy_chain.py", 408, "frames",
                      bench_median(peer, reps), rss);
            printf("#   the chain is %.1f times as fast (median of %d pairs, %.1f-%.1f; CPU time: "
                   "%.1f; target: 40 or more)\n",
                   bench_median(ratio, reps), reps, lo, hi, bench_median(cpu, reps));
        } else {
            printf("#   no NumPy/SciPy reference (Debian: python3-numpy python3-scipy)\n");
        }
    }
    snprintf(big_layout, sizeof big_layout, "%s/bench-long.ini", dir);
    snprintf(big, sizeof big, "%s/bench-long.lst", dir);
    uint64_t frames = 0;
    if (write_text(big_layout, "[memory]\nram = 0x00000000-0x00FFFFFF\ndata = 0x00000000-0x00FFFFFF\n"
                               "reserved =\n[scan]\nrate_hz = 10\nadc_bits = 12\n"
                               "channels = p q r ax ay az dp spare\nmux = 8 9 10 11 12 13 14 15\n"
                               "[fault]\nregion = 0x0800-0x09FF\nchannels = r ax az\n"
                               "threshold_counts = 160\nadded_counts = 256\n") ||
        bench_in_child(make_long, &(long_job){big_layout, big}) != 0) {
        fprintf(stderr, "bench_pipeline: cannot write the long record in %s\n", dir);
        return 1;
    }
    imd_layout L;
    imd_err err = {0};
    if (imd_layout_read(&L, big_layout, &err) == IMD_OK)
        frames = imd_frame_geometry_of(&L).frames;
    /* kin at ~16 k samples/s would take 90 s here: bench_kin times it on an hour */
    bad |= pipeline(argv[1], big, big_layout, argv[3], dir, "long record (16 MiB memory)",
                    (double)frames, NULL, NULL, NULL);
    remove(big);
    remove(big_layout);
    return bad;
}
