/* The CSV writer's numbers (src/io/numfmt.c): every double is written in
 * digits that strtod reads back to the same bits, as few as printf's
 * shortest "%.Ng" for all but a few in 10 000 (a double rounding of the
 * candidate digits); the CSV files read back to the memory sink's values
 * (python/tests/test_run.py). */
#define _XOPEN_SOURCE 700
#include <float.h>
#include <math.h>
#include <stdint.h>

#include "numfmt.h"
#include "testutil.h"

/* The next value of a xorshift generator. */
static uint64_t next(uint64_t *s) {
  *s ^= *s << 13;
  *s ^= *s >> 7;
  *s ^= *s << 17;
  return *s;
}

/* The shortest "%.Ng" of x that strtod reads back to x, into buf. */
static void printf_shortest(double x, char *buf) {
  int p = 1;
  for (; p < 17; p++) {
    snprintf(buf, 40, "%.*g", p, x);
    if (strtod(buf, NULL) == x) break;
  }
  snprintf(buf, 40, "%.*g", p, x);
}

/* Whether the text reads back to the same bits as x. */
static int reads_back(const char *s, double x) {
  double y = strtod(s, NULL);
  return !memcmp(&x, &y, sizeof x);
}

/* The values that break formatters: zeros, powers of ten and two, their
 * neighbours, the extremes, subnormals, simulation-like numbers. */
static void test_hard_values(void **state) {
  (void)state;
  double v[] = {0.0, -0.0, 1, -1, 0.1, 0.2, 0.3, 1.0 / 3, 2.0 / 3, 0.02, 0.04, 1e15, 1e16,
                1e17, 1e22, 1e23, 5e-324, 2.2250738585072014e-308, 2.2250738585072009e-308,
                DBL_MAX, -DBL_MAX, DBL_MIN, 9007199254740992.0, 9007199254740993.0,
                123456789012345678.0, 0.1 + 0.2, 1e-5, 1e-4, 9.9999999999999995e-5, 100,
                1e300, 1e-300, M_PI, -M_E, 4.35, 0.30000000000000004};
  char buf[40], ref[40];
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
    double xs[3] = {v[i], nextafter(v[i], INFINITY), nextafter(v[i], -INFINITY)};
    for (int j = 0; j < 3; j++) {
      double x = xs[j];
      if (!isfinite(x)) continue;
      int n = an_fmt_double(x, buf);
      assert_int_equal(n, (int)strlen(buf));
      if (!reads_back(buf, x)) fail_msg("%a written %s", x, buf);
      printf_shortest(x, ref);
      /* subnormals: the shortest of %.15g..%.17g */
      if (fabs(x) >= DBL_MIN && strlen(buf) > strlen(ref)) fail_msg("%a: %s, printf %s", x, buf, ref);
    }
  }
  an_fmt_double(0.04, buf);
  assert_string_equal(buf, "0.04");
  an_fmt_double(-0.0, buf);
  assert_string_equal(buf, "-0");
  an_fmt_double(1e23, buf);
  assert_string_equal(buf, "1e+23");
  an_fmt_double(123456.0, buf);
  assert_string_equal(buf, "123456");
  an_fmt_double(NAN, buf);
  snprintf(ref, sizeof ref, "%.17g", NAN);
  assert_string_equal(buf, ref);
  an_fmt_double(-INFINITY, buf);
  assert_string_equal(buf, "-inf");
}

/* 300 000 doubles of every kind: random bits, ratios, scaled integers. */
static void test_random_values_read_back_shortest(void **state) {
  (void)state;
  uint64_t s = 88172645463325252ull;
  long n = 0, other = 0;
  char buf[40], ref[40];
  for (long i = 0; i < 300000; i++) {
    uint64_t u = next(&s);
    double x;
    if (i % 3 == 0) memcpy(&x, &u, sizeof x);
    else if (i % 3 == 1) x = (double)(u % 100000) / (double)(1 + (u >> 40) % 1000);
    else x = (double)(int64_t)u * 1e-18 * pow(10, (int)(u % 40) - 20);
    if (!isfinite(x)) continue;
    n++;
    an_fmt_double(x, buf);
    if (!reads_back(buf, x)) fail_msg("%a written %s", x, buf);
    printf_shortest(x, ref);
    if (fabs(x) < DBL_MIN) continue; /* subnormals: the shortest of %.15g..%.17g */
    if (strlen(buf) > strlen(ref)) other++;
  }
  /* longer only where the n-digit rounding of the 17-digit one is not the
   * correctly rounded n digits (a double rounding): rare */
  if (other > n / 1000) fail_msg("%ld of %ld longer than the shortest", other, n);
  print_message("%ld values, %ld with a digit more than printf's shortest\n", n, other);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_hard_values),
      cmocka_unit_test(test_random_values_read_back_shortest),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
