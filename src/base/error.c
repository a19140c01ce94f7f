/* Error codes: message and exit-status tables generated from EILC_ERROR_LIST (error.h). */
#include "eilc/error.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const messages[] = {
#define EILC_X_MSG(name, exit_status, message) message,
    EILC_ERROR_LIST(EILC_X_MSG)
#undef EILC_X_MSG
};

static const int exit_statuses[] = {
#define EILC_X_EXIT(name, exit_status, message) exit_status,
    EILC_ERROR_LIST(EILC_X_EXIT)
#undef EILC_X_EXIT
};

const char *eilc_strerror(eilc_status code)
{
    if ((int)code < 0 || code >= EILC_STATUS_COUNT)
        return "unknown error code";
    return messages[code];
}

int eilc_exit_status(eilc_status code)
{
    if ((int)code < 0 || code >= EILC_STATUS_COUNT)
        return 1;
    return exit_statuses[code];
}

/* Make room for `need` bytes of text (plus the NUL) in err->msg, within EILC_ERROR_MSG_MAX.
 * Returns the bytes of text there is room for (0 when out of memory). */
static size_t reserve(eilc_error *err, size_t need)
{
    if (need > EILC_ERROR_MSG_MAX - 1)
        need = EILC_ERROR_MSG_MAX - 1;
    if (need + 1 > err->cap) {
        size_t cap = err->cap ? err->cap : 256;
        while (cap < need + 1)
            cap *= 2;
        if (cap > EILC_ERROR_MSG_MAX)
            cap = EILC_ERROR_MSG_MAX;
        char *m = realloc(err->msg, cap);
        if (!m)
            return err->cap > 0 ? err->cap - 1 : 0;
        if (!err->msg)
            m[0] = '\0';
        err->msg = m;
        err->cap = cap;
    }
    return need;
}

eilc_status eilc_error_set(eilc_error *err, eilc_status code, const char *fmt, ...)
{
    if (!err)
        return code;
    if (err->code == EILC_OK)
        err->code = code;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0)
        return code;
    /* a new line after the text already there, as long as the whole stays within the limit */
    size_t used = err->len, sep = used > 0 ? 1 : 0;
    if (used + sep + 1 >= EILC_ERROR_MSG_MAX)
        return code;
    size_t room = reserve(err, used + sep + (size_t)n);
    if (!err->msg || room < used + sep)
        return code; /* out of memory: the code is kept, the text is lost */
    if (sep)
        err->msg[used++] = '\n';
    va_start(ap, fmt);
    vsnprintf(err->msg + used, room + 1 - used, fmt, ap);
    va_end(ap);
    err->len = strlen(err->msg);
    return code;
}

eilc_status eilc_error_prefix(eilc_error *err, const char *fmt, ...)
{
    if (!err)
        return EILC_OK;
    char head[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(head, sizeof head, fmt, ap);
    va_end(ap);
    size_t hl = strlen(head), ml = err->len;
    size_t room = reserve(err, hl + ml);
    if (room == 0 || !err->msg)
        return err->code;
    if (hl > room)
        hl = room;
    if (hl + ml > room)
        ml = room - hl;
    memmove(err->msg + hl, err->msg, ml);
    memcpy(err->msg, head, hl);
    err->msg[hl + ml] = '\0';
    err->len = hl + ml;
    return err->code;
}

const char *eilc_error_text(const eilc_error *err)
{
    return err && err->msg ? err->msg : "";
}

void eilc_error_clear(eilc_error *err)
{
    if (!err)
        return;
    err->code = EILC_OK;
    err->len = 0;
    if (err->msg)
        err->msg[0] = '\0';
}

void eilc_error_free(eilc_error *err)
{
    if (!err)
        return;
    free(err->msg);
    *err = (eilc_error)EILC_ERROR_INIT;
}

void eilc_error_print(FILE *f, const eilc_error *err, eilc_status st)
{
    const char *text = err->len ? eilc_error_text(err) : eilc_strerror(st);
    for (;;) {
        const char *nl = strchr(text, '\n');
        int len = nl ? (int)(nl - text) : (int)strlen(text);
        fprintf(f, "eilc: %.*s\n", len, text);
        if (!nl)
            break;
        text = nl + 1;
    }
}
