/**
 * @file test_options.c
 * @brief Option tables and --set: defaults, types, ranges, unknown keys,
 * and messages that name the JSON path and the value.
 */
#include <cJSON.h>
#include <string.h>

#include "case.h"
#include "options.h"
#include "test_util.h"

typedef struct demo {
  double alpha;
  int n, flag, which;
  double v[3];
  char s[SD_OPT_STR_MAX];
} demo;

/* clang-format off */
static const sd_option demo_opts[] = {
    {"alpha", "viscosity", "1", SD_OPT_DOUBLE, offsetof(demo, alpha), 0.1, 0, 2, 0, NULL, {0}},
    {"n", "every n steps", "1", SD_OPT_INT, offsetof(demo, n), 30, 1, 1000, 0, NULL, {0}},
    {"flag", "on or off", "", SD_OPT_BOOL, offsetof(demo, flag), 1, 0, 1, 0, NULL, {0}},
    {"which", "kernel", "", SD_OPT_CHOICE, offsetof(demo, which), 1, 0, 0, 0, "cubic|wendland", {0}},
    {"v", "vector", "m", SD_OPT_VEC3, offsetof(demo, v), 0, -10, 10, 0, NULL, {1, 2, 3}},
    {"s", "label", "", SD_OPT_STRING, offsetof(demo, s), 0, 0, 0, 0, "dflt", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int apply(const char *json, demo *d, sd_error *err) {
  cJSON *o = cJSON_Parse(json);
  memset(err, 0, sizeof *err);
  int rc = sd_options_apply(demo_opts, o, "pipeline.rates[0]", "stage", d, err);
  cJSON_Delete(o);
  return rc;
}

static void defaults_fill_every_slot(void **state) {
  (void)state;
  demo d;
  sd_error e;
  assert_int_equal(apply("{}", &d, &e), SD_OK);
  assert_true(d.alpha == 0.1);
  assert_int_equal(d.n, 30);
  assert_int_equal(d.flag, 1);
  assert_int_equal(d.which, 1);
  assert_true(d.v[2] == 3);
  assert_string_equal(d.s, "dflt");
}

static void values_are_read(void **state) {
  (void)state;
  demo d;
  sd_error e;
  assert_int_equal(
      apply("{\"stage\": \"x\", \"alpha\": 0.5, \"n\": 7, \"flag\": "
            "false, \"which\": \"cubic\", \"v\": [0, -1, 2.5], "
            "\"s\": \"abc\"}",
            &d, &e),
      SD_OK);
  assert_true(d.alpha == 0.5);
  assert_int_equal(d.n, 7);
  assert_int_equal(d.flag, 0);
  assert_int_equal(d.which, 0);
  assert_true(d.v[1] == -1 && d.v[2] == 2.5);
  assert_string_equal(d.s, "abc");
}

static void errors_name_path_and_value(void **state) {
  (void)state;
  static const struct {
    const char *json, *expect;
  } bad[] = {
      {"{\"alpha\": 3.5}", "pipeline.rates[0].alpha = 3.5 is outside [0, 2]"},
      {"{\"alfa\": 0.5}", "pipeline.rates[0].alfa: unknown key"},
      {"{\"n\": 2.5}", "pipeline.rates[0].n = 2.5 must be an integer"},
      {"{\"alpha\": \"big\"}",
       "pipeline.rates[0].alpha = \"big\" must be a number"},
      {"{\"flag\": 1}", "pipeline.rates[0].flag = 1 must be true or false"},
      {"{\"which\": \"quintic\"}",
       "pipeline.rates[0].which = \"quintic\" must be one of"},
      {"{\"v\": [1, 2]}", "pipeline.rates[0].v = [1,2] must be an array of 3"},
      {"{\"v\": [1, 2, 30]}", "pipeline.rates[0].v[2] = 30 is outside"},
      {"[1]", "pipeline.rates[0] = [1] must be an object"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    demo d;
    sd_error e;
    assert_int_equal(apply(bad[k].json, &d, &e), SD_ERR_INPUT);
    if (!strstr(e.msg, bad[k].expect))
      fail_msg("for %s got \"%s\"", bad[k].json, e.msg);
  }
}

static void set_overrides_by_dotted_path(void **state) {
  (void)state;
  cJSON *root = cJSON_Parse("{\"dp\": 0.1, \"time\": {\"end\": 1}, "
                            "\"particles\": [{\"min\": [0,0,0]}]}");
  sd_error e = {0};
  assert_int_equal(sd_case_set(root, "dp=0.02", &e), SD_OK);
  assert_int_equal(sd_case_set(root, "time.end=0.5", &e), SD_OK);
  assert_int_equal(sd_case_set(root, "particles[0].min=[1,2,3]", &e), SD_OK);
  assert_int_equal(sd_case_set(root, "particles.0.name=block", &e), SD_OK);
  assert_int_equal(sd_case_set(root, "physics.rho0=998", &e), SD_OK);
  assert_true(cJSON_GetObjectItem(root, "dp")->valuedouble == 0.02);
  cJSON *t = cJSON_GetObjectItem(root, "time");
  assert_true(cJSON_GetObjectItem(t, "end")->valuedouble == 0.5);
  cJSON *p0 = cJSON_GetArrayItem(cJSON_GetObjectItem(root, "particles"), 0);
  assert_true(
      cJSON_GetArrayItem(cJSON_GetObjectItem(p0, "min"), 2)->valuedouble == 3);
  assert_string_equal(cJSON_GetObjectItem(p0, "name")->valuestring, "block");
  cJSON *ph = cJSON_GetObjectItem(root, "physics");
  assert_true(cJSON_GetObjectItem(ph, "rho0")->valuedouble == 998);
  /* null removes an array element (a stage from a pipeline) or a key. */
  assert_int_equal(sd_case_set(root, "particles[0].min=null", &e), SD_OK);
  assert_null(cJSON_GetObjectItem(p0, "min"));
  assert_int_equal(sd_case_set(root, "particles[0]=null", &e), SD_OK);
  assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(root, "particles")),
                   0);
  /* One past the end appends; two past it, or a key below it, do not. */
  assert_int_equal(sd_case_set(root, "particles[0]={\"name\":\"a\"}", &e),
                   SD_OK);
  assert_int_equal(sd_case_set(root, "particles[1]=\"b\"", &e), SD_OK);
  cJSON *ps = cJSON_GetObjectItem(root, "particles");
  assert_int_equal(cJSON_GetArraySize(ps), 2);
  assert_string_equal(cJSON_GetArrayItem(ps, 1)->valuestring, "b");
  assert_int_equal(sd_case_set(root, "particles[3]=1", &e), SD_ERR_INPUT);
  memset(&e, 0, sizeof e);
  assert_int_equal(sd_case_set(root, "particles[2].name=c", &e), SD_ERR_INPUT);
  memset(&e, 0, sizeof e);
  assert_int_equal(sd_case_set(root, "particles[2]=null", &e), SD_ERR_INPUT);
  assert_int_equal(cJSON_GetArraySize(ps), 2);
  assert_int_equal(sd_case_set(root, "particles[1]=null", &e), SD_OK);
  assert_int_equal(sd_case_set(root, "particles[0]=null", &e), SD_OK);
  memset(&e, 0, sizeof e);
  /* Errors: missing '=', index out of range, through a number. */
  assert_int_equal(sd_case_set(root, "dp", &e), SD_ERR_INPUT);
  memset(&e, 0, sizeof e);
  assert_int_equal(sd_case_set(root, "particles[0].min=1", &e), SD_ERR_INPUT);
  assert_non_null(strstr(e.msg, "particles[0] does not exist"));
  memset(&e, 0, sizeof e);
  assert_int_equal(sd_case_set(root, "dp.x=1", &e), SD_ERR_INPUT);
  assert_non_null(strstr(e.msg, "dp is not an object"));
  cJSON_Delete(root);
}

/* An element addressed by its stage or name: a stage given as a bare
 * string becomes an object that takes the option; no match, two matches
 * and replacing the element itself are refused. */
static void set_addresses_elements_by_name(void **state) {
  (void)state;
  cJSON *root = cJSON_Parse(
      "{\"pipeline\": {\"rates\": [\"gravity\", {\"stage\": \"sph.forces\", "
      "\"alpha\": 0.1}, \"sph.eos\", \"x.y\", \"x.y\"]},"
      "\"particles\": [{\"type\": \"tank\", \"name\": \"tank\"}]}");
  sd_error e = {0};
  assert_int_equal(
      sd_case_set(root, "pipeline.rates[sph.forces].precision=single", &e),
      SD_OK);
  assert_int_equal(sd_case_set(root, "pipeline.rates[sph.eos].clamp=false", &e),
                   SD_OK);
  assert_int_equal(sd_case_set(root, "particles[tank].layers=2", &e), SD_OK);
  cJSON *rates =
      cJSON_GetObjectItem(cJSON_GetObjectItem(root, "pipeline"), "rates");
  cJSON *f = cJSON_GetArrayItem(rates, 1), *eos = cJSON_GetArrayItem(rates, 2);
  assert_string_equal(cJSON_GetObjectItem(f, "precision")->valuestring,
                      "single");
  assert_true(cJSON_GetObjectItem(f, "alpha")->valuedouble == 0.1);
  assert_string_equal(cJSON_GetObjectItem(eos, "stage")->valuestring,
                      "sph.eos");
  assert_true(cJSON_IsFalse(cJSON_GetObjectItem(eos, "clamp")));
  assert_int_equal(cJSON_GetArraySize(rates), 5);
  cJSON *tank = cJSON_GetArrayItem(cJSON_GetObjectItem(root, "particles"), 0);
  assert_true(cJSON_GetObjectItem(tank, "layers")->valuedouble == 2);
  /* The element itself by name: replaced, or removed by null. */
  assert_int_equal(sd_case_set(root, "pipeline.rates[sph.eos]=\"sph.eos\"", &e),
                   SD_OK);
  assert_string_equal(cJSON_GetArrayItem(rates, 2)->valuestring, "sph.eos");
  assert_int_equal(sd_case_set(root, "pipeline.rates[gravity]=null", &e),
                   SD_OK);
  assert_int_equal(cJSON_GetArraySize(rates), 4);
  assert_string_equal(
      cJSON_GetObjectItem(cJSON_GetArrayItem(rates, 0), "stage")->valuestring,
      "sph.forces");
  const char *bad[][2] = {
      {"pipeline.rates[sph.shepard].every=2", "no element has that"},
      {"pipeline.rates[x.y].a=1", "more than one element"},
      {"pipeline.rates[gravity]=null", "no element has that"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    memset(&e, 0, sizeof e);
    assert_int_equal(sd_case_set(root, bad[k][0], &e), SD_ERR_INPUT);
    if (!strstr(e.msg, bad[k][1]))
      fail_msg("for %s got \"%s\"", bad[k][0], e.msg);
  }
  cJSON_Delete(root);
}

/* A --set value parses whole or is refused: a number with more after it
 * is no number (and not silently its start); a bare word is a string. */
static void set_values_parse_whole(void **state) {
  (void)state;
  cJSON *root = cJSON_Parse("{\"dp\": 0.02, \"time\": {\"end\": 1}}");
  sd_error e = {0};
  const char *bad[] = {"dp=0.04x", "time.end=1e",    "dp=0.5.3",
                       "dp=[1,2",  "dp={\"a\":1} x", "dp=\"abc"};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    memset(&e, 0, sizeof e);
    assert_int_equal(sd_case_set(root, bad[k], &e), SD_ERR_INPUT);
    if (!strstr(e.msg, "is not a whole value"))
      fail_msg("for %s got \"%s\"", bad[k], e.msg);
  }
  assert_true(cJSON_GetObjectItem(root, "dp")->valuedouble == 0.02);
  assert_int_equal(sd_case_set(root, "dp=4e-2", &e), SD_OK);
  assert_true(cJSON_GetObjectItem(root, "dp")->valuedouble == 0.04);
  assert_int_equal(sd_case_set(root, "name=cubic", &e), SD_OK);
  assert_string_equal(cJSON_GetObjectItem(root, "name")->valuestring, "cubic");
  assert_int_equal(sd_case_set(root, "name=\"3d\"", &e), SD_OK);
  assert_string_equal(cJSON_GetObjectItem(root, "name")->valuestring, "3d");
  cJSON_Delete(root);
}

/* Every option of every stage has help text and units (a table entry
 * without them would document nothing). */
static void check_doc(const sd_stage *s, void *ctx) {
  (void)ctx;
  assert_non_null(s->description);
  assert_true(strlen(s->description) > 10);
  for (const sd_option *o = s->options; o && o->key; o++) {
    assert_non_null(o->help);
    assert_true(strlen(o->help) > 3);
    assert_non_null(o->units);
  }
}

static void every_stage_option_is_documented(void **state) {
  (void)state;
  sd_stage_foreach(check_doc, NULL);
  for (const sd_case_section *s = sd_case_sections; s->key; s++)
    for (const sd_option *o = s->table; o->key; o++) {
      assert_true(strlen(o->help) > 3);
      assert_non_null(o->units);
    }
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(defaults_fill_every_slot),
      cmocka_unit_test(values_are_read),
      cmocka_unit_test(errors_name_path_and_value),
      cmocka_unit_test(set_overrides_by_dotted_path),
      cmocka_unit_test(set_addresses_elements_by_name),
      cmocka_unit_test(set_values_parse_whole),
      cmocka_unit_test(every_stage_option_is_documented),
  };
  return cmocka_run_group_tests_name("options", tests, NULL, NULL);
}
