/**
 * @file test_particles.c
 * @brief The particle store: fields by name, growth, permutation,
 * compaction and copy keep every field consistent.
 */
#include <string.h>

#include "particles.h"
#include "test_util.h"

static void core_fields_exist_at_their_indices(void **state) {
  (void)state;
  sd_particles p;
  sd_particles_init(&p);
  assert_int_equal(sd_particles_find(&p, "position"), SD_POS);
  assert_int_equal(sd_particles_find(&p, "kind"), SD_KINDF);
  assert_int_equal(sd_particles_find(&p, "id"), SD_ID);
  assert_int_equal(p.nfields, SD_NCORE);
  sd_particles_free(&p);
}

static void add_field_finds_or_refuses(void **state) {
  (void)state;
  sd_particles p;
  sd_particles_init(&p);
  int f = sd_particles_add_field(&p, "test.w", SD_F32, 1, 0);
  assert_true(f >= SD_NCORE);
  assert_int_equal(sd_particles_add_field(&p, "test.w", SD_F32, 1, 0), f);
  assert_int_equal(sd_particles_add_field(&p, "test.w", SD_F64, 1, 0), -1);
  assert_int_equal(sd_particles_add_field(&p, "test.v", SD_F64, 4, 0), -1);
  sd_particles_free(&p);
}

static void resize_permute_compact_copy(void **state) {
  (void)state;
  sd_particles p;
  sd_particles_init(&p);
  int w = sd_particles_add_field(&p, "test.w", SD_F32, 1, 0);
  int sc =
      sd_particles_add_field(&p, "test.scratch", SD_F64, 1, SD_FIELD_SCRATCH);
  /* checkpointed: position, velocity (24 each), density, pressure, mass
   * (8 each), kind (1), body (4), id (8); besides them acceleration (24),
   * density_rate (8), test.w (4) and test.scratch (8) */
  assert_int_equal(sd_particles_bytes_per_particle(&p, SD_FIELD_CHECKPOINT),
                   85);
  assert_int_equal(sd_particles_bytes_per_particle(&p, 0), 85 + 44);
  assert_int_equal(sd_particles_bytes_per_particle(&p, SD_FIELD_SCRATCH), 40);
  const size_t n = 1000;
  sd_particles_resize(&p, n);
  for (size_t i = 0; i < n; i++) {
    sd_i64(&p, SD_ID)[i] = (int64_t)i;
    sd_f64(&p, SD_POS, 2)[i] = 0.5 * (double)i;
    sd_f32(&p, w, 0)[i] = (float)i;
    sd_i8(&p, SD_KINDF)[i] = (int8_t)(i % 3);
    sd_f64(&p, sc, 0)[i] = (double)i;
  }
  /* Reverse the order. */
  size_t perm[1000];
  for (size_t i = 0; i < n; i++)
    perm[i] = n - 1 - i;
  sd_particles_permute(&p, perm);
  for (size_t i = 0; i < n; i++) {
    int64_t id = sd_i64(&p, SD_ID)[i];
    assert_int_equal(id, (int64_t)(n - 1 - i));
    assert_true(sd_f64(&p, SD_POS, 2)[i] == 0.5 * (double)id);
    assert_true(sd_f32(&p, w, 0)[i] == (float)id);
    assert_int_equal(sd_i8(&p, SD_KINDF)[i], id % 3);
    assert_true(sd_f64(&p, sc, 0)[i] == (double)i); /* not carried */
  }
  /* Drop every particle of kind 0. */
  unsigned char keep[1000];
  for (size_t i = 0; i < n; i++)
    keep[i] = sd_i8(&p, SD_KINDF)[i] != 0;
  size_t m = sd_particles_compact(&p, keep);
  assert_int_equal(m, n - 334);
  for (size_t i = 0; i < m; i++) {
    int64_t id = sd_i64(&p, SD_ID)[i];
    assert_true(id % 3 != 0);
    assert_true(sd_f32(&p, w, 0)[i] == (float)id);
    if (i)
      assert_true(id < sd_i64(&p, SD_ID)[i - 1]); /* order kept */
  }
  sd_particles q;
  memset(&q, 0, sizeof q);
  sd_particles_copy_kept(&q, &p);
  assert_int_equal(q.n, m);
  assert_int_equal(q.nfields, p.nfields);
  /* the checkpointed fields copied, the others without storage */
  for (int f = 0; f < p.nfields; f++) {
    assert_string_equal(q.field[f].name, p.field[f].name);
    const int kept = (p.field[f].flags & SD_FIELD_CHECKPOINT) != 0;
    for (int c = 0; c < p.field[f].ncomp; c++)
      if (kept)
        assert_memory_equal(q.field[f].comp[c], p.field[f].comp[c],
                            m * sd_dtype_size(p.field[f].type));
      else
        assert_null(q.field[f].comp[c]);
  }
  assert_null(q.field[w].comp[0]); /* test.w has no checkpoint flag */
  assert_memory_equal(sd_i64(&q, SD_ID), sd_i64(&p, SD_ID),
                      m * sizeof(int64_t));
  sd_particles_copy_kept(&q, &p); /* again: into the storage it has */
  assert_memory_equal(sd_f64(&q, SD_POS, 2), sd_f64(&p, SD_POS, 2),
                      m * sizeof(double));
  /* Growing again zero-fills: no stale values come back, in any field
   * (the sort trades 8-byte arrays with its scratch buffer, whose tail
   * holds old data). */
  sd_particles_resize(&p, n);
  for (int f = 0; f < p.nfields; f++)
    for (int c = 0; c < p.field[f].ncomp; c++) {
      const size_t es = sd_dtype_size(p.field[f].type);
      const unsigned char *a = p.field[f].comp[c];
      for (size_t b = m * es; b < n * es; b++)
        assert_int_equal(a[b], 0);
    }
  sd_particles_free(&p);
  sd_particles_free(&q);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(core_fields_exist_at_their_indices),
      cmocka_unit_test(add_field_finds_or_refuses),
      cmocka_unit_test(resize_permute_compact_copy),
  };
  return cmocka_run_group_tests_name("particles", tests, NULL, NULL);
}
