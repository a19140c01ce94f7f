/* The 1-norm of a matrix from its products: Hager-Higham, as LAPACK dlacn2 (normest.h). */
#include "math/normest.h"

#include <math.h>

enum { NORMEST_ITMAX = 5 };

static double asum(int n, const double *x)
{
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += fabs(x[i]);
    return s;
}

/* The first index of the largest |x_i| (NaNs are passed over). */
static int iamax(int n, const double *x)
{
    int j = 0;
    double best = -1.0;
    for (int i = 0; i < n; i++)
        if (fabs(x[i]) > best) {
            best = fabs(x[i]);
            j = i;
        }
    return j;
}

eilc_status eilc_norm1_estimate(int n, eilc_matvec_fn apply, void *ctx, double *work,
                                double *est, int *products)
{
    double *x = work, *xi = work + n, *y = work + 2 * n; /* y: the best A x seen (dlacn2's v) */
    int count = 0;
    eilc_status st = EILC_OK;
    *est = 0.0;
    if (products)
        *products = 0;
    if (n < 1)
        return EILC_OK;
#define APPLY(tr)                                                                                  \
    do {                                                                                           \
        count++;                                                                                   \
        if ((st = apply(ctx, (tr), x)) != EILC_OK)                                                 \
            goto done;                                                                             \
        if (!isfinite(asum(n, x))) {                                                               \
            *est = INFINITY; /* a product that is not finite, or whose norm overflows */          \
            goto done;                                                                             \
        }                                                                                          \
    } while (0)

    /* y = A x for x = e / n: ||y||_1 is a first estimate */
    for (int i = 0; i < n; i++)
        x[i] = 1.0 / (double)n;
    APPLY(false);
    if (n == 1) {
        *est = fabs(x[0]);
        goto done;
    }
    *est = asum(n, x);
    /* the subgradient z = A' sign(y) points to the vertex e_j, j = argmax |z_j| */
    for (int i = 0; i < n; i++)
        xi[i] = x[i] = x[i] >= 0.0 ? 1.0 : -1.0;
    APPLY(true);
    int j = iamax(n, x);
    for (int iter = 2;; iter++) {
        /* y = A e_j */
        for (int i = 0; i < n; i++)
            x[i] = 0.0;
        x[j] = 1.0;
        APPLY(false);
        for (int i = 0; i < n; i++)
            y[i] = x[i];
        const double old = *est, cur = asum(n, y);
        *est = cur > old ? cur : old; /* both are lower bounds; keep the larger */
        /* converged: the sign vector repeats; or the estimate stopped growing (cycling) */
        bool same = true;
        for (int i = 0; i < n && same; i++)
            same = (x[i] >= 0.0 ? 1.0 : -1.0) == xi[i];
        if (same || !(cur > old))
            break;
        for (int i = 0; i < n; i++)
            xi[i] = x[i] = x[i] >= 0.0 ? 1.0 : -1.0;
        APPLY(true);
        const int last = j;
        j = iamax(n, x);
        if (!(x[last] != fabs(x[j])) || iter >= NORMEST_ITMAX)
            break; /* the same vertex again (as dlacn2: z_last = max |z|), or enough */
    }
    /* the alternating vector x_i = (-1)^i (1 + i/(n-1)), ||x||_1 = 3n/2, for the matrices
     * whose structure hides their norm from the climb */
    for (int i = 0; i < n; i++)
        x[i] = (i % 2 ? -1.0 : 1.0) * (1.0 + (double)i / (double)(n - 1));
    APPLY(false);
    {
        const double alt = 2.0 * asum(n, x) / (3.0 * (double)n);
        if (alt > *est)
            *est = alt;
    }
done:
#undef APPLY
    if (products)
        *products = count;
    return st;
}
