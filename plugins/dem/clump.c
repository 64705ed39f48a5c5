/**
 * @file clump.c
 * @brief Clumps of spheres P(dim, R) from box, sphere, cylinder and mesh
 * shapes, and their mass properties (clump.h).
 */
#include "clump.h"

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_matrix.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../../core/geometry.h"
#include "rigid.h"

void dem_shape_bbox(const dem_shape *s, double lo[3], double hi[3]) {
  for (int d = 0; d < 3; d++) {
    double e;
    switch (s->type) {
    case DEM_SHAPE_BOX:
      e = 0.5 * s->size[d];
      break;
    case DEM_SHAPE_SPHERE:
      e = s->radius;
      break;
    case DEM_SHAPE_CYLINDER:
      e = d == 2 ? 0.5 * s->length : s->radius;
      break;
    default:
      lo[d] = s->mesh.lo[d];
      hi[d] = s->mesh.hi[d];
      continue;
    }
    lo[d] = -e;
    hi[d] = e;
  }
}

/* Depth of p inside the shape: the distance to the surface, negative
 * outside (for box and cylinder exact inside, a lower bound outside). */
double dem_shape_depth(const dem_shape *s, const double p[3]) {
  switch (s->type) {
  case DEM_SHAPE_BOX: {
    double m = INFINITY;
    for (int d = 0; d < 3; d++)
      m = fmin(m, 0.5 * s->size[d] - fabs(p[d]));
    return m;
  }
  case DEM_SHAPE_SPHERE:
    return s->radius - sqrt(sd_dot(p, p));
  case DEM_SHAPE_CYLINDER:
    return fmin(s->radius - hypot(p[0], p[1]), 0.5 * s->length - fabs(p[2]));
  default: {
    const double dist = sd_mesh_distance(&s->mesh, p);
    return sd_mesh_winding(&s->mesh, p) > 0.5 ? dist : -dist;
  }
  }
}

void dem_shape_mirror(const dem_shape *s, const double p[3], double g[3]) {
  double c[3] = {p[0], p[1], p[2]}; /* nearest surface point */
  switch (s->type) {
  case DEM_SHAPE_BOX: {
    /* The nearest face; a point as near to two or three faces (on the
     * lattice: edges and corners) is mirrored through the edge or corner
     * (English et al. 2021), so that the choice never rests on round-off
     * and mirror-symmetric bodies get mirror-symmetric ghost nodes. */
    const double hi[3] = {0.5 * s->size[0], 0.5 * s->size[1], 0.5 * s->size[2]};
    const double lo[3] = {-hi[0], -hi[1], -hi[2]};
    sd_box_surface_point(lo, hi, 3, p, c);
    break;
  }
  case DEM_SHAPE_SPHERE: {
    const double r = sqrt(sd_dot(p, p));
    for (int d = 0; d < 3; d++)
      c[d] = r > 0 ? p[d] * s->radius / r : (d == 2 ? s->radius : 0);
    break;
  }
  case DEM_SHAPE_CYLINDER: {
    const double rho = hypot(p[0], p[1]);
    const double ds = s->radius - rho, dc = 0.5 * s->length - fabs(p[2]);
    const double tol = 1e-9 * fmax(s->radius, s->length);
    if (ds <= dc + tol) { /* the side (and the rim, if as near) */
      c[0] = rho > 0 ? p[0] * s->radius / rho : s->radius;
      c[1] = rho > 0 ? p[1] * s->radius / rho : 0;
    }
    if (dc <= ds + tol)
      c[2] = copysign(0.5 * s->length, p[2]);
    break;
  }
  default:
    sd_mesh_closest(&s->mesh, p, c);
  }
  for (int d = 0; d < 3; d++)
    g[d] = 2.0 * c[d] - p[d];
}

/* Largest sphere radius that fits: half the smallest extent of the box
 * (mesh: of its bounding box, an upper bound checked by the fill). */
static double shape_inradius(const dem_shape *s) {
  double lo[3], hi[3];
  dem_shape_bbox(s, lo, hi);
  double m = INFINITY;
  for (int d = 0; d < 3; d++)
    m = fmin(m, 0.5 * (hi[d] - lo[d]));
  return m;
}

void dem_shape_lattice_step(const dem_shape *s, double dp, int n[3],
                            double step[3]) {
  double lo[3], hi[3];
  dem_shape_bbox(s, lo, hi);
  for (int d = 0; d < 3; d++) {
    n[d] = (int)fmax(1.0, (double)lround((hi[d] - lo[d]) / dp));
    step[d] = (hi[d] - lo[d]) / n[d];
  }
}

size_t dem_shape_lattice(const dem_shape *s, double dp, double depth,
                         double **pts, double *cell_volume) {
  double lo[3], hi[3], step[3];
  int n[3];
  dem_shape_bbox(s, lo, hi);
  dem_shape_lattice_step(s, dp, n, step);
  *cell_volume = step[0] * step[1] * step[2];
  size_t m = 0, cap = 64;
  double *p = sd_malloc(3 * cap * sizeof *p);
  for (int k = 0; k < n[2]; k++)
    for (int j = 0; j < n[1]; j++)
      for (int i = 0; i < n[0]; i++) {
        const double q[3] = {lo[0] + (i + 0.5) * step[0],
                             lo[1] + (j + 0.5) * step[1],
                             lo[2] + (k + 0.5) * step[2]};
        const double dq = dem_shape_depth(s, q);
        if (dq <= 0 || dq >= depth)
          continue;
        if (m == cap)
          p = sd_realloc(p, 3 * (cap *= 2) * sizeof *p);
        memcpy(p + 3 * m++, q, sizeof q);
      }
  *pts = p;
  return m;
}

void dem_clump_free(dem_clump *c) {
  free(c->c);
  free(c->surface);
  memset(c, 0, sizeof *c);
}

int dem_clump_build(const dem_shape *s, int dim, double sparsity,
                    const char *path, dem_clump *c, sd_error *err) {
  memset(c, 0, sizeof *c);
  double lo[3], hi[3], L = 0;
  dem_shape_bbox(s, lo, hi);
  for (int d = 0; d < 3; d++)
    L = fmax(L, hi[d] - lo[d]);
  const double delta = L / dim;
  const double r = fmin(delta / sparsity, shape_inradius(s));
  /* Lattice over the eroded bounding box, spacing ~delta, spanning it. */
  int n[3];
  double x0[3], step[3];
  for (int d = 0; d < 3; d++) {
    const double e = (hi[d] - lo[d]) - 2 * r;
    n[d] = e > 1e-12 * L ? (int)lround(e / delta) + 1 : 1;
    if (n[d] < 2 && e > 1e-12 * L)
      n[d] = 2;
    step[d] = n[d] > 1 ? e / (n[d] - 1) : 0;
    x0[d] = n[d] > 1 ? lo[d] + r : 0.5 * (lo[d] + hi[d]);
  }
  const size_t nl = (size_t)n[0] * n[1] * n[2];
  unsigned char *in = sd_calloc(nl, 1);
  const double tol = 1e-9 * L;
  size_t count = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : count)
  for (int k = 0; k < n[2]; k++)
    for (int j = 0; j < n[1]; j++)
      for (int i = 0; i < n[0]; i++) {
        const double p[3] = {x0[0] + i * step[0], x0[1] + j * step[1],
                             x0[2] + k * step[2]};
        const size_t idx = ((size_t)k * n[1] + j) * n[0] + i;
        in[idx] = dem_shape_depth(s, p) >= r - tol;
        count += in[idx];
      }
  if (!count) {
    free(in);
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s: no sphere of radius %g m fits in the shape at "
                        "dim = %d, sparsity = %g",
                        path, r, dim, sparsity);
  }
  c->n = count;
  c->r = r;
  c->c = sd_malloc(3 * count * sizeof *c->c);
  c->surface = sd_malloc(count);
  size_t m = 0;
  for (int k = 0; k < n[2]; k++)
    for (int j = 0; j < n[1]; j++)
      for (int i = 0; i < n[0]; i++) {
        const size_t idx = ((size_t)k * n[1] + j) * n[0] + i;
        if (!in[idx])
          continue;
        /* On the surface when a face neighbour on the lattice is missing:
         * interior spheres are covered by others and never touch first. */
        int surf = 0;
        for (int d = 0; d < 3 && !surf; d++)
          for (int sgn = -1; sgn <= 1 && !surf; sgn += 2) {
            int q[3] = {i, j, k};
            q[d] += sgn;
            if (n[d] == 1)
              continue; /* a single layer along d: decided by the others */
            if (q[d] < 0 || q[d] >= n[d] ||
                !in[((size_t)q[2] * n[1] + q[1]) * n[0] + q[0]])
              surf = 1;
          }
        if (n[0] == 1 || n[1] == 1 || n[2] == 1)
          surf = 1; /* a flat or single-sphere clump is all surface */
        c->c[3 * m] = x0[0] + i * step[0];
        c->c[3 * m + 1] = x0[1] + j * step[1];
        c->c[3 * m + 2] = x0[2] + k * step[2];
        c->surface[m++] = (unsigned char)surf;
      }
  free(in);
  return SD_OK;
}

typedef struct ival {
  double a, b;
} ival;

static int cmp_ival(const void *x, const void *y) {
  const ival *p = x, *q = y;
  return (p->a > q->a) - (p->a < q->a);
}

/* Moments of a set of raw moments into volume, centre and inertia. */
static void moments_to_props(const double M[10], double rho,
                             dem_massprops *mp) {
  /* M: V, Sx, Sy, Sz, Sxx, Syy, Szz, Sxy, Sxz, Syz (about the origin). */
  const double V = M[0];
  mp->volume = V;
  mp->mass = rho * V;
  for (int d = 0; d < 3; d++)
    mp->com[d] = M[1 + d] / V;
  const double *X = mp->com;
  double C[3][3];
  C[0][0] = M[4] - V * X[0] * X[0];
  C[1][1] = M[5] - V * X[1] * X[1];
  C[2][2] = M[6] - V * X[2] * X[2];
  C[0][1] = C[1][0] = M[7] - V * X[0] * X[1];
  C[0][2] = C[2][0] = M[8] - V * X[0] * X[2];
  C[1][2] = C[2][1] = M[9] - V * X[1] * X[2];
  const double tr = C[0][0] + C[1][1] + C[2][2];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      mp->I[i][j] = rho * ((i == j ? tr : 0.0) - C[i][j]);
}

void dem_clump_union_mass(const dem_clump *c, double rho, dem_massprops *mp) {
  const double r = c->r;
  if (c->n == 1) { /* the union of one sphere is that sphere: exact */
    const double V = 4.0 / 3.0 * M_PI * r * r * r;
    memset(mp, 0, sizeof *mp);
    mp->volume = V;
    mp->mass = rho * V;
    memcpy(mp->com, c->c, sizeof mp->com);
    for (int d = 0; d < 3; d++)
      mp->I[d][d] = 0.4 * mp->mass * r * r;
    return;
  }
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (size_t k = 0; k < c->n; k++)
    for (int d = 0; d < 2; d++) {
      lo[d] = fmin(lo[d], c->c[3 * k + d] - r);
      hi[d] = fmax(hi[d], c->c[3 * k + d] + r);
    }
  /* Bins of 2r in x-y hold the spheres each column may cross. */
  const double cell = 2 * r;
  const int nb[2] = {(int)ceil((hi[0] - lo[0]) / cell) + 1,
                     (int)ceil((hi[1] - lo[1]) / cell) + 1};
  size_t *start = sd_calloc((size_t)nb[0] * nb[1] + 1, sizeof *start);
  size_t *order = sd_malloc(c->n * sizeof *order);
  int *bin = sd_malloc(c->n * sizeof *bin);
  for (size_t k = 0; k < c->n; k++) {
    int bx = (int)((c->c[3 * k] - lo[0]) / cell),
        by = (int)((c->c[3 * k + 1] - lo[1]) / cell);
    bin[k] = by * nb[0] + bx;
    start[bin[k] + 1]++;
  }
  for (int b = 0; b < nb[0] * nb[1]; b++)
    start[b + 1] += start[b];
  size_t *fill = sd_malloc((size_t)nb[0] * nb[1] * sizeof *fill);
  memcpy(fill, start, (size_t)nb[0] * nb[1] * sizeof *fill);
  for (size_t k = 0; k < c->n; k++)
    order[fill[bin[k]]++] = k;
  free(fill);
  free(bin);

  const double dc = r / 16;
  const int ncx = (int)ceil((hi[0] - lo[0]) / dc),
            ncy = (int)ceil((hi[1] - lo[1]) / dc);
  const double A = dc * dc;
  /* One row of partial sums per column row, added in order afterwards:
   * the result does not depend on the thread count or schedule. */
  double *Mrow = sd_calloc((size_t)ncx * 10, sizeof *Mrow);
#pragma omp parallel
  {
    size_t cap = 64;
    ival *iv = sd_malloc(cap * sizeof *iv);
#pragma omp for schedule(dynamic, 4)
    for (int ix = 0; ix < ncx; ix++) {
      const double x = lo[0] + (ix + 0.5) * dc;
      const int bx = (int)((x - lo[0]) / cell);
      double *Mt = Mrow + 10 * (size_t)ix;
      for (int iy = 0; iy < ncy; iy++) {
        const double y = lo[1] + (iy + 0.5) * dc;
        const int by = (int)((y - lo[1]) / cell);
        size_t m = 0;
        for (int yy = by - 1; yy <= by + 1; yy++)
          for (int xx = bx - 1; xx <= bx + 1; xx++) {
            if (xx < 0 || yy < 0 || xx >= nb[0] || yy >= nb[1])
              continue;
            const int b = yy * nb[0] + xx;
            for (size_t s = start[b]; s < start[b + 1]; s++) {
              const double *p = c->c + 3 * order[s];
              const double r2 =
                  r * r - (x - p[0]) * (x - p[0]) - (y - p[1]) * (y - p[1]);
              if (r2 <= 0)
                continue;
              const double hz = sqrt(r2);
              if (m == cap)
                iv = sd_realloc(iv, (cap *= 2) * sizeof *iv);
              iv[m++] = (ival){p[2] - hz, p[2] + hz};
            }
          }
        if (!m)
          continue;
        qsort(iv, m, sizeof *iv, cmp_ival);
        /* Merge: the union's chord, and its z moments, exact. */
        double s0 = 0, s1 = 0, s2 = 0, a = iv[0].a, b = iv[0].b;
        for (size_t k = 1; k <= m; k++) {
          if (k < m && iv[k].a <= b) {
            b = fmax(b, iv[k].b);
            continue;
          }
          s0 += b - a;
          s1 += 0.5 * (b * b - a * a);
          s2 += (b * b * b - a * a * a) / 3.0;
          if (k < m)
            a = iv[k].a, b = iv[k].b;
        }
        Mt[0] += A * s0;
        Mt[1] += A * x * s0;
        Mt[2] += A * y * s0;
        Mt[3] += A * s1;
        Mt[4] += A * (x * x + dc * dc / 12) * s0;
        Mt[5] += A * (y * y + dc * dc / 12) * s0;
        Mt[6] += A * s2;
        Mt[7] += A * x * y * s0;
        Mt[8] += A * x * s1;
        Mt[9] += A * y * s1;
      }
    }
    free(iv);
  }
  double M[10] = {0};
  for (int ix = 0; ix < ncx; ix++)
    for (int k = 0; k < 10; k++)
      M[k] += Mrow[10 * (size_t)ix + k];
  free(Mrow);
  free(start);
  free(order);
  moments_to_props(M, rho, mp);
}

void dem_shape_mass(const dem_shape *s, double rho, dem_massprops *mp) {
  memset(mp, 0, sizeof *mp);
  double V = 0, I[3] = {0, 0, 0};
  switch (s->type) {
  case DEM_SHAPE_BOX: {
    const double *a = s->size;
    V = a[0] * a[1] * a[2];
    const double m = rho * V;
    I[0] = m * (a[1] * a[1] + a[2] * a[2]) / 12;
    I[1] = m * (a[0] * a[0] + a[2] * a[2]) / 12;
    I[2] = m * (a[0] * a[0] + a[1] * a[1]) / 12;
    break;
  }
  case DEM_SHAPE_SPHERE: {
    const double R = s->radius;
    V = 4.0 / 3.0 * M_PI * R * R * R;
    I[0] = I[1] = I[2] = 0.4 * rho * V * R * R;
    break;
  }
  case DEM_SHAPE_CYLINDER: {
    const double R = s->radius, H = s->length;
    V = M_PI * R * R * H;
    const double m = rho * V;
    I[0] = I[1] = m * (3 * R * R + H * H) / 12;
    I[2] = 0.5 * m * R * R;
    break;
  }
  default: {
    double c[3], C[3][3];
    sd_mesh_moments(&s->mesh, &V, c, C);
    double M[10] = {V,       c[0] * V, c[1] * V, c[2] * V, C[0][0],
                    C[1][1], C[2][2],  C[0][1],  C[0][2],  C[1][2]};
    moments_to_props(M, rho, mp);
    return;
  }
  }
  mp->volume = V;
  mp->mass = rho * V;
  for (int d = 0; d < 3; d++)
    mp->I[d][d] = I[d];
}

void dem_principal(const double I[3][3], double Ip[3], double R0[3][3]) {
  const double tr = I[0][0] + I[1][1] + I[2][2];
  const double off = fabs(I[0][1]) + fabs(I[0][2]) + fabs(I[1][2]);
  if (off <= 1e-12 * tr) {
    for (int i = 0; i < 3; i++) {
      Ip[i] = I[i][i];
      for (int j = 0; j < 3; j++)
        R0[i][j] = i == j;
    }
    return;
  }
  gsl_matrix *A = gsl_matrix_alloc(3, 3), *V = gsl_matrix_alloc(3, 3);
  gsl_vector *ev = gsl_vector_alloc(3);
  gsl_eigen_symmv_workspace *w = gsl_eigen_symmv_alloc(3);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      gsl_matrix_set(A, i, j, 0.5 * (I[i][j] + I[j][i]));
  gsl_eigen_symmv(A, ev, V, w);
  gsl_eigen_symmv_sort(ev, V, GSL_EIGEN_SORT_VAL_ASC);
  for (int i = 0; i < 3; i++) {
    Ip[i] = gsl_vector_get(ev, i);
    for (int j = 0; j < 3; j++)
      R0[i][j] = gsl_matrix_get(V, i, j);
  }
  /* A proper rotation: flip the last axis if the eigenvectors are left-handed.
   */
  const double c0[3] = {R0[0][0], R0[1][0], R0[2][0]},
               c1[3] = {R0[0][1], R0[1][1], R0[2][1]},
               c2[3] = {R0[0][2], R0[1][2], R0[2][2]};
  double x[3];
  sd_cross(c0, c1, x);
  if (sd_dot(x, c2) < 0)
    for (int i = 0; i < 3; i++)
      R0[i][2] = -R0[i][2];
  gsl_eigen_symmv_free(w);
  gsl_vector_free(ev);
  gsl_matrix_free(A);
  gsl_matrix_free(V);
}
