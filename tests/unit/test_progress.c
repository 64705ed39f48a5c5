/**
 * @file test_progress.c
 * @brief The progress line fits the terminal (core/run.h,
 * sd_run_progress_text): never wider than cols - 1 (a wider line wraps
 * and leaves a line per update), cut at whole fields in their order of
 * importance (clock, share, time left, rate, step, dt), the clock kept
 * even where it must be cut itself.
 */
#include <string.h>

#include "run.h"
#include "test_util.h"

static int text(int cols, char *buf, size_t n) {
  return sd_run_progress_text(0.25, 2.5, 0.1, 3725.0, 12.0, 1500, 1.7e-4,
                              "cfl.acoustic", cols, buf, n);
}

static void fits_the_width_by_whole_fields(void **state) {
  (void)state;
  char wide[512], line[512];
  const int all = text(1000, wide, sizeof wide);
  assert_int_equal(all, (int)strlen(wide));
  assert_non_null(strstr(wide, "t = 0.2500 / 2.5000 s"));
  assert_non_null(strstr(wide, "ETA 1:02:05"));
  assert_non_null(strstr(wide, "dt 1.70e-04 (cfl.acoustic)"));
  int prev = 0;
  for (int cols = 2; cols <= all + 2; cols++) {
    const int len = text(cols, line, sizeof line);
    assert_int_equal(len, (int)strlen(line));
    assert_true(len <= cols - 1);
    assert_true(len >= prev); /* a wider terminal never shows less */
    prev = len;
    /* a prefix of the full line, ending where a field ends (or the clock
     * itself cut) */
    assert_memory_equal(line, wide, (size_t)len);
    const int first = (int)strlen("  t = 0.2500 / 2.5000 s");
    if (len > first)
      assert_true(wide[len] == 0 || (wide[len] == ' ' && wide[len + 1] == ' '));
  }
  assert_int_equal(text(all + 1, line, sizeof line), all);
  /* a small buffer is never overrun */
  char tiny[8];
  assert_true(text(1000, tiny, sizeof tiny) < (int)sizeof tiny);
  assert_int_equal(strlen(tiny), 7);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(fits_the_width_by_whole_fields),
  };
  return cmocka_run_group_tests_name("progress", tests, NULL, NULL);
}
