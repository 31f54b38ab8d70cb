/* fxt: the C test harness. Header-only; one translation unit per test program.
 *
 *   static void test_mul(void) { FXT_CHECK(q16_mul(a, b) == c); FXT_CHECK_EQ_I(x, 3); }
 *   int main(int argc, char **argv) {
 *       FXT_RUN(test_mul);
 *       return fxt_done("math");   // prints "math: N passed, N failed[, N skipped]"
 *   }
 *
 * A test passes when none of its checks failed. FXT_SKIP marks a test skipped, or failed
 * when FIXEL_REQUIRE_ALL=1 is set (CI), so a missing tool can never pass silently.
 * FXT_FILTER=substring in the environment runs only the matching tests.
 */
#ifndef FXT_H
#define FXT_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>

static int fxt_passed, fxt_failed, fxt_skipped;
static int fxt_cur_failures, fxt_cur_skipped;
static const char *fxt_cur_name = "";

static void fxt_fail_at(const char *file, int line, const char *msg)
{
    if (fxt_cur_failures < 10)
        printf("  FAIL %s (%s:%d): %s\n", fxt_cur_name, file, line, msg);
    fxt_cur_failures++;
}

#define FXT_CHECK(cond) \
    do { if (!(cond)) fxt_fail_at(__FILE__, __LINE__, #cond); } while (0)

#define FXT_CHECK_MSG(cond, ...) \
    do { if (!(cond)) { char fxt_m_[512]; snprintf(fxt_m_, sizeof fxt_m_, __VA_ARGS__); \
         fxt_fail_at(__FILE__, __LINE__, fxt_m_); } } while (0)

#define FXT_CHECK_EQ_I(a, b) \
    do { long long fxt_a_ = (long long)(a), fxt_b_ = (long long)(b); \
         if (fxt_a_ != fxt_b_) { char fxt_m_[256]; \
             snprintf(fxt_m_, sizeof fxt_m_, "%s == %s: %lld != %lld", #a, #b, fxt_a_, fxt_b_); \
             fxt_fail_at(__FILE__, __LINE__, fxt_m_); } } while (0)

#define FXT_SKIP(...) \
    do { char fxt_m_[256]; snprintf(fxt_m_, sizeof fxt_m_, __VA_ARGS__); \
         if (getenv("FIXEL_REQUIRE_ALL") && strcmp(getenv("FIXEL_REQUIRE_ALL"), "1") == 0) \
             fxt_fail_at(__FILE__, __LINE__, fxt_m_); \
         else { printf("  SKIP %s: %s\n", fxt_cur_name, fxt_m_); fxt_cur_skipped = 1; } \
         return; } while (0)

static void fxt_run_one(const char *name, void (*fn)(void))
{
    const char *filter = getenv("FXT_FILTER");
    if (filter && !strstr(name, filter))
        return;
    fxt_cur_name = name;
    fxt_cur_failures = 0;
    fxt_cur_skipped = 0;
    fn();
    if (fxt_cur_failures) {
        fxt_failed++;
        printf("not ok %s (%d failed checks)\n", name, fxt_cur_failures);
    } else if (fxt_cur_skipped) {
        fxt_skipped++;
    } else {
        fxt_passed++;
        printf("ok %s\n", name);
    }
    fflush(stdout);
}

#define FXT_RUN(fn) fxt_run_one(#fn, fn)

static int fxt_done(const char *suite)
{
    if (fxt_skipped)
        printf("%s: %d passed, %d failed, %d skipped\n", suite, fxt_passed, fxt_failed, fxt_skipped);
    else
        printf("%s: %d passed, %d failed\n", suite, fxt_passed, fxt_failed);
    return fxt_failed ? 1 : 0;
}

#endif
