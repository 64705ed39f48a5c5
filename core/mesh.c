/**
 * @file mesh.c
 * @brief STL reading and the geometry of closed triangle meshes.
 */
#include "mesh.h"

#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vec3.h"

void sd_mesh_free(sd_mesh *m) {
  free(m->v);
  m->v = NULL;
  m->ntri = 0;
}

static void push_tri(sd_mesh *m, size_t *cap, const double t[9]) {
  if (m->ntri == *cap) {
    *cap = *cap ? 2 * *cap : 64;
    m->v = sd_realloc(m->v, *cap * 9 * sizeof(double));
  }
  memcpy(m->v + 9 * m->ntri++, t, 9 * sizeof(double));
}

/* Binary STL: 80-byte header, uint32 count, 50 bytes per triangle. */
static int read_binary(FILE *f, long size, sd_mesh *m) {
  unsigned char hdr[84];
  if (size < 84 || fread(hdr, 1, 84, f) != 84)
    return -1;
  uint32_t n;
  memcpy(&n, hdr + 80, 4);
  if ((long)n * 50 + 84 != size)
    return -1;
  size_t cap = 0;
  for (uint32_t k = 0; k < n; k++) {
    unsigned char rec[50];
    float fl[12];
    if (fread(rec, 1, 50, f) != 50)
      return -1;
    memcpy(fl, rec, 48);
    double t[9];
    for (int j = 0; j < 9; j++)
      t[j] = fl[3 + j];
    push_tri(m, &cap, t);
  }
  return 0;
}

/* ASCII STL: "facet ... outer loop vertex x y z (x3) endloop endfacet". */
static int read_ascii(FILE *f, sd_mesh *m) {
  char word[64];
  double t[9];
  int nv = 0;
  size_t cap = 0;
  while (fscanf(f, "%63s", word) == 1) {
    if (strcmp(word, "vertex") == 0) {
      if (nv >= 3 || fscanf(f, "%lf %lf %lf", &t[3 * nv], &t[3 * nv + 1],
                            &t[3 * nv + 2]) != 3)
        return -1;
      nv++;
    } else if (strcmp(word, "endloop") == 0) {
      if (nv != 3)
        return -1;
      push_tri(m, &cap, t);
      nv = 0;
    }
  }
  return m->ntri ? 0 : -1;
}

typedef struct edge {
  double a[3], b[3]; /* a < b lexicographically */
  int dir;           /* +1 if the triangle runs a -> b */
} edge;

static int cmp3(const double *a, const double *b) {
  for (int k = 0; k < 3; k++)
    if (a[k] != b[k])
      return a[k] < b[k] ? -1 : 1;
  return 0;
}

static int cmp_edge(const void *x, const void *y) {
  const edge *a = x, *b = y;
  int c = cmp3(a->a, b->a);
  return c ? c : cmp3(a->b, b->b);
}

int sd_mesh_read(const char *file, double scale, const char *path, sd_mesh *m,
                 sd_error *err) {
  memset(m, 0, sizeof *m);
  FILE *f = fopen(file, "rb");
  if (!f)
    return sd_error_set(err, SD_ERR_INPUT, "%s = \"%s\": cannot open", path,
                        file);
  fseek(f, 0, SEEK_END);
  long size = ftell(f);
  rewind(f);
  char head[6] = {0};
  size_t got = fread(head, 1, 5, f);
  rewind(f);
  /* "solid" starts ASCII files, but also some binary headers: try binary
   * first when the size matches its record count exactly. */
  int rc = read_binary(f, size, m);
  if (rc) {
    sd_mesh_free(m);
    rewind(f);
    rc = got == 5 && strncmp(head, "solid", 5) == 0 ? read_ascii(f, m) : -1;
  }
  fclose(f);
  if (rc || !m->ntri) {
    sd_mesh_free(m);
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s = \"%s\": not a readable STL file (ASCII or "
                        "binary)",
                        path, file);
  }
  for (size_t k = 0; k < 9 * m->ntri; k++)
    m->v[k] *= scale;
  for (int d = 0; d < 3; d++) {
    m->lo[d] = INFINITY;
    m->hi[d] = -INFINITY;
  }
  for (size_t k = 0; k < 3 * m->ntri; k++)
    for (int d = 0; d < 3; d++) {
      m->lo[d] = fmin(m->lo[d], m->v[3 * k + d]);
      m->hi[d] = fmax(m->hi[d], m->v[3 * k + d]);
    }
  const double diag =
      sqrt(pow(m->hi[0] - m->lo[0], 2) + pow(m->hi[1] - m->lo[1], 2) +
           pow(m->hi[2] - m->lo[2], 2));
  /* Degenerate triangles: area below (1e-12 diag)^2. */
  for (size_t t = 0; t < m->ntri; t++) {
    const double *p = m->v + 9 * t;
    double e1[3], e2[3], c[3];
    for (int d = 0; d < 3; d++) {
      e1[d] = p[3 + d] - p[d];
      e2[d] = p[6 + d] - p[d];
    }
    sd_cross(e1, e2, c);
    if (sqrt(sd_dot(c, c)) <= 1e-24 * diag * diag) {
      sd_mesh_free(m);
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s = \"%s\": triangle %zu is degenerate (zero "
                          "area)",
                          path, file, t);
    }
  }
  /* Closed and oriented: sorted undirected edges come in pairs of
   * opposite direction.  STL repeats corner coordinates exactly. */
  const size_t ne = 3 * m->ntri;
  edge *E = sd_malloc(ne * sizeof *E);
  for (size_t t = 0; t < m->ntri; t++)
    for (int k = 0; k < 3; k++) {
      const double *a = m->v + 9 * t + 3 * k,
                   *b = m->v + 9 * t + 3 * ((k + 1) % 3);
      edge *e = &E[3 * t + k];
      int c = cmp3(a, b);
      memcpy(e->a, c < 0 ? a : b, sizeof e->a);
      memcpy(e->b, c < 0 ? b : a, sizeof e->b);
      e->dir = c < 0 ? 1 : -1;
    }
  qsort(E, ne, sizeof *E, cmp_edge);
  size_t bad = ne;
  for (size_t k = 0; k < ne && bad == ne;) {
    size_t j = k;
    int sum = 0;
    while (j < ne && cmp_edge(&E[k], &E[j]) == 0)
      sum += E[j++].dir;
    if (j - k != 2 || sum != 0)
      bad = k;
    k = j;
  }
  if (bad < ne) {
    const edge e = E[bad];
    free(E);
    sd_mesh_free(m);
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s = \"%s\": the mesh is not closed and consistently "
                        "oriented (edge (%g, %g, %g)-(%g, %g, %g) is not "
                        "shared by exactly two triangles in opposite "
                        "directions)",
                        path, file, e.a[0], e.a[1], e.a[2], e.b[0], e.b[1],
                        e.b[2]);
  }
  free(E);
  double vol, c[3], C[3][3];
  sd_mesh_moments(m, &vol, c, C);
  if (vol < 0) /* normals point inwards: reverse every triangle */
    for (size_t t = 0; t < m->ntri; t++)
      for (int d = 0; d < 3; d++) {
        double tmp = m->v[9 * t + 3 + d];
        m->v[9 * t + 3 + d] = m->v[9 * t + 6 + d];
        m->v[9 * t + 6 + d] = tmp;
      }
  return SD_OK;
}

/* Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom and
 * Strackee 1983, IEEE Trans. Biomed. Eng. 30:125). */
static double solid_angle(const double a[3], const double b[3],
                          const double c[3]) {
  double bc[3];
  sd_cross(b, c, bc);
  const double la = sqrt(sd_dot(a, a)), lb = sqrt(sd_dot(b, b)),
               lc = sqrt(sd_dot(c, c));
  const double num = sd_dot(a, bc);
  const double den =
      la * lb * lc + sd_dot(a, b) * lc + sd_dot(a, c) * lb + sd_dot(b, c) * la;
  return 2.0 * atan2(num, den);
}

double sd_mesh_winding(const sd_mesh *m, const double p[3]) {
  double s = 0;
  for (size_t t = 0; t < m->ntri; t++) {
    double a[3], b[3], c[3];
    for (int d = 0; d < 3; d++) {
      a[d] = m->v[9 * t + d] - p[d];
      b[d] = m->v[9 * t + 3 + d] - p[d];
      c[d] = m->v[9 * t + 6 + d] - p[d];
    }
    s += solid_angle(a, b, c);
  }
  return s / (4.0 * M_PI);
}

/* Squared distance from p to triangle (a, b, c), and the closest point
 * (in the face, on an edge or at a corner: Voronoi regions; Ericson,
 * Real-Time Collision Detection, sec. 5.1.5) in q. */
static double tri_dist2(const double p[3], const double a[3], const double b[3],
                        const double c[3], double q[3]) {
  double ab[3], ac[3], ap[3];
  for (int d = 0; d < 3; d++) {
    ab[d] = b[d] - a[d];
    ac[d] = c[d] - a[d];
    ap[d] = p[d] - a[d];
  }
  const double d1 = sd_dot(ab, ap), d2 = sd_dot(ac, ap);
  double bp[3], cp[3];
  for (int d = 0; d < 3; d++) {
    bp[d] = p[d] - b[d];
    cp[d] = p[d] - c[d];
  }
  const double d3 = sd_dot(ab, bp), d4 = sd_dot(ac, bp);
  const double d5 = sd_dot(ab, cp), d6 = sd_dot(ac, cp);
  const double va = d3 * d6 - d5 * d4, vb = d5 * d2 - d1 * d6,
               vc = d1 * d4 - d3 * d2;
  double u, v; /* closest point a + u ab + v ac */
  if (d1 <= 0 && d2 <= 0) {
    u = 0, v = 0;
  } else if (d3 >= 0 && d4 <= d3) {
    u = 1, v = 0;
  } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    u = d1 / (d1 - d3), v = 0;
  } else if (d6 >= 0 && d5 <= d6) {
    u = 0, v = 1;
  } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    u = 0, v = d2 / (d2 - d6);
  } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    u = 1 - w, v = w;
  } else {
    const double den = 1.0 / (va + vb + vc);
    u = vb * den, v = vc * den;
  }
  double e[3];
  for (int d = 0; d < 3; d++) {
    q[d] = a[d] + u * ab[d] + v * ac[d];
    e[d] = q[d] - p[d];
  }
  return sd_dot(e, e);
}

double sd_mesh_closest(const sd_mesh *m, const double p[3], double c[3]) {
  double best = INFINITY, q[3];
  c[0] = p[0], c[1] = p[1], c[2] = p[2];
  for (size_t t = 0; t < m->ntri; t++) {
    const double *v = m->v + 9 * t;
    const double d2 = tri_dist2(p, v, v + 3, v + 6, q);
    if (d2 < best) {
      best = d2;
      c[0] = q[0], c[1] = q[1], c[2] = q[2];
    }
  }
  return sqrt(best);
}

double sd_mesh_distance(const sd_mesh *m, const double p[3]) {
  double c[3];
  return sd_mesh_closest(m, p, c);
}

/* Each triangle and the origin span a signed tetrahedron; with A = [a b c]
 * its volume is det A / 6 and its second moments are
 * det A / 120 (A M A^T), M = [[2,1,1],[1,2,1],[1,1,2]] (the canonical
 * tetrahedron's covariance mapped by A; Tonon 2004, J. Math. Stat. 1:8). */
void sd_mesh_moments(const sd_mesh *m, double *vol, double c[3],
                     double C[3][3]) {
  double V = 0, S[3] = {0, 0, 0}, Q[3][3] = {{0}};
  for (size_t t = 0; t < m->ntri; t++) {
    const double *a = m->v + 9 * t, *b = a + 3, *cc = a + 6;
    double bc[3];
    sd_cross(b, cc, bc);
    const double det = sd_dot(a, bc);
    V += det / 6.0;
    for (int d = 0; d < 3; d++)
      S[d] += det / 24.0 * (a[d] + b[d] + cc[d]);
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        const double s = a[i] + b[i] + cc[i], sj = a[j] + b[j] + cc[j];
        const double diag =
            a[i] * a[j] + b[i] * b[j] + cc[i] * cc[j]; /* sum x_i x_j */
        Q[i][j] += det / 120.0 * (diag + s * sj);
      }
  }
  *vol = V;
  for (int d = 0; d < 3; d++)
    c[d] = V != 0 ? S[d] / V : 0;
  memcpy(C, Q, sizeof Q);
}
