/* The fuzz harnesses' shared part: every harness defines
 * LLVMFuzzerTestOneInput; built with clang's libFuzzer it is fuzzed, built
 * with replay.c it replays the corpus (a regression test in CTest). */
#ifndef IMD_FUZZ_H
#define IMD_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The input as a file: the readers under test take paths. */
static inline const char *fuzz_file(const uint8_t *data, size_t size, const char *suffix)
{
    static char path[256];
    snprintf(path, sizeof path, "/tmp/imd-fuzz-%ld%s", (long)getpid(), suffix);
    FILE *fp = fopen(path, "wb");
    if (!fp)
        return NULL;
    fwrite(data, 1, size, fp);
    fclose(fp);
    return path;
}

#endif
