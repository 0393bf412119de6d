/* Benchmark of calib (docs/performance.md): readings per second
 *   - of the curve work alone: Table C4.9 and the hysteresis inversion of the
 *     six inertial channels of the post-trial set, on swinging signals;
 *   - of the tool, CSV in and out, on a long codes stream.
 * Usage: bench_calib CALIB CALIB_DIR [WORKDIR] */
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "imd_calib.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_calib CALIB CALIB_DIR [WORKDIR]\n");
        return 2;
    }
    gsl_set_error_handler_off();
    char path[1024];
    snprintf(path, sizeof path, "%s/post-trial.ini", argv[2]);
    imd_calib_set set;
    imd_err err = {0};
    if (imd_calib_read(&set, path, &err)) {
        fprintf(stderr, "bench: %s\n", err.msg);
        return 1;
    }
    static const char *names[] = {"p", "q", "r", "ax", "ay", "az"};
    static const int mux[] = {8, 9, 10, 11, 12, 13};
    enum { FRAMES = 2000000 };
    int *codes = malloc(sizeof(int) * FRAMES * 6);
    for (int k = 0; k < FRAMES; k++) /* a 0.23 Hz swing of +-600 codes about mid-scale */
        for (int c = 0; c < 6; c++)
            codes[k * 6 + c] = 2064 + (int)lround(600 * sin(2 * M_PI * 0.23 * k / 10.0 + c));
    imd_hysteresis h[6];
    imd_sensor *s[6];
    for (int c = 0; c < 6; c++) {
        imd_hysteresis_init(&h[c]);
        s[c] = imd_calib_sensor(&set, names[c]);
    }
    double t0 = now(), sum = 0;
    long out_of_range = 0;
    for (int k = 0; k < FRAMES; k++)
        for (int c = 0; c < 6; c++) {
            double v, v2;
            out_of_range += imd_sensor_convert(s[c], &h[c], imd_calib_volts(&set, mux[c], codes[k * 6 + c]),
                                               &v, &v2) != 0;
            sum += v;
        }
    double dt = now() - t0;
    printf("%-46s %12s %10s %14s\n", "run", "readings", "wall_s", "readings_per_s");
    printf("%-46s %12d %10.3f %14.3g   (checksum %.6g, %ld out of range)\n",
           "curve work (C4.9 + hysteresis inversion)", FRAMES * 6, dt, FRAMES * 6 / dt, sum,
           out_of_range);

    /* the tool on a long stream, I/O included */
    const char *dir = argc > 3 ? argv[3] : "/tmp";
    char stream[1024];
    snprintf(stream, sizeof stream, "%s/bench-calib.csv", dir);
    FILE *fp = fopen(stream, "w");
    if (!fp)
        return 1;
    fprintf(fp, "#@ rate_hz 10\n#@ channels p q r ax ay az dp spare\n#@ mux 8 9 10 11 12 13 14 15\n"
                "t_s,p_code,q_code,r_code,ax_code,ay_code,az_code,dp_code,spare_code,flags\n");
    enum { ROWS = 1000000 };
    for (int k = 0; k < ROWS; k++) {
        const int *c = codes + (size_t)k * 6;
        fprintf(fp, "%g,%d,%d,%d,%d,%d,%d,%d,2065,\n", k / 10.0, c[0], c[1], c[2], c[3], c[4],
                c[5], 2100 + k % 500);
    }
    fclose(fp);
    free(codes); /* the child's peak RSS must not count the parent's pages */
    codes = NULL;
    t0 = now();
    pid_t pid = fork();
    if (pid == 0) {
        int in = open(stream, O_RDONLY), null = open("/dev/null", O_WRONLY);
        dup2(in, 0);
        dup2(null, 1);
        dup2(null, 2);
        execl(argv[1], argv[1], "-q", "--calib-dir", argv[2], (char *)NULL);
        _exit(127);
    }
    int status;
    struct rusage ru;
    wait4(pid, &status, 0, &ru);
    dt = now() - t0;
    printf("%-46s %12d %10.3f %14.3g   (peak RSS %.1f MB, status %d)\n",
           "calib tool, CSV in and out, 1e6 frames", ROWS * 8, dt, ROWS * 8 / dt,
           (double)ru.ru_maxrss / 1024, WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    remove(stream);
    free(codes);
    imd_calib_free(&set);
    return 0;
}
