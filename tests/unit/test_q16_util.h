/* Shared by the math tests: a fixed-seed PRNG, input generators, exact integer rounding
 * references and the accuracy table. double is the reference for "error in ulp"; exactness
 * claims (correct rounding) are checked against integer arithmetic, which double cannot
 * represent for 62-bit products. */
#ifndef TEST_Q16_UTIL_H
#define TEST_Q16_UTIL_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include "fxt.h"
#include "fixel/q16.h"

/* 10^6 random inputs per function on the host; the emulated Cortex-M runs (soft-float
 * double under QEMU) use fewer so that every test stays within seconds. */
#ifndef TQ_ITERS
#if defined(__arm__)
#define TQ_ITERS 50000L
#else
#define TQ_ITERS 1000000L
#endif
#endif

#define TQ_PI 3.14159265358979323846
#define TQ_ULP (1.0 / 65536.0)

static uint64_t tq_state = 0x9E3779B97F4A7C15ull;

/* splitmix64: repeatable, and good enough to spread inputs over all bit patterns. */
static inline uint64_t tq_next(void)
{
    uint64_t z = (tq_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static inline void tq_seed(uint64_t s) { tq_state = s; }
static inline uint32_t tq_u32(void) { return (uint32_t)(tq_next() >> 32); }
static inline int32_t tq_i32(void) { return (int32_t)tq_u32(); }

/* A value with a random number of significant bits (1..31) and sign: small values and
 * carries near the binary point are as likely as large ones. */
static inline int32_t tq_logi(void)
{
    unsigned bits = 1 + (unsigned)(tq_next() % 31);
    uint32_t v = tq_u32() >> (32 - bits);
    return (tq_next() & 1) ? -(int32_t)v : (int32_t)v;
}
/* Uniform in [-lim, lim] raw. */
static inline int32_t tq_range(int32_t lim)
{
    return (int32_t)((int64_t)(tq_next() % ((uint64_t)lim * 2 + 1)) - lim);
}
/* Uniform in (-1, 1) as double. */
static inline double tq_unit(void)
{
    return (double)(tq_next() >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/* Hand-picked edges: 0, +-1 ulp, +-max, carries through the binary point. */
static const int32_t tq_edges[] = {
    0, 1, -1, 2, -2, 0x7FFF, -0x7FFF, 0x8000, -0x8000, 0x8001, -0x8001, 0xFFFF, -0xFFFF,
    0x10000, -0x10000, 0x10001, -0x10001, 0x17FFF, 0x18000, -0x18000, 0x1FFFF, -0x1FFFF,
    0x20000, -0x20000, 0x7FFFFF, 0x1000000, -0x1000000, 0x3FFFFFFF, -0x40000000,
    INT32_MAX, INT32_MAX - 1, INT32_MIN, INT32_MIN + 1, 0x12345678, -0x12345678
};
#define TQ_NEDGES ((int)(sizeof tq_edges / sizeof tq_edges[0]))

/* round(n / 2^s), ties away from zero, by C's truncating integer division: a different
 * route from the library's shifts. */
static inline int64_t tq_round_shift(int64_t n, unsigned s)
{
    int64_t d = (int64_t)1 << s, q = n / d, r = n % d;
    if (r < 0)
        r = -r;
    if (2 * r >= d)
        q += n < 0 ? -1 : 1;
    return q;
}
/* round(n / d), ties away from zero, d != 0. */
static inline int64_t tq_round_div(int64_t n, int64_t d)
{
    int64_t q = n / d, r = n % d;
    uint64_t ar = r < 0 ? (uint64_t)-r : (uint64_t)r, ad = d < 0 ? (uint64_t)-d : (uint64_t)d;
    if (2 * ar >= ad)
        q += ((n < 0) != (d < 0)) ? -1 : 1;
    return q;
}
static inline int32_t tq_sat(int64_t v)
{
    return v > INT32_MAX ? INT32_MAX : v < INT32_MIN ? INT32_MIN : (int32_t)v;
}
/* floor(sqrt(n)) by a double estimate corrected with exact integer compares. */
static inline uint64_t tq_isqrt(uint64_t n)
{
    uint64_t r = (uint64_t)sqrt((double)n);
    while (r > 0 && (r > 0xFFFFFFFFull || r * r > n))
        r--;
    while ((r + 1) <= 0xFFFFFFFFull && (r + 1) * (r + 1) <= n)
        r++;
    return r;
}

/* The accuracy table: one row per function, max |error| in ulp against double. */
typedef struct {
    const char *name;
    double bound;       /* the test fails above this (ulp) */
    double max_err;
    long samples;
    long mismatches;    /* results differing from the exact integer reference, if any */
    int exact;          /* 1: must equal the exact reference */
} tq_row;

static tq_row tq_rows[64];
static int tq_nrows;

static inline tq_row *tq_row_new(const char *name, double bound, int exact)
{
    tq_row *r = &tq_rows[tq_nrows++];
    r->name = name;
    r->bound = bound;
    r->max_err = 0;
    r->samples = 0;
    r->mismatches = 0;
    r->exact = exact;
    return r;
}
static inline void tq_err(tq_row *r, double got_raw, double ref_raw)
{
    double e = fabs(got_raw - ref_raw);
    if (e > r->max_err)
        r->max_err = e;
    r->samples++;
}
/* The largest error over n compared values (a matrix's entries, say). */
static inline void tq_err_n(tq_row *r, double err, long n)
{
    if (err > r->max_err)
        r->max_err = err;
    r->samples += n;
}
/* Checks the row's bound and exactness; call once at the end of the test filling it. */
static inline void tq_row_check(const tq_row *r)
{
    FXT_CHECK_MSG(r->max_err <= r->bound, "%s: max error %.4f ulp > bound %.4f", r->name,
                  r->max_err, r->bound);
    FXT_CHECK_MSG(!r->exact || r->mismatches == 0, "%s: %ld results differ from the exact rounding",
                  r->name, r->mismatches);
    FXT_CHECK_MSG(r->samples >= TQ_ITERS, "%s: only %ld samples", r->name, r->samples);
}
/* Where tq_print_table also writes its rows as JSON lines (main's argv[1]), or NULL. */
static const char *tq_json_path;

static inline void tq_print_table(const char *title)
{
    int i;
    FILE *js = tq_json_path ? fopen(tq_json_path, "w") : NULL;
    if (tq_json_path && !js)
        FXT_CHECK_MSG(0, "cannot write %s", tq_json_path);
    for (i = 0; js && i < tq_nrows; i++)
        fprintf(js, "{\"table\": \"%s\", \"function\": \"%s\", \"values\": %ld, \"max_err_ulp\": %.6f, "
                "\"bound_ulp\": %.4f, \"exact\": %s, \"mismatches\": %ld, \"mul64\": %d, "
                "\"trig_table_bits\": %d, \"recip_method\": %d}\n", title, tq_rows[i].name,
                tq_rows[i].samples, tq_rows[i].max_err, tq_rows[i].bound,
                tq_rows[i].exact ? "true" : "false", tq_rows[i].mismatches, FXL_MUL64,
                FXL_TRIG_TABLE_BITS, FXL_RECIP_METHOD);
    if (js)
        fclose(js);
    printf("\n%s: maximum error in units of 2^-16 (ulp) against double\n", title);
    printf("  %-30s %10s %12s %8s  %s\n", "function", "values", "max err ulp", "bound",
           "exact rounding");
    for (i = 0; i < tq_nrows; i++) {
        const tq_row *r = &tq_rows[i];
        printf("  %-30s %10ld %12.4f %8.2f  %s\n", r->name, r->samples, r->max_err, r->bound,
               r->exact ? (r->mismatches ? "MISMATCH" : "yes (== integer reference)") : "-");
    }
    printf("  config: FXL_MUL64=%d FXL_TRIG_TABLE_BITS=%d FXL_RECIP_METHOD=%d\n\n", FXL_MUL64,
           FXL_TRIG_TABLE_BITS, FXL_RECIP_METHOD);
}

/* Digest of results, printed so that runs in different configurations can be compared. */
static uint64_t tq_digest = 1469598103934665603ull;
static inline void tq_mix(int64_t v)
{
    tq_digest = (tq_digest ^ (uint64_t)v) * 1099511628211ull;
}

#endif
