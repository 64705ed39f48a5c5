/** @file geometry.c  Lattice fills for fluid boxes, tanks and obstacles. */
#include "geometry.h"

#include <cJSON.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case.h"
#include "mesh.h"
#include "options.h"
#include "sim.h"

#define BIG 1e12

/* clang-format off */
static const sd_option geom_options[] = {
    {"type", "what to build", "", SD_OPT_CHOICE, offsetof(sd_geom, type), 0, 0, 0, 1,
      "fluid_box|tank|box_obstacle|mesh_obstacle", {0}},
    {"name", "label in messages and output", "", SD_OPT_STRING, offsetof(sd_geom, name), 0, 0, 0, 0,
      "", {0}},
    {"min", "lower corner (inner corner for a tank); not for a mesh_obstacle", "m", SD_OPT_VEC3,
      offsetof(sd_geom, min), 0, -BIG, BIG, 0, NULL, {0}},
    {"max", "upper corner (inner corner for a tank); not for a mesh_obstacle", "m", SD_OPT_VEC3,
      offsetof(sd_geom, max), 0, -BIG, BIG, 0, NULL, {0}},
    {"file", "mesh_obstacle: closed STL surface (ASCII or binary), relative to the case file", "",
      SD_OPT_STRING, offsetof(sd_geom, file), 0, 0, 0, 0, "", {0}},
    {"scale", "mesh_obstacle: factor on the file's coordinates", "1", SD_OPT_DOUBLE,
      offsetof(sd_geom, scale), 1, 1e-9, 1e9, 0, NULL, {0}},
    {"offset", "mesh_obstacle: added to the file's coordinates after the scale", "m", SD_OPT_VEC3,
      offsetof(sd_geom, offset), 0, -BIG, BIG, 0, NULL, {0, 0, 0}},
    {"velocity", "initial velocity (fluid_box)", "m/s", SD_OPT_VEC3, offsetof(sd_geom, velocity), 0,
      -BIG, BIG, 0, NULL, {0, 0, 0}},
    {"open_top", "tank without a lid (tank)", "", SD_OPT_BOOL, offsetof(sd_geom, open_top), 1, 0, 1,
      0, NULL, {0}},
    {"layers", "boundary particle layers; 0: ceil(2h/dp), the kernel support", "1", SD_OPT_INT,
      offsetof(sd_geom, layers), 0, 0, 64, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

const sd_option *sd_geom_options(void) { return geom_options; }

void sd_geom_free(sd_geom *g) {
  if (g->mesh) {
    sd_mesh_free(g->mesh);
    free(g->mesh);
    g->mesh = NULL;
  }
}

/* Read, scale and place a mesh obstacle's surface; its box is min, max. */
static int load_mesh(sd_geom *g, const sd_sim *sim, sd_error *err) {
  char q[160], file[1024];
  snprintf(q, sizeof q, "%s.file", g->path);
  if (!*g->file)
    return sd_error_set(err, SD_ERR_INPUT, "%s is required for a mesh_obstacle",
                        q);
  sd_case_relative(sim->case_path, g->file, file, sizeof file);
  g->mesh = sd_calloc(1, sizeof *g->mesh);
  int rc = sd_mesh_read(file, g->scale, q, g->mesh, err);
  if (rc)
    return rc;
  sd_mesh *m = g->mesh;
  for (size_t k = 0; k < 3 * m->ntri; k++)
    for (int d = 0; d < 3; d++)
      m->v[3 * k + d] += g->offset[d];
  for (int d = 0; d < 3; d++) {
    m->lo[d] += g->offset[d];
    m->hi[d] += g->offset[d];
    g->min[d] = m->lo[d];
    g->max[d] = m->hi[d];
  }
  return SD_OK;
}

int sd_geom_parse(const cJSON *obj, const char *path, const sd_sim *sim,
                  sd_geom *g, sd_error *err) {
  const int dim = sim->dim;
  memset(g, 0, sizeof *g);
  int rc = sd_options_apply(geom_options, obj, path, NULL, g, err);
  if (rc)
    return rc;
  snprintf(g->path, sizeof g->path, "%s", path);
  /* Keys that mean nothing for this type are errors too: a velocity on a
   * tank is a mistake the user wants to hear about. */
  static const char *const only[][2] = {
      {"velocity", "fluid_box"},
      {"open_top", "tank"},
      {"layers", "tank|box_obstacle|mesh_obstacle"},
      {"file", "mesh_obstacle"},
      {"scale", "mesh_obstacle"},
      {"offset", "mesh_obstacle"},
      {"min", "fluid_box|tank|box_obstacle"},
      {"max", "fluid_box|tank|box_obstacle"}};
  char tn[32];
  sd_choice_name(geom_options[0].choices, g->type, tn, sizeof tn);
  for (size_t k = 0; k < sizeof only / sizeof only[0]; k++)
    if (cJSON_GetObjectItemCaseSensitive(obj, only[k][0]) &&
        !strstr(only[k][1], tn))
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s.%s: not allowed for type \"%s\" (only %s)", path,
                          only[k][0], tn, only[k][1]);
  if (g->type == SD_GEOM_MESH_OBSTACLE) {
    /* In 2D the mesh is cut by the plane y = 0, which must cross it. */
    int rc2 = load_mesh(g, sim, err);
    /* ... far enough each side that the surface nearest a particle there
     * is the cut's outline, not the mesh's ends in y. */
    const double reach = 2.0 * sim->h + sim->dp * (sd_geom_layers(g, sim) + 1);
    if (rc2 == SD_OK && dim == 2 && !(g->min[1] < -reach && g->max[1] > reach))
      rc2 = sd_error_set(err, SD_ERR_INPUT,
                         "%s: a 2D case cuts the mesh at y = 0: it must reach "
                         "past y = +-%g m (its y = [%g, %g])",
                         path, reach, g->min[1], g->max[1]);
    if (rc2)
      return rc2;
  } else
    for (const char *k = "min\0max\0"; *k; k += strlen(k) + 1)
      if (!cJSON_GetObjectItemCaseSensitive(obj, k))
        return sd_error_set(err, SD_ERR_INPUT, "%s.%s is required (%s)", path,
                            k, k[1] == 'i' ? "lower corner" : "upper corner");
  if (dim == 2) {
    g->min[1] = g->max[1] = 0;
    g->velocity[1] = 0;
  }
  for (int d = 0; d < 3; d++) {
    if (dim == 2 && d == 1)
      continue;
    if (!(g->max[d] > g->min[d]))
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s: empty region: max[%d] = %g is not above "
                          "min[%d] = %g",
                          path, d, g->max[d], d, g->min[d]);
  }
  return SD_OK;
}

/* Lattice counts and spacings of an entry; see the file comment. */
typedef struct lattice {
  long n[3];   /* points along each axis inside [min, max] */
  double s[3]; /* spacing along each axis */
  int layers;  /* wall layers */
} lattice;

int sd_geom_layers(const sd_geom *g, const sd_sim *sim) {
  return g->layers ? g->layers : (int)ceil(2.0 * sim->h / sim->dp - 1e-9);
}

static void make_lattice(const sd_geom *g, const sd_sim *sim, lattice *L) {
  L->layers = sd_geom_layers(g, sim);
  for (int d = 0; d < 3; d++) {
    double ext = g->max[d] - g->min[d];
    if (sim->dim == 2 && d == 1) {
      L->n[d] = 1;
      L->s[d] = 1.0;
      continue;
    }
    if (g->type == SD_GEOM_FLUID_BOX) {
      L->n[d] = (long)floor(ext / sim->dp + 1e-9);
      L->s[d] = sim->dp;
    } else {
      L->n[d] = (long)floor(ext / sim->dp + 0.5);
      if (L->n[d] < 1)
        L->n[d] = 1;
      L->s[d] = ext / (double)L->n[d];
    }
  }
}

/* Does lattice point (i, j, k) belong to the entry? */
static int keep_point(const sd_geom *g, const lattice *L, int dim, long i,
                      long j, long k) {
  const long idx[3] = {i, j, k};
  if (g->type == SD_GEOM_FLUID_BOX)
    return 1;
  int outside = 0, near_face = 0;
  for (int d = 0; d < 3; d++) {
    if (dim == 2 && d == 1)
      continue;
    if (idx[d] < 0 || idx[d] >= L->n[d])
      outside = 1;
    if (idx[d] < L->layers || idx[d] >= L->n[d] - L->layers)
      near_face = 1;
  }
  return g->type == SD_GEOM_TANK ? outside : near_face;
}

/* A mesh obstacle's lattice point p: inside its surface, less than
 * `layers` spacings from it. */
static int mesh_keeps(const sd_geom *g, const lattice *L, const double p[3]) {
  return sd_mesh_winding(g->mesh, p) > 0.5 &&
         sd_mesh_distance(g->mesh, p) < L->layers * fmin(L->s[0], L->s[2]);
}

/* Is fluid point p carved out by one of the n entries' mesh obstacles:
 * inside one, or nearer its surface than dp/2 (where the fluid's first
 * layer sits off a wall; the margin keeps the points exactly there)? */
static int carved(const sd_geom *all, int n, const sd_sim *sim,
                  const double p[3]) {
  const double gap = 0.5 * sim->dp * (1 - 1e-6);
  for (int e = 0; e < n; e++) {
    const sd_geom *m = &all[e];
    if (m->type != SD_GEOM_MESH_OBSTACLE)
      continue;
    int near_box = 1;
    for (int d = 0; d < 3; d++)
      near_box &= (sim->dim == 2 && d == 1) ||
                  (p[d] > m->min[d] - gap && p[d] < m->max[d] + gap);
    if (near_box && (sd_mesh_winding(m->mesh, p) > 0.5 ||
                     sd_mesh_distance(m->mesh, p) < gap))
      return 1;
  }
  return 0;
}

/* Lattice point (i, j, k) of entry g. */
static void lattice_point(const sd_geom *g, const lattice *L, int dim,
                          const long idx[3], double p[3]) {
  for (int d = 0; d < 3; d++)
    p[d] = (dim == 2 && d == 1) ? 0.0
                                : g->min[d] + ((double)idx[d] + 0.5) * L->s[d];
}

/* Does entry g keep lattice point idx (at p), the others' meshes counted? */
static int keeps(const sd_geom *g, const lattice *L, const sd_sim *sim,
                 const long idx[3], const double p[3]) {
  if (g->type == SD_GEOM_MESH_OBSTACLE)
    return mesh_keeps(g, L, p);
  if (!keep_point(g, L, sim->dim, idx[0], idx[1], idx[2]))
    return 0;
  return g->type != SD_GEOM_FLUID_BOX || !carved(sim->geom, sim->ngeom, sim, p);
}

/* Does fluid box g overlap a mesh obstacle's box (so the closed form does
 * not count it)? */
static int meets_mesh(const sd_geom *g, const sd_sim *sim) {
  for (int e = 0; e < sim->ngeom; e++) {
    const sd_geom *m = &sim->geom[e];
    int over = m->type == SD_GEOM_MESH_OBSTACLE;
    for (int d = 0; d < 3 && over; d++)
      over = (sim->dim == 2 && d == 1) || (g->min[d] < m->max[d] + sim->dp &&
                                           g->max[d] > m->min[d] - sim->dp);
    if (over)
      return 1;
  }
  return 0;
}

void sd_geom_prepare(sd_geom *g, int n, const sd_sim *sim) {
  for (int e = 0; e < n; e++)
    if (g[e].type == SD_GEOM_MESH_OBSTACLE ||
        (g[e].type == SD_GEOM_FLUID_BOX && meets_mesh(&g[e], sim))) {
      g[e].count = sd_geom_generate(&g[e], (sd_sim *)sim, 2);
      g[e].counted = 1;
    }
}

size_t sd_geom_generate(const sd_geom *g, sd_sim *sim, int write) {
  lattice L;
  make_lattice(g, sim, &L);
  if (write == 0 && g->counted)
    return g->count;
  const int dim = sim->dim;
  long lo[3] = {0, 0, 0}, hi[3];
  for (int d = 0; d < 3; d++)
    hi[d] = L.n[d];
  if (g->type == SD_GEOM_TANK)
    for (int d = 0; d < 3; d++) {
      if (dim == 2 && d == 1)
        continue;
      lo[d] = -L.layers;
      hi[d] = L.n[d] + ((d == 2 && g->open_top) ? 0 : L.layers);
    }
  if (!write && g->type == SD_GEOM_MESH_OBSTACLE) {
    /* Not prepared yet (sd_geom_check's emptiness test): the lattice's
     * size bounds it, and nothing more is asked of it there. */
    double c = 1;
    for (int d = 0; d < 3; d++)
      c *= (double)(hi[d] - lo[d]);
    return c < 1e18 ? (size_t)c : (size_t)1e18;
  }
  if (!write) {
    /* Closed form: a fine dp must be refusable without visiting 1e15
     * lattice points. */
    double outer = 1, inner = 1;
    for (int d = 0; d < 3; d++) {
      outer *= (double)(hi[d] - lo[d]);
      long core = g->type == SD_GEOM_BOX_OBSTACLE && !(dim == 2 && d == 1)
                      ? L.n[d] - 2L * L.layers
                      : L.n[d];
      inner *= (double)(core > 0 ? core : 0);
    }
    double c = g->type == SD_GEOM_FLUID_BOX ? outer : outer - inner;
    return c < 1e18 ? (size_t)c : (size_t)1e18;
  }
  const int kind = g->type == SD_GEOM_FLUID_BOX ? SD_KIND_FLUID : SD_KIND_WALL;
  const double vol = L.s[0] * L.s[2] * (dim == 3 ? L.s[1] : 1.0);
  size_t count = 0;
  sd_particles *P = &sim->P;
  for (long k = lo[2]; k < hi[2]; k++)
    for (long j = lo[1]; j < hi[1]; j++)
      for (long i = lo[0]; i < hi[0]; i++) {
        const long idx[3] = {i, j, k};
        double p[3];
        lattice_point(g, &L, dim, idx, p);
        if (!keeps(g, &L, sim, idx, p))
          continue;
        count++;
        if (write == 2) /* sd_geom_prepare: count only */
          continue;
        size_t m = P->n;
        sd_particles_resize(P, m + 1);
        for (int d = 0; d < 3; d++) {
          sd_f64(P, SD_POS, d)[m] = p[d];
          sd_f64(P, SD_VEL, d)[m] = kind == SD_KIND_FLUID ? g->velocity[d] : 0;
        }
        sd_f64(P, SD_RHO, 0)[m] = sim->rho0;
        sd_f64(P, SD_MASS, 0)[m] = sim->rho0 * vol;
        sd_i8(P, SD_KINDF)[m] = (int8_t)kind;
        sd_i32(P, SD_BODY)[m] = -1;
        sd_i64(P, SD_ID)[m] = (int64_t)m;
      }
  return count;
}

int64_t sd_geom_first_id(sd_sim *sim, int k) {
  int64_t id = 0;
  for (int e = 0; e < k; e++)
    id += (int64_t)sd_geom_generate(&sim->geom[e], sim, 0);
  return id;
}

void sd_box_surface_point(const double lo[3], const double hi[3], int dim,
                          const double p[3], double c[3]) {
  int inside = 1;
  for (int d = 0; d < 3; d++) {
    c[d] = p[d];
    if (dim == 2 && d == 1)
      continue;
    if (p[d] < lo[d] || p[d] > hi[d]) {
      inside = 0;
      c[d] = p[d] < lo[d] ? lo[d] : hi[d];
    }
  }
  if (!inside)
    return;
  double dmin = INFINITY, tol = 0;
  for (int d = 0; d < 3; d++) {
    if (dim == 2 && d == 1)
      continue;
    dmin = fmin(dmin, fmin(p[d] - lo[d], hi[d] - p[d]));
    tol = fmax(tol, 1e-9 * (hi[d] - lo[d]));
  }
  for (int d = 0; d < 3; d++) {
    if (dim == 2 && d == 1)
      continue;
    const double dl = p[d] - lo[d], dh = hi[d] - p[d];
    if (fmin(dl, dh) <= dmin + tol)
      c[d] = dh <= dl ? hi[d] : lo[d];
  }
}

void sd_geom_ghost(const sd_geom *g, int dim, const double p[3],
                   double off[3]) {
  double c[3] = {p[0], p[1], p[2]};
  if (g->type == SD_GEOM_MESH_OBSTACLE) {
    sd_mesh_closest(g->mesh, p, c);
    if (dim == 2)
      c[1] = p[1];
  } else if (g->type != SD_GEOM_FLUID_BOX)
    sd_box_surface_point(g->min, g->max, dim, p, c);
  for (int d = 0; d < 3; d++)
    off[d] = 2.0 * (c[d] - p[d]);
}

/* Outer box of an entry: where its particles can be. */
static void outer_box(const sd_geom *g, const sd_sim *sim, double lo[3],
                      double hi[3]) {
  lattice L;
  make_lattice(g, sim, &L);
  for (int d = 0; d < 3; d++) {
    double pad = (g->type == SD_GEOM_TANK) ? L.layers * L.s[d] : 0;
    if (sim->dim == 2 && d == 1)
      pad = 0;
    lo[d] = g->min[d] - pad;
    hi[d] = g->max[d] +
            ((d == 2 && g->type == SD_GEOM_TANK && g->open_top) ? 0 : pad);
  }
}

static int boxes_overlap(const double alo[3], const double ahi[3],
                         const double blo[3], const double bhi[3], int dim) {
  for (int d = 0; d < 3; d++) {
    if (dim == 2 && d == 1)
      continue;
    double tol = 1e-12 * (1.0 + fabs(ahi[d]) + fabs(bhi[d]));
    if (ahi[d] <= blo[d] + tol || bhi[d] <= alo[d] + tol)
      return 0;
  }
  return 1;
}

int sd_geom_check(const sd_geom *g, int n, const sd_sim *sim, sd_error *err) {
  for (int a = 0; a < n; a++) {
    if (sd_geom_generate(&g[a], (sd_sim *)sim, 0) == 0)
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s: region is thinner than dp = %g: it holds no "
                          "particle",
                          g[a].path, sim->dp);
    double lo[3], hi[3];
    outer_box(&g[a], sim, lo, hi);
    for (int d = 0; d < 3; d++)
      if (lo[d] < sim->domain_min[d] || hi[d] > sim->domain_max[d])
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s: its particles reach %c = [%g, %g], outside "
                            "domain [%g, %g]",
                            g[a].path, "xyz"[d], lo[d], hi[d],
                            sim -> domain_min[d], sim -> domain_max[d]);
    for (int b = 0; b < a; b++) {
      const sd_geom *A = &g[a], *B = &g[b];
      if (A->type == SD_GEOM_TANK && B->type == SD_GEOM_TANK)
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s: a second tank (the first is %s)", A->path,
                            B->path);
      if (A->type == SD_GEOM_TANK || B->type == SD_GEOM_TANK) {
        /* Everything else must lie inside the tank's inner box. */
        const sd_geom *T = A->type == SD_GEOM_TANK ? A : B;
        const sd_geom *O = A->type == SD_GEOM_TANK ? B : A;
        for (int d = 0; d < 3; d++) {
          if (sim->dim == 2 && d == 1)
            continue;
          double tol = 1e-12 * (1 + fabs(T->max[d]));
          if (O->min[d] < T->min[d] - tol ||
              (O->max[d] > T->max[d] + tol && !(d == 2 && T->open_top)))
            return sd_error_set(err, SD_ERR_INPUT,
                                "%s overlaps the tank wall of %s along %c: "
                                "[%g, %g] is not inside [%g, %g]",
                                O->path, T->path, "xyz"[d], O -> min[d],
                                O -> max[d], T -> min[d], T -> max[d]);
        }
        continue;
      }
      /* A fluid box may fill round a mesh obstacle: it is carved. */
      const int carve =
          (A->type == SD_GEOM_FLUID_BOX && B->type == SD_GEOM_MESH_OBSTACLE) ||
          (B->type == SD_GEOM_FLUID_BOX && A->type == SD_GEOM_MESH_OBSTACLE);
      if (!carve && boxes_overlap(A->min, A->max, B->min, B->max, sim->dim))
        return sd_error_set(err, SD_ERR_INPUT, "%s overlaps %s", A->path,
                            B->path);
    }
  }
  return SD_OK;
}

int sd_geom_unfilled(const sd_geom *g, int n, int dim, const double p[3]) {
  int tanks = 0, in_a_tank = 0;
  for (int e = 0; e < n; e++) {
    int in = 1; /* p strictly inside entry e's box */
    for (int d = 0; d < 3; d++) {
      if (dim == 2 && d == 1)
        continue;
      const int open = d == 2 && g[e].type == SD_GEOM_TANK && g[e].open_top;
      in &= p[d] > g[e].min[d] && (open || p[d] < g[e].max[d]);
    }
    if (in && g[e].type == SD_GEOM_MESH_OBSTACLE)
      in = sd_mesh_winding(g[e].mesh, p) > 0.5;
    if (g[e].type == SD_GEOM_TANK) {
      tanks++;
      in_a_tank |= in;
    } else if (in) /* an obstacle is solid there, a fluid box full */
      return 0;
  }
  /* a tank holds its fluid inside it: with tanks, only inside one */
  return !tanks || in_a_tank;
}
