/* Benchmark of fftspec (docs/performance.md): the spectrum of one column of
 * 2^20 and of 10^7 samples, reading the CSV and writing f and the PSD,
 * beside NumPy/SciPy doing the same (bench/scipy_periodogram.py: loadtxt,
 * scipy.signal.periodogram, savetxt).
 * Usage: bench_fftspec FFTSPEC SCRIPT [WORKDIR] */
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Run argv with stdout to /dev/null; wall time, peak RSS, status. */
static double run(char *const argv[], double *rss_mb, int *status)
{
    double t0 = now();
    pid_t pid = fork();
    if (pid == 0) {
        int null = open("/dev/null", O_WRONLY);
        dup2(null, 1);
        dup2(null, 2);
        execvp(argv[0], argv);
        _exit(127);
    }
    int st;
    struct rusage ru;
    wait4(pid, &st, 0, &ru);
    *rss_mb = (double)ru.ru_maxrss / 1024;
    *status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return now() - t0;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_fftspec FFTSPEC SCRIPT [WORKDIR]\n");
        return 2;
    }
    const char *dir = argc > 3 ? argv[3] : "/tmp";
    const long sizes[] = {1L << 20, 10000000L};
    printf("%-34s %10s %9s %10s %12s %7s\n", "run", "samples", "file_MB", "wall_s", "peak_RSS_MB",
           "status");
    int bad = 0;
    for (int z = 0; z < 2; z++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/bench-fftspec-%ld.csv", dir, sizes[z]);
        FILE *fp = fopen(path, "w");
        if (!fp)
            return 1;
        fprintf(fp, "#@ rate_hz 10\nt_s,x_V\n");
        unsigned long long lcg = 12345;
        for (long i = 0; i < sizes[z]; i++) {
            lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
            double noise = (double)(lcg >> 11) / 9007199254740992.0 - 0.5;
            double t = (double)i / 10;
            fprintf(fp, "%.1f,%.9g\n", t, sin(2 * M_PI * 0.2 * t) + 0.3 * sin(2 * M_PI * 1.7 * t) + 0.1 * noise);
        }
        long bytes = ftell(fp);
        fclose(fp);
        double rss, wall;
        int st;
        char *ours[] = {argv[1], "-q", "--quantities", "psd", "-c", "x_V", path, NULL};
        wall = run(ours, &rss, &st);
        bad |= st != 0;
        char label[64];
        snprintf(label, sizeof label, "fftspec --quantities psd");
        printf("%-34s %10ld %9.1f %10.3f %12.1f %7d\n", label, sizes[z], (double)bytes / 1e6, wall, rss, st);
        /* Debian's python3, where python3-numpy and python3-scipy install */
        char *python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
        char *theirs[] = {python, argv[2], path, NULL};
        double wall2 = run(theirs, &rss, &st);
        printf("%-34s %10ld %9.1f %10.3f %12.1f %7d%s\n", "numpy loadtxt + scipy periodogram",
               sizes[z], (double)bytes / 1e6, wall2, rss, st,
               st ? "   (python3-numpy, python3-scipy installed?)" : "");
        if (st == 0)
            printf("%-34s %10s %9s %10.2f\n", "  speed-up of fftspec", "", "", wall2 / wall);
        remove(path);
    }
    return bad;
}
