/* The one flag-letter table (imd_flags.h) against the table of docs/formats.md:
 * every letter a tool sets is documented with that tool, and every documented
 * letter is in the table, so that a reader can tell a letter it cannot know. */
#include <stdlib.h>

#include "imd_flags.h"
#include "imd_test.h"

static char *read_all(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return NULL;
    char *text = calloc(1, 1 << 20);
    size_t n = text ? fread(text, 1, (1 << 20) - 1, fp) : 0;
    (void)n;
    fclose(fp);
    return text;
}

int main(void)
{
    char *doc = read_all(IMD_SOURCE_DIR "/docs/formats.md");
    CHECK(doc != NULL);
    if (!doc)
        return TEST_REPORT();
    for (int i = 0; i < imd_nflag_letters; i++) {
        const imd_flag_letter *f = &imd_flag_letters[i];
        char row[64];
        /* kin's letters name the row: `kin:W` */
        if (strcmp(f->tool, "kin") == 0)
            snprintf(row, sizeof row, "| `kin:%c` | kin |", f->letter);
        else
            snprintf(row, sizeof row, "| `%c` | %s |", f->letter, f->tool);
        if (!strstr(doc, row))
            fprintf(stderr, "  docs/formats.md lacks %s\n", row);
        CHECK(strstr(doc, row) != NULL);
        CHECK(imd_flag_letter_find(f->letter) == f);
    }
    /* and the other way: each letter row of the document's table is in the table */
    int rows = 0;
    for (const char *p = strstr(doc, "| letter | set by | meaning |"); p && (p = strstr(p, "\n| `"));
         p++) {
        const char *l = p + 4;
        if (strncmp(l, "kin:", 4) == 0)
            l += 4;
        if (l[1] != '`')
            break;
        CHECK(imd_flag_letter_find(l[0]) != NULL);
        rows++;
    }
    CHECK_INT(rows, imd_nflag_letters);
    CHECK(imd_flag_letter_find('Q') == NULL);
    free(doc);
    return TEST_REPORT();
}
