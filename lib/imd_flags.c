#include "imd_flags.h"

#include <stdio.h>
#include <string.h>

const imd_flag_letter imd_flag_letters[] = {
    {IMD_LETTER_MISSING, "decode", "missing: built from a byte that no dump showed"},
    {IMD_LETTER_SUSPECT, "decode", "suspect: built from a byte two dumps disagree on"},
    {IMD_LETTER_VOTED, "decode", "voted: built from a byte a majority of dumps decided"},
    {IMD_LETTER_FAULT, "decode", "corrected by the binary fault filter"},
    {IMD_LETTER_SATURATED, "calib", "the converter saturated (code 0 or 4095)"},
    {IMD_LETTER_RANGE, "calib", "outside the calibration curve's range"},
    {IMD_LETTER_FILLED, "fftspec", "a missing sample bridged by linear interpolation"},
    {IMD_LETTER_PITOT, "kin", "the Pitot airspeed replaced the integrated w_O"},
    {IMD_LETTER_NO_PITOT, "kin", "the Pitot airspeed was wanted but dp was not positive"},
};
const int imd_nflag_letters = sizeof imd_flag_letters / sizeof imd_flag_letters[0];

const imd_flag_letter *imd_flag_letter_find(char letter)
{
    for (int i = 0; i < imd_nflag_letters; i++)
        if (imd_flag_letters[i].letter == letter)
            return &imd_flag_letters[i];
    return NULL;
}

static int find(const imd_flagset *f, const char *channel, size_t len)
{
    for (int i = 0; i < f->n; i++)
        if (strlen(f->channel[i]) == len && strncmp(f->channel[i], channel, len) == 0)
            return i;
    return -1;
}

static int slot(imd_flagset *f, const char *channel, size_t len)
{
    int i = find(f, channel, len);
    if (i >= 0 || f->n == IMD_MAX_CHANNELS || len >= IMD_NAME_MAX)
        return i;
    memcpy(f->channel[f->n], channel, len);
    f->channel[f->n][len] = '\0';
    f->letters[f->n][0] = '\0';
    return f->n++;
}

static void add_letter(imd_flagset *f, int i, char letter)
{
    size_t n = strlen(f->letters[i]);
    if (!strchr(f->letters[i], letter) && n + 1 < sizeof f->letters[i]) {
        f->letters[i][n] = letter;
        f->letters[i][n + 1] = '\0';
    }
}

int imd_flags_parse(imd_flagset *f, const char *cell)
{
    f->n = 0;
    for (const char *p = cell; *p;) {
        p += strspn(p, " ");
        size_t len = strcspn(p, " ");
        if (!len)
            break;
        const char *colon = memchr(p, ':', len);
        if (!colon || colon == p)
            return -1;
        int i = slot(f, p, (size_t)(colon - p));
        if (i < 0)
            return -1;
        for (const char *l = colon + 1; l < p + len; l++)
            add_letter(f, i, *l);
        p += len;
    }
    return 0;
}

void imd_flags_add(imd_flagset *f, const char *channel, char letter)
{
    int i = slot(f, channel, strlen(channel));
    if (i >= 0)
        add_letter(f, i, letter);
}

void imd_flags_write(const imd_flagset *f, char order[][IMD_NAME_MAX], int n, char *buf,
                     size_t size)
{
    size_t used = 0;
    int done[IMD_MAX_CHANNELS] = {0};
    buf[0] = '\0';
    for (int pass = 0; pass < 2; pass++)
        for (int k = 0; k < (pass ? f->n : n); k++) {
            int i = pass ? k : find(f, order[k], strlen(order[k]));
            if (i < 0 || done[i] || !f->letters[i][0])
                continue;
            done[i] = 1;
            int w = snprintf(buf + used, size - used, "%s%s:%s", used ? " " : "", f->channel[i],
                             f->letters[i]);
            if (w < 0 || (size_t)w >= size - used)
                return;
            used += (size_t)w;
        }
}
