/**
 * @file error.h
 * @brief Error and status codes of eilc (STYLE.md practice 5: errors are values).
 *
 * One X-macro list generates the enum, the message table and the exit status, so they cannot
 * drift. An *error* means the program could not run (bad usage or configuration, memory, I/O);
 * a *status* means it ran and met a numerical fault (divergence, loss of positive definiteness).
 * Library functions return a code and, when given an eilc_error, a message with the context
 * (file:line, key, case, run, iteration ...). Only main() prints and picks the exit status.
 */
#ifndef EILC_ERROR_H
#define EILC_ERROR_H

#include <stdio.h>

#include <stddef.h>

/* X(name, exit status, message) */
#define EILC_ERROR_LIST(X)                                                                         \
    X(EILC_OK, 0, "success")                                                                       \
    X(EILC_ERR_USAGE, 2, "usage error")                                                            \
    X(EILC_ERR_CONFIG, 2, "configuration error")                                                   \
    X(EILC_ERR_NOMEM, 1, "out of memory")                                                          \
    X(EILC_ERR_IO, 1, "input/output error")                                                        \
    X(EILC_ERR_BUG, 1, "internal error (invalid argument to a numerical routine)")                 \
    X(EILC_STATUS_NONFINITE, 1, "non-finite value (NaN or Inf) in the simulation")                 \
    X(EILC_STATUS_UNSTABLE, 1, "left the region where explicit Euler is stable")                   \
    X(EILC_STATUS_NOT_PD, 1, "matrix not positive definite (Cholesky failed)")                     \
    X(EILC_STATUS_SINGULAR, 1, "matrix exactly singular (LU factorisation failed)")               \
    X(EILC_STATUS_NOT_CONVERGED, 1, "an iterative LAPACK routine did not converge")               \
    X(EILC_STATUS_NO_SOLUTION, 1, "no stabilising solution of the Riccati equation")               \
    X(EILC_STATUS_ILL_CONDITIONED, 1, "the answer cannot be trusted (ill-conditioned problem)")    \
    X(EILC_STATUS_INTERRUPTED, 1, "interrupted by a signal")                                       \
    X(EILC_STATUS_MODEL_CHECK, 1, "a Jacobian of the model disagrees with central differences")   \
    X(EILC_STATUS_INFEASIBLE, 1, "the bounds of the constrained ILC update cannot all be met")     \
    X(EILC_STATUS_QP_NOT_CONVERGED, 1, "the constrained ILC update did not converge")              \
    X(EILC_STATUS_RANGE, 1, "a result is undefined or beyond the range of a double")

typedef enum {
#define EILC_X_ENUM(name, exit_status, message) name,
    EILC_ERROR_LIST(EILC_X_ENUM)
#undef EILC_X_ENUM
        EILC_STATUS_COUNT
} eilc_status;

/** Human-readable description of a code (never NULL). */
const char *eilc_strerror(eilc_status code);

/** Exit status main() uses for a code: 0 success, 2 usage/config error, 1 runtime failure. */
int eilc_exit_status(eilc_status code);

/** Longest message an error holds, in bytes with the terminating NUL; longer text is cut (the
 *  configuration loader keeps whole lines within it and says how many it left out). */
#define EILC_ERROR_MSG_MAX 8192

/**
 * Detail of an error: the code and a message with its context, one or more lines. The text lives
 * on the heap and grows as lines are added, so an eilc_error is small and belongs on the stack:
 * start it as EILC_ERROR_INIT (or zeroed), read it with eilc_error_text(), release it with
 * eilc_error_free(). Owned by the caller.
 */
typedef struct {
    eilc_status code;
    char *msg;  /**< NULL, or the NUL-terminated message (no trailing newline) */
    size_t len; /**< bytes of msg before its NUL */
    size_t cap; /**< bytes allocated for msg */
} eilc_error;

#define EILC_ERROR_INIT {EILC_OK, NULL, 0, 0}

/** The message ("" when there is none); valid until the error is changed or freed. */
const char *eilc_error_text(const eilc_error *err);

/**
 * Record an error (printf-style message) and return its code, so call sites read
 * `return eilc_error_set(err, EILC_ERR_IO, "cannot open %s", path);`. err may be NULL.
 * If err already holds a message, the new line is appended (configuration checks report
 * every rule that fails, one line each).
 */
eilc_status eilc_error_set(eilc_error *err, eilc_status code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/** Put text (printf-style) in front of the message already recorded, e.g. the case, run and
 *  iteration a numerical routine did not know. Returns err->code (EILC_OK if err is NULL). */
eilc_status eilc_error_prefix(eilc_error *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/** Print the message (the code's text if there is none) to f, each line after "eilc: ". */
void eilc_error_print(FILE *f, const eilc_error *err, eilc_status st);

/** Forget the code and the message, keeping the buffer for reuse (err may be NULL). */
void eilc_error_clear(eilc_error *err);

/** Release the message; err is then empty (EILC_ERROR_INIT) again. Safe on NULL. */
void eilc_error_free(eilc_error *err);

#endif
