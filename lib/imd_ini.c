#include "imd_ini.h"

#include <stdio.h>

typedef struct counted {
    FILE *fp;
    long *line;
} counted;

static char *read_line(char *str, int num, void *stream)
{
    counted *c = stream;
    char *s = fgets(str, num, c->fp);
    if (s)
        (*c->line)++;
    return s;
}

int imd_ini_parse(const char *path, ini_handler handler, void *user, long *line)
{
    counted c = {fopen(path, "r"), line};
    if (!c.fp)
        return -1;
    *line = 0;
    int rc = ini_parse_stream(read_line, &c, handler, user);
    fclose(c.fp);
    return rc;
}
