/* Error codes: message and exit-status tables generated from EILC_ERROR_LIST (error.h). */
#include "eilc/error.h"

#include <stdarg.h>
#include <stdio.h>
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

eilc_status eilc_error_set(eilc_error *err, eilc_status code, const char *fmt, ...)
{
    if (!err)
        return code;
    size_t used = strlen(err->msg);
    if (used > 0 && used + 1 < sizeof err->msg)
        err->msg[used++] = '\n';
    if (used + 1 < sizeof err->msg) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg + used, sizeof err->msg - used, fmt, ap);
        va_end(ap);
    }
    if (err->code == EILC_OK)
        err->code = code;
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
    size_t hl = strlen(head), ml = strlen(err->msg), cap = sizeof err->msg - 1;
    if (hl > cap)
        hl = cap;
    if (hl + ml > cap)
        ml = cap - hl;
    memmove(err->msg + hl, err->msg, ml);
    memcpy(err->msg, head, hl);
    err->msg[hl + ml] = '\0';
    return err->code;
}

void eilc_error_clear(eilc_error *err)
{
    if (!err)
        return;
    err->code = EILC_OK;
    err->msg[0] = '\0';
}
