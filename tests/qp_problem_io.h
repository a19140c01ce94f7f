/* The constrained update's problem (ilc/qp.h) as a text file, for the Python references
 * (tests/qp_reference.py) and the OSQP benchmark (tools/bench_qp.py). Header-only.
 *
 *   eilc_qp 1
 *   N n nu nz has_D
 *   Ts lambda
 *   Wu (nu x nu, column-major)
 *   u_min u_max du_max (nu each)  z_min z_max (nz each)   (absent: -inf / inf)
 *   then per sample t: A (n x n) B (n x nu) C (nz x n) [D (nz x nu)] U (nz x nz) e zhat (nz) u (nu)
 *   then `solutions K` and K vectors of N nu (the answers to compare), each after its name
 * Numbers %.17g, whitespace-separated. */
#ifndef EILC_QP_PROBLEM_IO_H
#define EILC_QP_PROBLEM_IO_H

#include <math.h>
#include <stdio.h>

#include "ilc/qp.h"

static inline void qpio_vec(FILE *f, const double *x, long n, double absent)
{
    for (long i = 0; i < n; i++)
        fprintf(f, "%.17g ", x ? x[i] : absent);
    fputc('\n', f);
}

/* Write qp and the named answers (count of them, each N nu); returns 0 on success. */
static inline int qpio_write(const char *path, const eilc_qp_problem *qp, int count,
                             const char *const *names, const double *const *answers)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    const eilc_ltv *s = qp->sys;
    const long N = s->N;
    const int n = s->n, nu = s->nu, nz = s->nz;
    const eilc_qp_bounds *b = &qp->bounds;
    fprintf(f, "eilc_qp 1\n%ld %d %d %d %d\n%.17g %.17g\n", N, n, nu, nz, s->D ? 1 : 0,
            b->Ts > 0 ? b->Ts : 1.0, qp->lambda);
    qpio_vec(f, qp->Wu, (long)nu * nu, 0.0);
    qpio_vec(f, b->u_min, nu, -INFINITY);
    qpio_vec(f, b->u_max, nu, INFINITY);
    qpio_vec(f, b->du_max, nu, INFINITY);
    qpio_vec(f, b->z_min, nz, -INFINITY);
    qpio_vec(f, b->z_max, nz, INFINITY);
    double I[64 * 64];
    for (int i = 0; i < nz * nz; i++)
        I[i] = (i % (nz + 1)) == 0 ? 1.0 : 0.0;
    eilc_ltv_buf Ab;
    eilc_ltv_A_begin(s, &Ab);
    for (long t = 0; t < N; t++) {
        qpio_vec(f, eilc_ltv_A(s, (long)t, &Ab), (long)n * n, 0.0);
        qpio_vec(f, s->B + (size_t)t * s->sB, (long)n * nu, 0.0);
        qpio_vec(f, s->C + (size_t)t * s->sC, (long)nz * n, 0.0);
        if (s->D)
            qpio_vec(f, s->D + (size_t)t * s->sD, (long)nz * nu, 0.0);
        qpio_vec(f, qp->U ? qp->U + (size_t)t * (size_t)(nz * nz) : I, (long)nz * nz, 0.0);
        qpio_vec(f, qp->e + t * nz, nz, 0.0);
        qpio_vec(f, qp->zhat ? qp->zhat + t * nz : NULL, nz, 0.0);
        qpio_vec(f, qp->u + t * nu, nu, 0.0);
    }
    fprintf(f, "solutions %d\n", count);
    for (int k = 0; k < count; k++) {
        fprintf(f, "%s\n", names[k]);
        qpio_vec(f, answers[k], N * nu, 0.0);
    }
    return fclose(f) == 0 ? 0 : -1;
}

#endif
