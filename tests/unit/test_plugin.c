/**
 * @file test_plugin.c
 * @brief The registry: built-in stages are found by name, a user's shared
 * object (build/tests/libsdtest.so, built like a user would) is loaded
 * with dlopen and its stage found; bad objects are refused with the path.
 */
#include <stdlib.h>
#include <string.h>

#include "stage.h"
#include "test_util.h"

static void builtins_are_found(void **state) {
  (void)state;
  assert_non_null(sd_stage_find("gravity"));
  assert_non_null(sd_stage_find("out.hdf5"));
  assert_non_null(sd_integrator_find("symplectic"));
  assert_null(sd_stage_find("no.such.stage"));
}

static void shared_object_is_loaded(void **state) {
  (void)state;
  const char *so = getenv("SD_TEST_PLUGIN");
  assert_non_null(so);
  sd_error e = {0};
  assert_null(sd_stage_find("test.repulsion"));
  if (sd_plugin_load(so, "plugins[0]", &e) != SD_OK)
    fail_msg("%s", e.msg);
  const sd_stage *s = sd_stage_find("test.repulsion");
  assert_non_null(s);
  assert_int_equal(s->version, SD_STAGE_V1);
  assert_string_equal(s->options[0].key, "k");
  assert_true(s->phases & (1u << SD_PHASE_RATES));
  sd_plugins_unload();
  assert_null(sd_stage_find("test.repulsion"));
}

static void bad_objects_are_refused(void **state) {
  (void)state;
  sd_error e = {0};
  assert_int_equal(sd_plugin_load("/nonexistent/lib.so", "plugins[1]", &e),
                   SD_ERR_INPUT);
  assert_non_null(strstr(e.msg, "plugins[1] = \"/nonexistent/lib.so\""));
  memset(&e, 0, sizeof e);
  /* A real shared object that exports no sd_plugin table. */
  assert_int_equal(sd_plugin_load("libm.so.6", "plugins[0]", &e), SD_ERR_INPUT);
  assert_non_null(strstr(e.msg, "plugins[0]"));
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(builtins_are_found),
      cmocka_unit_test(shared_object_is_loaded),
      cmocka_unit_test(bad_objects_are_refused),
  };
  return cmocka_run_group_tests_name("plugin", tests, NULL, NULL);
}
