/**
 * @file avx2.h
 * @brief What the AVX2 kernels share: kernels beside portable ones that give the same bits,
 *        chosen at run time (__builtin_cpu_supports("avx2"), once, when their owner is made).
 *
 * A kernel is built with target "avx2" alone, never "fma": AVX2 has no fused multiply-add, so
 * no a b + c can be contracted to one (objdump shows no vfmadd), and vector arithmetic rounds
 * each lane as the scalar does. They need GCC 12 or Clang (__builtin_shufflevector); elsewhere
 * EILC_HAVE_AVX2 is 0 and only the portable kernels are built.
 */
#ifndef EILC_AVX2_H
#define EILC_AVX2_H

#include <string.h>

#if defined(__x86_64__) && (defined(__clang__) || (defined(__GNUC__) && __GNUC__ >= 12))
#define EILC_HAVE_AVX2 1
#else
#define EILC_HAVE_AVX2 0
#endif

#include <stdbool.h>

/** Whether this build has the AVX2 kernels and the processor runs them: what their owners
 *  check once, when they are made. */
static inline bool eilc_avx2_available(void)
{
#if EILC_HAVE_AVX2
    return __builtin_cpu_supports("avx2");
#else
    return false;
#endif
}

#if EILC_HAVE_AVX2
/** A kernel (called from portable code) and a piece inlined into kernels. */
#define EILC_AVX2 static __attribute__((target("avx2"), noinline))
#define EILC_AVX2_INLINE static inline __attribute__((target("avx2"), always_inline))

/** Four doubles in one register. */
typedef double eilc_quad __attribute__((vector_size(32)));

/** The four doubles at p (any alignment). */
EILC_AVX2_INLINE eilc_quad eilc_quad_load(const double *p)
{
    eilc_quad v;
    memcpy(&v, p, sizeof v);
    return v;
}

/** (v, v, v, v) */
EILC_AVX2_INLINE eilc_quad eilc_quad_splat(double v)
{
    return (eilc_quad){v, v, v, v};
}

/** Four lanes' verdicts, all ones (true) or all zeros (false) each: a comparison's result. */
typedef long long eilc_quad_mask __attribute__((vector_size(32)));

/** Lane by lane m ? a : b, by the bits (no arithmetic: a lane not taken may hold anything). */
EILC_AVX2_INLINE eilc_quad eilc_quad_select(eilc_quad_mask m, eilc_quad a, eilc_quad b)
{
    return (eilc_quad)(((eilc_quad_mask)a & m) | ((eilc_quad_mask)b & ~m));
}

/** |v| lane by lane: the sign bit cleared, as fabs does (NaN's payload kept). */
EILC_AVX2_INLINE eilc_quad eilc_quad_abs(eilc_quad v)
{
    const long long mag = 0x7fffffffffffffffLL;
    return (eilc_quad)((eilc_quad_mask)v & (eilc_quad_mask){mag, mag, mag, mag});
}
#endif

/** A loop the compiler vectorises, built twice (for AVX2 and for the baseline) and chosen
 *  when the program starts: the same bits either way, lane by lane the scalar operations
 *  (no -ffast-math, no FMA in the "avx2" target). */
#if EILC_HAVE_AVX2
#define EILC_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define EILC_AVX2_CLONES
#endif

/* ---- floats and stores (the Riccati kernels' guard) ---- */
#if EILC_HAVE_AVX2
/** Four floats in one (128-bit) register. */
typedef float eilc_float4 __attribute__((vector_size(16)));

/** The four floats at p (any alignment), each made a double (exactly). */
EILC_AVX2_INLINE eilc_quad eilc_quad_load_floats(const float *p)
{
    eilc_float4 v;
    memcpy(&v, p, sizeof v);
    return __builtin_convertvector(v, eilc_quad);
}

/** The four doubles of v, each rounded to a float as a scalar cast rounds it, to p (any
 *  alignment). */
EILC_AVX2_INLINE void eilc_quad_store_floats(float *p, eilc_quad v)
{
    const eilc_float4 f = __builtin_convertvector(v, eilc_float4);
    memcpy(p, &f, sizeof f);
}

/** v to the four doubles at p (any alignment). */
EILC_AVX2_INLINE void eilc_quad_store(double *p, eilc_quad v)
{
    memcpy(p, &v, sizeof v);
}
#endif

#endif
