/**
 * @file test_writers.c
 * @brief bodies.csv and the bodies of summary.json, fed by hand as the
 * DEM stages will feed them; probes.csv rows; CSV series cut back to the
 * checkpoint's time on restart.
 */
#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../../plugins/io/csv.h"
#include "summary.h"
#include "test_util.h"

static char dir[64];

static int setup(void **state) {
  (void)state;
  snprintf(dir, sizeof dir, "/tmp/sd-writers-XXXXXX");
  return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state) {
  (void)state;
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  return system(cmd);
}

static char *slurp(const char *path) {
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  static char buf[65536];
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  buf[n] = '\0';
  fclose(f);
  return buf;
}

static void two_bodies(sd_sim *sim) {
  memset(sim, 0, sizeof *sim);
  snprintf(sim->out_dir, sizeof sim->out_dir, "%s", dir);
  sd_particles_init(&sim->P);
  sim->bodies.n = 2;
  sim->bodies.b = calloc(2, sizeof(sd_body));
  for (int i = 0; i < 2; i++) {
    sd_body *b = &sim->bodies.b[i];
    snprintf(b->name, sizeof b->name, "cube%d", i);
    b->mass = 2.7;
    b->volume = 0.003375;
    b->x[0] = 1.0 + i;
    b->q[0] = 1.0;
    b->v[2] = -0.5 * i;
    b->w[1] = 0.25;
    b->inertia[0] = b->inertia[1] = b->inertia[2] = 0.01;
    b->bbox_body[0][0] = -0.075;
    b->bbox_body[1][0] = 0.075;
  }
}

static void bodies_csv_rows_follow_the_contract(void **state) {
  (void)state;
  sd_sim sim;
  two_bodies(&sim);
  const sd_stage *st = sd_stage_find("out.bodies");
  assert_non_null(st);
  void *priv = calloc(1, st->priv_size);
  sd_error e = {0};
  assert_int_equal(st->init(&sim, priv, &e), SD_OK);
  for (int k = 0; k < 3; k++) {
    sim.t = 0.5 * k;
    assert_int_equal(st->run(&sim, priv), SD_OK);
  }
  st->uninit(&sim, priv);
  char path[128];
  snprintf(path, sizeof path, "%s/bodies.csv", dir);
  char *text = slurp(path);
  assert_true(
      strncmp(text, "t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz\n", 43) == 0);
  int rows = 0;
  for (char *c = text; *c; c++)
    rows += *c == '\n';
  assert_int_equal(rows, 1 + 3 * 2);
  /* Row of body 1 at t = 1: x = 2, vz = -0.5, wy = 0.25. */
  assert_non_null(strstr(text, "\n1,1,2,0,0,1,0,0,0,0,0,-0.5,0,0.25,0\n"));

  /* A restart at t = 0.5 keeps the rows up to 0.5 and drops t = 1. */
  sim.restarted = 1;
  sim.t = 0.5;
  memset(priv, 0, st->priv_size);
  assert_int_equal(st->init(&sim, priv, &e), SD_OK);
  st->uninit(&sim, priv);
  text = slurp(path);
  assert_null(strstr(text, "\n1,"));
  assert_non_null(strstr(text, "\n0.5,1,"));
  free(priv);
  free(sim.bodies.b);
  sd_particles_free(&sim.P);
}

static void summary_lists_bodies(void **state) {
  (void)state;
  sd_sim sim;
  two_bodies(&sim);
  static const sd_integrator none = {.name = "none"};
  sim.integrator = &none;
  sd_run_result res = {.status = "done", .wall_s = 2.0, .steps = 10};
  char path[128];
  snprintf(path, sizeof path, "%s/summary.json", dir);
  assert_int_equal(sd_summary_write(&sim, &res, NULL, path), SD_OK);
  cJSON *s = cJSON_Parse(slurp(path));
  assert_non_null(s);
  cJSON *b = cJSON_GetObjectItem(s, "bodies");
  assert_int_equal(cJSON_GetArraySize(b), 2);
  cJSON *b1 = cJSON_GetArrayItem(b, 1);
  assert_int_equal(cJSON_GetObjectItem(b1, "id")->valueint, 1);
  assert_string_equal(cJSON_GetObjectItem(b1, "name")->valuestring, "cube1");
  assert_true(cJSON_GetObjectItem(b1, "mass")->valuedouble == 2.7);
  cJSON *bb = cJSON_GetObjectItem(b1, "bbox_body");
  assert_true(cJSON_GetArrayItem(cJSON_GetArrayItem(bb, 1), 0)->valuedouble ==
              0.075);
  assert_int_equal(cJSON_GetObjectItem(s, "n_bodies")->valueint, 2);
  cJSON_Delete(s);
  free(sim.bodies.b);
  sd_particles_free(&sim.P);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(bodies_csv_rows_follow_the_contract),
      cmocka_unit_test(summary_lists_bodies),
  };
  return cmocka_run_group_tests_name("writers", tests, setup, teardown);
}
