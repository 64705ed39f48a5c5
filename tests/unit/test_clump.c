/**
 * @file test_clump.c
 * @brief Clumps P(dim, R), mass properties, STL meshes, principal axes and
 * the rigid rotation step (plugins/dem/clump.h, mesh.h, rigid.h).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../../plugins/dem/clump.h"
#include "../../plugins/dem/rigid.h"
#include "test_util.h"

static const double L = 0.15, RHO = 800;

/* A box clump reaches the box's faces exactly and no further. */
static void box_clump_spans_the_box(void **state) {
  (void)state;
  const dem_shape s = {.type = DEM_SHAPE_BOX, .size = {0.3, 0.2, 0.1}};
  dem_clump c;
  sd_error e;
  assert_int_equal(dem_clump_build(&s, 12, 1.0, "b", &c, &e), SD_OK);
  double lo[3] = {INFINITY, INFINITY, INFINITY},
         hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  size_t surf = 0;
  for (size_t k = 0; k < c.n; k++) {
    surf += c.surface[k];
    for (int d = 0; d < 3; d++) {
      lo[d] = fmin(lo[d], c.c[3 * k + d] - c.r);
      hi[d] = fmax(hi[d], c.c[3 * k + d] + c.r);
    }
  }
  for (int d = 0; d < 3; d++) {
    assert_true(fabs(lo[d] + 0.5 * s.size[d]) < 1e-12);
    assert_true(fabs(hi[d] - 0.5 * s.size[d]) < 1e-12);
  }
  assert_true(surf > 0 && surf < c.n); /* an interior exists and is left out */
  dem_clump_free(&c);
}

/* Union mass and inertia converge to the cube's as dim grows: the bumps of
 * the surface are O(r), so the error must at least halve per doubling
 * (first order; measured 8.4, 3.8, 1.8 % in mass, 14.4, 6.5, 3.0 % in inertia
 * for dim 8, 16, 32). */
static void cube_union_mass_converges(void **state) {
  (void)state;
  const dem_shape s = {.type = DEM_SHAPE_BOX, .size = {L, L, L}};
  const double m = RHO * L * L * L, I = m * L * L / 6;
  double em_prev = 1, ei_prev = 1;
  for (int dim = 8; dim <= 32; dim *= 2) {
    dem_clump c;
    sd_error e;
    assert_int_equal(dem_clump_build(&s, dim, 1.0, "b", &c, &e), SD_OK);
    dem_massprops mp;
    dem_clump_union_mass(&c, RHO, &mp);
    const double em = fabs(mp.mass / m - 1), ei = fabs(mp.I[0][0] / I - 1);
    assert_true(em < 0.55 * em_prev && ei < 0.55 * ei_prev);
    for (int d = 0; d < 3; d++) /* symmetric lattice: centre stays put */
      assert_true(fabs(mp.com[d]) < 1e-12);
    em_prev = em;
    ei_prev = ei;
    dem_clump_free(&c);
  }
  assert_true(em_prev < 0.02 && ei_prev < 0.035); /* measured 1.76, 3.00 % */
}

/* Touching spheres (R = 2) on a lattice: union = sum of the spheres, which
 * the column integration must give to its resolution (chords sampled at
 * r/16 across: measured 0.19 %, 0.8 % at r/8; the rims dominate). */
static void touching_spheres_sum(void **state) {
  (void)state;
  const dem_shape s = {.type = DEM_SHAPE_BOX, .size = {0.4, 0.2, 0.2}};
  dem_clump c;
  sd_error e;
  assert_int_equal(dem_clump_build(&s, 4, 2.0, "b", &c, &e), SD_OK);
  assert_int_equal(c.n, 16);
  dem_massprops mp;
  dem_clump_union_mass(&c, 1.0, &mp);
  const double v = 16 * 4.0 / 3.0 * M_PI * pow(c.r, 3);
  assert_true(fabs(mp.volume / v - 1) < 5e-3);
  dem_clump_free(&c);
}

/* One sphere: the clump is the sphere, exact. */
static void single_sphere_is_exact(void **state) {
  (void)state;
  const dem_shape s = {.type = DEM_SHAPE_SPHERE, .radius = 0.01};
  dem_clump c;
  sd_error e;
  assert_int_equal(dem_clump_build(&s, 1, 1.0, "b", &c, &e), SD_OK);
  assert_int_equal(c.n, 1);
  assert_true(fabs(c.r - 0.01) < 1e-15);
  dem_massprops mp;
  dem_clump_union_mass(&c, 2800, &mp);
  const double m = 2800 * 4.0 / 3.0 * M_PI * 1e-6;
  assert_true(fabs(mp.mass / m - 1) < 1e-14);
  assert_true(fabs(mp.I[1][1] / (0.4 * m * 1e-4) - 1) < 1e-14);
  dem_clump_free(&c);
}

/* A unit-ish box as 12 triangles, outward normals; `drop` leaves one out
 * (open mesh), `binary` writes the binary format. */
static void write_box_stl(const char *path, double a, double b, double c,
                          int binary, int drop) {
  const double v[8][3] = {{0, 0, 0}, {a, 0, 0}, {a, b, 0}, {0, b, 0},
                          {0, 0, c}, {a, 0, c}, {a, b, c}, {0, b, c}};
  static const int t[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7},
                               {0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5},
                               {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  FILE *f = fopen(path, binary ? "wb" : "w");
  assert_non_null(f);
  const int n = 12 - drop;
  if (binary) {
    char hdr[80] = "solid but binary";
    fwrite(hdr, 1, 80, f);
    uint32_t nn = (uint32_t)n;
    fwrite(&nn, 4, 1, f);
  } else {
    fprintf(f, "solid box\n");
  }
  for (int k = 0; k < n; k++) {
    if (binary) {
      float r[12] = {0};
      for (int j = 0; j < 3; j++)
        for (int d = 0; d < 3; d++)
          r[3 + 3 * j + d] = (float)v[t[k][j]][d];
      fwrite(r, 4, 12, f);
      uint16_t attr = 0;
      fwrite(&attr, 2, 1, f);
    } else {
      fprintf(f, " facet normal 0 0 0\n  outer loop\n");
      for (int j = 0; j < 3; j++)
        fprintf(f, "   vertex %.17g %.17g %.17g\n", v[t[k][j]][0],
                v[t[k][j]][1], v[t[k][j]][2]);
      fprintf(f, "  endloop\n endfacet\n");
    }
  }
  if (!binary)
    fprintf(f, "endsolid box\n");
  fclose(f);
}

static void stl_box_moments_are_exact(void **state) {
  (void)state;
  const double a = 0.5, b = 0.25, c = 0.125; /* exact in float too */
  for (int bin = 0; bin <= 1; bin++) {
    char path[64];
    snprintf(path, sizeof path, "/tmp/sd_test_box_%d_%d.stl", (int)getpid(),
             bin);
    write_box_stl(path, a, b, c, bin, 0);
    dem_shape s = {.type = DEM_SHAPE_MESH};
    sd_error e;
    assert_int_equal(sd_mesh_read(path, 2.0, "bodies[0].file", &s.mesh, &e),
                     SD_OK);
    remove(path);
    assert_int_equal(s.mesh.ntri, 12);
    dem_massprops mp, ex;
    dem_shape_mass(&s, RHO, &mp);
    const dem_shape box = {.type = DEM_SHAPE_BOX,
                           .size = {2 * a, 2 * b, 2 * c}};
    dem_shape_mass(&box, RHO, &ex);
    assert_true(fabs(mp.volume / ex.volume - 1) < 1e-12);
    assert_true(fabs(mp.com[0] - a) < 1e-12 && fabs(mp.com[1] - b) < 1e-12 &&
                fabs(mp.com[2] - c) < 1e-12);
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++)
        assert_true(fabs(mp.I[i][j] - ex.I[i][j]) < 1e-12 * ex.I[0][0]);
    const double in[3] = {0.3, 0.2, 0.1}, out[3] = {1.3, 0.2, 0.1};
    assert_true(fabs(sd_mesh_winding(&s.mesh, in) - 1) < 1e-9);
    assert_true(fabs(sd_mesh_winding(&s.mesh, out)) < 1e-9);
    assert_true(fabs(sd_mesh_distance(&s.mesh, in) - 0.1) < 1e-12);
    double g[3]; /* nearest face z = 0: the ghost node is at z = -0.1 */
    dem_shape_mirror(&s, in, g);
    assert_true(fabs(g[0] - 0.3) < 1e-12 && fabs(g[1] - 0.2) < 1e-12 &&
                fabs(g[2] + 0.1) < 1e-12);
    /* The clump of the mesh and of the box are the same spheres. */
    dem_clump cm, cb;
    assert_int_equal(dem_clump_build(&s, 6, 1.0, "m", &cm, &e), SD_OK);
    assert_int_equal(dem_clump_build(&box, 6, 1.0, "b", &cb, &e), SD_OK);
    assert_int_equal(cm.n, cb.n);
    dem_clump_free(&cm);
    dem_clump_free(&cb);
    sd_mesh_free(&s.mesh);
  }
}

static void stl_open_mesh_is_an_error(void **state) {
  (void)state;
  char path[64];
  snprintf(path, sizeof path, "/tmp/sd_test_open_%d.stl", (int)getpid());
  write_box_stl(path, 1, 1, 1, 0, 1);
  sd_mesh m;
  sd_error e;
  assert_int_equal(sd_mesh_read(path, 1.0, "bodies[2].file", &m, &e),
                   SD_ERR_INPUT);
  remove(path);
  assert_non_null(strstr(e.msg, "bodies[2].file"));
  assert_non_null(strstr(e.msg, "not closed"));
  assert_int_equal(sd_mesh_read("/nonexistent.stl", 1.0, "f", &m, &e),
                   SD_ERR_INPUT);
}

/* The body's boundary particles for the fluid: a whole number of cells per
 * axis, the nearest to dp (the 20 mm Qiu cube at dp 3 mm: 7 of 2.857 mm),
 * half a cell in from every face, and only those within `depth` of the
 * surface; the lattice and the points agree. */
static void body_lattice_divides_the_box(void **state) {
  (void)state;
  const dem_shape s = {.type = DEM_SHAPE_BOX, .size = {0.02, 0.02, 0.03}};
  int n[3];
  double step[3], *p, cellv;
  dem_shape_lattice_step(&s, 0.003, n, step);
  assert_int_equal(n[0], 7);
  assert_int_equal(n[2], 10);
  assert_true(fabs(step[0] - 0.02 / 7) < 1e-15 &&
              fabs(step[2] - 0.003) < 1e-15);
  /* 2 cells deep: a 7 x 7 x 10 box less its 3 x 3 x 6 core */
  const size_t m =
      dem_shape_lattice(&s, 0.003, 2.0 * step[0] + 1e-9, &p, &cellv);
  assert_int_equal(m, 7 * 7 * 10 - 3 * 3 * 6);
  assert_true(fabs(cellv - step[0] * step[1] * step[2]) < 1e-20);
  /* every point on the lattice, (i + 1/2) step from -size/2 */
  for (size_t k = 0; k < m; k++)
    for (int d = 0; d < 3; d++) {
      const double i = (p[3 * k + d] + 0.5 * s.size[d]) / step[d] - 0.5;
      assert_true(fabs(i - round(i)) < 1e-9 && i > -0.5 && i < n[d] - 0.5);
    }
  free(p);
}

/* Ghost nodes (mDBC): the mirror of an interior point through the nearest
 * point of the surface, for each analytic shape. */
static void mirror_through_nearest_surface(void **state) {
  (void)state;
  const struct {
    dem_shape s;
    double p[3], g[3];
  } c[] = {
      /* box 0.4 x 0.2 x 0.1: nearest face z = 0.05 (depth 0.01) */
      {{.type = DEM_SHAPE_BOX, .size = {0.4, 0.2, 0.1}},
       {0.1, -0.05, 0.04},
       {0.1, -0.05, 0.06}},
      /* nearest face x = -0.2 */
      {{.type = DEM_SHAPE_BOX, .size = {0.4, 0.2, 0.1}},
       {-0.19, 0.0, 0.0},
       {-0.21, 0.0, 0.0}},
      /* as near to x = 0.2 as to y = 0.1: through the edge */
      {{.type = DEM_SHAPE_BOX, .size = {0.4, 0.2, 0.1}},
       {0.19, -0.09, 0.0},
       {0.21, -0.11, 0.0}},
      /* a corner point: through the corner */
      {{.type = DEM_SHAPE_BOX, .size = {0.2, 0.2, 0.2}},
       {-0.09, 0.09, 0.09},
       {-0.11, 0.11, 0.11}},
      /* sphere r = 0.5: radial, 0.3 -> 0.7 */
      {{.type = DEM_SHAPE_SPHERE, .radius = 0.5},
       {0.18, 0.0, 0.24},
       {0.42, 0.0, 0.56}},
      /* cylinder r = 0.3, length 1: the side is nearer (0.1 vs 0.4) */
      {{.type = DEM_SHAPE_CYLINDER, .radius = 0.3, .length = 1.0},
       {0.0, 0.2, 0.1},
       {0.0, 0.4, 0.1}},
      /* the cap z = 0.5 is nearer (0.05 vs 0.3) */
      {{.type = DEM_SHAPE_CYLINDER, .radius = 0.3, .length = 1.0},
       {0.0, 0.0, 0.45},
       {0.0, 0.0, 0.55}},
  };
  for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
    double g[3];
    dem_shape_mirror(&c[k].s, c[k].p, g);
    for (int d = 0; d < 3; d++)
      if (fabs(g[d] - c[k].g[d]) > 1e-12)
        fail_msg("case %zu axis %d: ghost %.15g, want %.15g", k, d, g[d],
                 c[k].g[d]);
    /* The ghost is as far outside as the point is inside (box and
     * cylinder: the depth is exact only off edges and corners). */
    if (k < 2 || k > 3)
      assert_true(fabs(dem_shape_depth(&c[k].s, g) +
                       dem_shape_depth(&c[k].s, c[k].p)) < 1e-12);
  }
}

/* Principal axes of a rotated diagonal tensor come back, as a rotation. */
static void principal_axes_of_a_rotated_tensor(void **state) {
  (void)state;
  const double q[4] = {0.9, 0.3, -0.2, 0.1};
  double qq[4];
  memcpy(qq, q, sizeof qq);
  q_normalize(qq);
  double R[3][3], I[3][3] = {{0}};
  q_to_mat(qq, R);
  const double D[3] = {1.0, 2.0, 3.5};
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      for (int k = 0; k < 3; k++)
        I[i][j] += R[i][k] * D[k] * R[j][k];
  double Ip[3], R0[3][3];
  dem_principal(I, Ip, R0);
  for (int k = 0; k < 3; k++)
    assert_true(fabs(Ip[k] - D[k]) < 1e-12);
  const double det = R0[0][0] * (R0[1][1] * R0[2][2] - R0[1][2] * R0[2][1]) -
                     R0[0][1] * (R0[1][0] * R0[2][2] - R0[1][2] * R0[2][0]) +
                     R0[0][2] * (R0[1][0] * R0[2][1] - R0[1][1] * R0[2][0]);
  assert_true(fabs(det - 1) < 1e-12);
  double q0[4], R1[3][3];
  mat_to_q(R0, q0);
  q_to_mat(q0, R1);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      assert_true(fabs(R1[i][j] - R0[i][j]) < 1e-12);
}

/* Torque-free rotation: a symmetric top spins at constant omega about its
 * axis (angle exact to the step's order); an asymmetric body keeps L
 * exactly and its kinetic energy to the second-order error of the step. */
static double spin_error(double h) {
  const double Ib[3] = {1.0, 1.0, 1.0};
  double q[4] = {1, 0, 0, 0}, L[3] = {0, 0, 2.0};
  for (int k = 0; k < (int)lround(1.0 / h); k++)
    rigid_rotate(q, Ib, L, h);
  /* after 1 s: angle 2 rad about z, q = (cos 1, 0, 0, sin 1) */
  return hypot(q[0] - cos(1.0), q[3] - sin(1.0));
}

static void free_rotation(void **state) {
  (void)state;
  const double e1 = spin_error(2e-3), e2 = spin_error(1e-3);
  assert_true(e2 < 2e-7);                      /* measured 1.4e-7 */
  assert_true(e1 / e2 > 3.8 && e1 / e2 < 4.2); /* second order */

  const double Ia[3] = {1.0, 2.0, 3.0};
  double qa[4] = {1, 0, 0, 0}, La[3] = {0.1, 2.0, 0.05}, w[3];
  rigid_omega(qa, Ia, La, w);
  const double E0 = 0.5 * sd_dot(w, La);
  double Emax = 0;
  for (int k = 0; k < 20000; k++) { /* 20 s: through the tennis-racket flips */
    rigid_rotate(qa, Ia, La, 1e-3);
    rigid_omega(qa, Ia, La, w);
    Emax = fmax(Emax, fabs(0.5 * sd_dot(w, La) / E0 - 1));
  }
  assert_true(Emax < 1e-4);
}

int main(void) {
  sd_test_trap_fp();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(box_clump_spans_the_box),
      cmocka_unit_test(cube_union_mass_converges),
      cmocka_unit_test(touching_spheres_sum),
      cmocka_unit_test(single_sphere_is_exact),
      cmocka_unit_test(stl_box_moments_are_exact),
      cmocka_unit_test(stl_open_mesh_is_an_error),
      cmocka_unit_test(mirror_through_nearest_surface),
      cmocka_unit_test(body_lattice_divides_the_box),
      cmocka_unit_test(principal_axes_of_a_rotated_tensor),
      cmocka_unit_test(free_rotation),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
