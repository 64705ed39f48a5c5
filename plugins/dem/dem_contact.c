/**
 * @file dem_contact.c
 * @brief DEM contact search and Hertz-Mindlin forces (NOTES.md sec. 5):
 * body pairs by bounding boxes, then a cell grid of the surface spheres
 * in the overlap of the two boxes; spheres against wall planes and box
 * obstacles.  Serial: the bodies of a scene have few surface spheres in
 * contact, and a fixed order keeps the result independent of threads.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../../core/bins.h"
#include "../../core/sim.h"
#include "dem.h"
#include "rigid.h"

/* ---- Spring history: open addressing, linear probing. ---- */

static size_t hash_slot(uint64_t key, size_t cap) {
  key ^= key >> 33;
  key *= 0xff51afd7ed558ccdULL;
  key ^= key >> 33;
  return (size_t)key & (cap - 1);
}

void dem_history_free(dem_history *h) {
  free(h->e);
  memset(h, 0, sizeof *h);
}

void dem_history_reset(dem_history *h, size_t n) {
  size_t cap = 64;
  while (cap < 2 * n + 2)
    cap *= 2;
  if (cap != h->cap) {
    free(h->e);
    h->e = sd_malloc(cap * sizeof *h->e);
    h->cap = cap;
  }
  memset(h->e, 0, cap * sizeof *h->e);
  h->n = 0;
}

dem_spring *dem_history_find(const dem_history *h, uint64_t key) {
  if (!h->cap)
    return NULL;
  for (size_t s = hash_slot(key, h->cap);; s = (s + 1) & (h->cap - 1)) {
    if (h->e[s].key == key)
      return &h->e[s];
    if (!h->e[s].key)
      return NULL;
  }
}

dem_spring *dem_history_insert(dem_history *h, uint64_t key) {
  if (2 * (h->n + 1) > h->cap) { /* grow, keeping the entries */
    dem_history g = {0, 0, NULL};
    dem_history_reset(&g, 2 * h->n + 2);
    for (size_t s = 0; s < h->cap; s++)
      if (h->e[s].key)
        *dem_history_insert(&g, h->e[s].key) = h->e[s];
    free(h->e);
    *h = g;
  }
  size_t s = hash_slot(key, h->cap);
  while (h->e[s].key)
    s = (s + 1) & (h->cap - 1);
  h->e[s].key = key;
  memset(h->e[s].xi, 0, sizeof h->e[s].xi);
  h->n++;
  return &h->e[s];
}

/* Keys: sphere a (high word) with sphere b > a, or with wall w (top bit). */
static uint64_t key_spheres(size_t a, size_t b) {
  return ((uint64_t)(a + 1) << 32) | (uint64_t)(b + 1);
}
static uint64_t key_wall(size_t a, int w) {
  return ((uint64_t)(a + 1) << 32) | 0x80000000u | (uint64_t)w;
}

/* ---- Placement ---- */

void dem_place(dem_state *D, const sd_sim *sim) {
  for (size_t i = 0; i < D->nb; i++) {
    dem_body *b = &D->b[i];
    const sd_body *sb = &sim->bodies.b[i];
    double R[3][3];
    q_to_mat(sb->q, R);
    for (int d = 0; d < 3; d++) {
      b->lo[d] = INFINITY;
      b->hi[d] = -INFINITY;
    }
    const double *body = sim->bodies.pts, r = sb->pt_radius;
    double *world = sim->bodies.pts_world;
    for (size_t k = sb->pt0; k < sb->pt0 + sb->npts; k++) {
      double w[3];
      mat_vec(R, body + 3 * k, w);
      for (int d = 0; d < 3; d++) {
        world[3 * k + d] = sb->x[d] + w[d];
        b->lo[d] = fmin(b->lo[d], world[3 * k + d] - r);
        b->hi[d] = fmax(b->hi[d], world[3 * k + d] + r);
      }
    }
  }
}

/* ---- Forces ---- */

/* Add force F at point x to body b (force and torque about its centre). */
static void apply(dem_body *db, const sd_body *b, const double x[3],
                  const double F[3], double sign) {
  double r[3], t[3];
  for (int d = 0; d < 3; d++)
    r[d] = x[d] - b->x[d];
  cross(r, F, t);
  for (int d = 0; d < 3; d++) {
    db->F[d] += sign * F[d];
    db->T[d] += sign * t[d];
  }
}

/*
 * One contact: n the unit normal pointing to member 1, delta the overlap,
 * xc the contact point (middle of the overlap), v12 the relative velocity
 * of member 1's material point over member 2's.  Writes the force on
 * member 1; keeps the spring of `key` in the next history.
 */
static void contact_force(dem_state *D, const hm_pair *p, uint64_t key,
                          double delta, const double n[3], const double v12[3],
                          double h, double F[3], double *fn_out,
                          double *ft_out) {
  const double vn = dot(v12, n);
  double vt[3];
  for (int d = 0; d < 3; d++)
    vt[d] = v12[d] - vn * n[d];
  const double Fn = hm_normal_force(p, delta, vn);
  dem_spring *old = dem_history_find(&D->hist, key);
  dem_spring *s = dem_history_insert(&D->next, key);
  if (old)
    memcpy(s->xi, old->xi, sizeof s->xi);
  double Ft[3];
  hm_tangential_force(p, delta, Fn, n, vt, h, s->xi, Ft);
  /* Elastic energy stored in the contact (for the energy balance, when
   * asked): Hertz (8/15) E* sqrt(R*) delta^(5/2), spring k_t |xi|^2 / 2. */
  if (D->energy_col >= 0) {
    const double sd = sqrt(p->Rstar * delta);
    D->e_elastic += (8.0 / 15.0) * p->Estar * sd * delta * delta +
                    4.0 * p->Gstar * sd * dot(s->xi, s->xi);
  }
  for (int d = 0; d < 3; d++)
    F[d] = Fn * n[d] + Ft[d];
  *fn_out = Fn;
  *ft_out = sqrt(dot(Ft, Ft));
}

static void log_contact(dem_state *D, double t, size_t a, long b, double delta,
                        double fn, double ft) {
  if (D->log)
    fprintf(D->log, "%.12g,%zu,%ld,%.9g,%.9g,%.9g\n", t, a, b, delta, fn, ft);
}

/* Sphere k of body i against wall w. */
static void wall_contact(dem_state *D, sd_sim *sim, size_t i, size_t k, int w,
                         double h, double t) {
  const dem_wall *W = &D->w[w];
  dem_body *db = &D->b[i];
  const sd_body *b = &sim->bodies.b[i];
  const double *c = sim->bodies.pts_world + 3 * k, r = b->pt_radius;
  double n[3];
  const double dist = sd_wall_distance(&W->g, c, n);
  /* Apart, or (a plane's) through the wall: the guard reports that. */
  if (dist >= r || (W->g.type == SD_WALL_PLANE && dist <= -r))
    return;
  const double delta = r - dist;
  double xc[3], v1[3];
  for (int d = 0; d < 3; d++)
    xc[d] = c[d] - (r - 0.5 * delta) * n[d];
  sd_body_point_velocity(b, xc, v1);
  const hm_pair p =
      hm_pair_make(&D->mat[db->mat], &D->mat[W->mat], r, 0, b->mass, 0);
  double F[3], fn, ft;
  contact_force(D, &p, key_wall(k, w), delta, n, v1, h, F, &fn, &ft);
  apply(db, b, xc, F, 1.0);
  log_contact(D, t, i, -1 - (long)w, delta, fn, ft);
}

/* Spheres of bodies i < j in the overlap of their boxes: B's are binned in
 * cells of 2r_max, A's look up the 27 cells around them. */
static void pair_contacts(dem_state *D, sd_sim *sim, size_t i, size_t j,
                          double h, double t) {
  dem_body *A = &D->b[i], *B = &D->b[j];
  const sd_body *ba = &sim->bodies.b[i], *bb = &sim->bodies.b[j];
  const double *sw = sim->bodies.pts_world;
  const double ra = ba->pt_radius, rb = bb->pt_radius;
  double lo[3], hi[3];
  for (int d = 0; d < 3; d++) {
    lo[d] = fmax(A->lo[d], B->lo[d]);
    hi[d] = fmin(A->hi[d], B->hi[d]);
    if (lo[d] > hi[d])
      return;
  }
  const double cell = ra + rb;
  for (int d = 0; d < 3; d++) {
    lo[d] -= cell;
    hi[d] += cell;
  }
  sd_bins bins;
  if (!sd_bins_build(&bins, sw + 3 * bb->pt0, bb->npts, lo, hi, cell)) {
    sd_bins_free(&bins);
    return;
  }
  const hm_pair p = hm_pair_make(&D->mat[A->mat], &D->mat[B->mat], ra, rb,
                                 ba->mass, bb->mass);
  const double reach = ra + rb;
  for (size_t ka = ba->pt0; ka < ba->pt0 + ba->npts; ka++) {
    const double *ca = sw + 3 * ka;
    int in = 1, ci[3];
    for (int d = 0; d < 3 && in; d++)
      in = ca[d] >= lo[d] && ca[d] < hi[d];
    if (!in)
      continue;
    sd_bins_coords(&bins, ca, ci);
    for (int z = ci[2] - 1; z <= ci[2] + 1; z++)
      for (int y = ci[1] - 1; y <= ci[1] + 1; y++)
        for (int x = ci[0] - 1; x <= ci[0] + 1; x++) {
          const long c = sd_bins_index(&bins, x, y, z);
          if (c < 0)
            continue;
          for (size_t s = bins.start[c]; s < bins.start[c + 1]; s++) {
            const size_t kb = bb->pt0 + bins.order[s];
            const double *cb = sw + 3 * kb;
            double dv[3] = {ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]};
            const double d2 = dot(dv, dv);
            if (d2 >= reach * reach || d2 == 0)
              continue;
            const double dist = sqrt(d2), delta = reach - dist;
            double n[3], xc[3], va[3], vb[3], v12[3];
            for (int d = 0; d < 3; d++) {
              n[d] = dv[d] / dist; /* from b to a */
              xc[d] = cb[d] + (rb - 0.5 * delta) * n[d];
            }
            sd_body_point_velocity(ba, xc, va);
            sd_body_point_velocity(bb, xc, vb);
            for (int d = 0; d < 3; d++)
              v12[d] = va[d] - vb[d];
            double F[3], fn, ft;
            contact_force(D, &p, key_spheres(ka, kb), delta, n, v12, h, F, &fn,
                          &ft);
            apply(A, ba, xc, F, 1.0);
            apply(B, bb, xc, F, -1.0);
            log_contact(D, t, i, (long)j, delta, fn, ft);
          }
        }
  }
  sd_bins_free(&bins);
}

void dem_contacts(dem_state *D, sd_sim *sim, double h, double t) {
  for (size_t i = 0; i < D->nb; i++) {
    memset(D->b[i].F, 0, sizeof D->b[i].F);
    memset(D->b[i].T, 0, sizeof D->b[i].T);
  }
  dem_history_reset(&D->next, D->hist.n);
  D->e_elastic = 0;
  for (size_t i = 0; i < D->nb; i++) {
    const dem_body *b = &D->b[i];
    const sd_body *sb = &sim->bodies.b[i];
    for (int w = 0; w < D->nw; w++) {
      const dem_wall *W = &D->w[w];
      /* Whole body clear of the wall: skip its spheres. */
      if (W->g.type == SD_WALL_PLANE) {
        double n[3];
        if (sd_wall_distance(&W->g, sb->x, n) >= b->rbound)
          continue;
      } else {
        int apart = 0;
        for (int d = 0; d < 3; d++)
          apart |= b->lo[d] > W->g.hi[d] || b->hi[d] < W->g.lo[d];
        if (apart)
          continue;
      }
      for (size_t k = sb->pt0; k < sb->pt0 + sb->npts; k++)
        wall_contact(D, sim, i, k, w, h, t);
    }
  }
  for (size_t i = 0; i < D->nb; i++)
    for (size_t j = i + 1; j < D->nb; j++)
      pair_contacts(D, sim, i, j, h, t);
  /* Contacts that did not recur are open: their springs are dropped. */
  dem_history tmp = D->hist;
  D->hist = D->next;
  D->next = tmp;
}
