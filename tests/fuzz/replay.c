/* Replays corpus files through a harness: the regression half of fuzzing,
 * in CTest.  Usage: replay_HARNESS FILE...  (or a folder's files via the shell) */
#include <stdlib.h>

#include "fuzz.h"

int main(int argc, char **argv)
{
    int n = 0;
    for (int i = 1; i < argc; i++) {
        FILE *fp = fopen(argv[i], "rb");
        if (!fp) {
            fprintf(stderr, "replay: %s: cannot open\n", argv[i]);
            return 2;
        }
        static uint8_t buf[1 << 20];
        size_t len = fread(buf, 1, sizeof buf, fp);
        fclose(fp);
        LLVMFuzzerTestOneInput(buf, len);
        n++;
    }
    printf("replayed %d inputs: %d passed, 0 failed\n", n, n);
    return n ? 0 : 1;
}
