/*
 * csv_sink.c - the output-row sink (see csv_sink.h).
 */
#include "csv_sink.h"

#include <string.h>

#include "sins/fmt.h"

void csv_sink_init(csv_sink_t *s, int fd, char *buf, size_t cap)
{
    fdout_init(&s->out, fd, buf, cap);
}

void csv_sink_puts(csv_sink_t *s, const char *text)
{
    fdout_put(&s->out, text, strlen(text));
}

void csv_sink_row(csv_sink_t *s, const sins_output_t *o)
{
    if (s->out.fd < 0) {
        return; /* discarded: not even formatted */
    }
    char *p = fdout_reserve(&s->out, SINS_FMT_ROW_MAX);
    fdout_commit(&s->out, sins_fmt_row(p, o));
}

void csv_sink_interval(csv_sink_t *s, const sins_interval_t *iv)
{
    if (s->out.fd < 0) {
        return;
    }
    char *p = fdout_reserve(&s->out, SINS_FMT_INC_ROW_MAX);
    fdout_commit(&s->out, sins_fmt_interval_row(p, iv));
}

int csv_sink_flush(csv_sink_t *s)
{
    return fdout_flush(&s->out);
}
