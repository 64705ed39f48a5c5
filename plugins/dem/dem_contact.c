/**
 * @file dem_contact.c
 * @brief DEM contact search and Hertz-Mindlin forces (docs/method.md §5):
 * candidate lists (body pairs by bounding boxes, then a cell grid of the
 * surface spheres in the overlap of the two boxes; spheres near wall
 * planes and box obstacles) made again only when the bodies have moved,
 * then the contacts among the candidates.  Serial: the bodies of a scene have
 * few surface spheres in contact, and a fixed order keeps the result
 * independent of threads.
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

/* World position of sphere k of body sb, whose rotation matrix is R. */
static inline void place_sphere(const double R[3][3], const sd_body *sb,
                                const double *body, double *world, size_t k) {
  double w[3];
  mat_vec(R, body + 3 * k, w);
  for (int d = 0; d < 3; d++)
    world[3 * k + d] = sb->x[d] + w[d];
}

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
      place_sphere(R, sb, body, world, k);
      for (int d = 0; d < 3; d++) {
        const double lo = world[3 * k + d] - r, hi = world[3 * k + d] + r;
        b->lo[d] = lo < b->lo[d] ? lo : b->lo[d]; /* fmin is a libm call */
        b->hi[d] = hi > b->hi[d] ? hi : b->hi[d];
      }
    }
  }
}

void dem_place_substep(dem_state *D, const sd_sim *sim) {
  if (!D->lists_ok) {
    dem_place(D, sim);
    return;
  }
  /* dem_place's placement of the listed spheres only: the same values */
  const double *body = sim->bodies.pts;
  double *world = sim->bodies.pts_world;
  double R[3][3];
  for (size_t a = 0; a < D->nactive; a++) {
    const uint32_t i = D->active[2 * a], k = D->active[2 * a + 1];
    const sd_body *sb = &sim->bodies.b[i];
    if (a == 0 || i != D->active[2 * a - 2])
      q_to_mat(sb->q, R);
    place_sphere(R, sb, body, world, k);
  }
}

/* ---- Forces ---- */

/* Add force F at point x to body b (force and torque about its centre). */
static void apply(dem_body *db, const sd_body *b, const double x[3],
                  const double F[3], double sign) {
  double r[3], t[3];
  for (int d = 0; d < 3; d++)
    r[d] = x[d] - b->x[d];
  sd_cross(r, F, t);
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
  const double vn = sd_dot(v12, n);
  double vt[3];
  for (int d = 0; d < 3; d++)
    vt[d] = v12[d] - vn * n[d];
  const double sd = sqrt(p->Rstar * delta); /* shared by every term */
  const double Fn = hm_normal_force_sd(p, delta, sd, vn);
  dem_spring *old = dem_history_find(&D->hist, key);
  dem_spring *s = dem_history_insert(&D->next, key);
  if (old)
    memcpy(s->xi, old->xi, sizeof s->xi);
  double Ft[3];
  hm_tangential_force_sd(p, sd, Fn, n, vt, h, s->xi, Ft);
  /* Elastic energy stored in the contact (for the energy balance, when
   * asked): Hertz (8/15) E* sqrt(R*) delta^(5/2), spring k_t |xi|^2 / 2. */
  if (D->energy_col >= 0)
    D->e_elastic += (8.0 / 15.0) * p->Estar * sd * delta * delta +
                    4.0 * p->Gstar * sd * sd_dot(s->xi, s->xi);
  for (int d = 0; d < 3; d++)
    F[d] = Fn * n[d] + Ft[d];
  *fn_out = Fn;
  *ft_out = D->log ? sqrt(sd_dot(Ft, Ft)) : 0; /* for the log only */
}

static void log_contact(dem_state *D, double t, size_t a, long b, double delta,
                        double fn, double ft) {
  if (D->log)
    fprintf(D->log, "%.12g,%zu,%ld,%.9g,%.9g,%.9g\n", t, a, b, delta, fn, ft);
}

/* Sphere k of body i against wall w (pair constants p). */
static void wall_contact(dem_state *D, sd_sim *sim, size_t i, size_t k, int w,
                         const hm_pair *p, double h, double t) {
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
  double F[3], fn, ft;
  contact_force(D, p, key_wall(k, w), delta, n, v1, h, F, &fn, &ft);
  apply(db, b, xc, F, 1.0);
  log_contact(D, t, i, -1 - (long)w, delta, fn, ft);
}

/* ---- Broad phase: candidate lists, made again only when bodies moved ----
 *
 * Searching every sub-step for the spheres in contact (a cell grid over
 * the overlap of two bodies' boxes, 27 cells per sphere) cost 90 % of a
 * resting stack's run for the few dozen contacts it found.  The lists hold
 * every sphere pair, and every sphere-wall pair, within the contact reach
 * plus a skin; each body's spheres' travel since then is bounded by
 * sum h (|V| + |w| rbound) over the sub-steps, and the lists are made again
 * once two bodies together may have closed the skin.  A contact is then
 * found from the lists exactly as the full search finds it; sphere pairs
 * are evaluated in (i, j, ka, kb) order whenever the lists were made, so a
 * run (and a restart, which makes them afresh) is the same bit for bit. */

static int cand_order(const void *pa, const void *pb) {
  const dem_cand *a = pa, *b = pb;
  if (a->i != b->i)
    return a->i < b->i ? -1 : 1;
  if (a->j != b->j)
    return a->j < b->j ? -1 : 1;
  if (a->ka != b->ka)
    return a->ka < b->ka ? -1 : 1;
  return a->kb < b->kb ? -1 : (a->kb > b->kb);
}

/* Sphere pairs of bodies i < j within reach + skin: B's spheres in the
 * overlap of the two (grown) boxes binned in cells of that distance, A's
 * look up the 27 cells around them. */
static void pair_candidates(dem_state *D, const sd_sim *sim, size_t i,
                            size_t j) {
  const dem_body *A = &D->b[i], *B = &D->b[j];
  const sd_body *ba = &sim->bodies.b[i], *bb = &sim->bodies.b[j];
  const double *sw = sim->bodies.pts_world;
  const double cell = ba->pt_radius + bb->pt_radius + D->skin;
  double lo[3], hi[3];
  for (int d = 0; d < 3; d++) {
    lo[d] = (A->lo[d] > B->lo[d] ? A->lo[d] : B->lo[d]) - D->skin;
    hi[d] = (A->hi[d] < B->hi[d] ? A->hi[d] : B->hi[d]) + D->skin;
    if (lo[d] > hi[d])
      return;
    lo[d] -= cell;
    hi[d] += cell;
  }
  sd_bins bins;
  if (!sd_bins_build(&bins, sw + 3 * bb->pt0, bb->npts, lo, hi, cell)) {
    sd_bins_free(&bins);
    return;
  }
  const size_t first = D->ncand;
  for (size_t ka = ba->pt0; ka < ba->pt0 + ba->npts; ka++) {
    const double *ca = sw + 3 * ka;
    int in = 1;
    for (int d = 0; d < 3 && in; d++)
      in = ca[d] >= lo[d] && ca[d] < hi[d];
    if (!in)
      continue;
    SD_FOR_BINS_NEAR(&bins, ca, s, {
      const size_t kb = bb->pt0 + s;
      const double *cb = sw + 3 * kb;
      const double dv[3] = {ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]};
      if (sd_dot(dv, dv) >= cell * cell)
        continue;
      if (D->ncand == D->cap_cand) {
        D->cap_cand = D->cap_cand ? 2 * D->cap_cand : 256;
        D->cand = sd_realloc(D->cand, D->cap_cand * sizeof *D->cand);
      }
      D->cand[D->ncand++] =
          (dem_cand){(uint32_t)i, (uint32_t)j, (uint32_t)ka, (uint32_t)kb};
    });
  }
  sd_bins_free(&bins);
  if (D->ncand > first) /* (the list may be NULL while it is empty) */
    qsort(D->cand + first, D->ncand - first, sizeof *D->cand, cand_order);
}

/* Spheres of body i within r + skin of wall w (none when the whole body is
 * clear of it). */
static void wall_candidates(dem_state *D, const sd_sim *sim, size_t i, int w) {
  const dem_wall *W = &D->w[w];
  const dem_body *b = &D->b[i];
  const sd_body *sb = &sim->bodies.b[i];
  const double r = sb->pt_radius, skin = D->skin;
  double n[3];
  if (W->g.type == SD_WALL_PLANE) {
    if (sd_wall_distance(&W->g, sb->x, n) >= b->rbound + skin)
      return;
  } else {
    int apart = 0;
    for (int d = 0; d < 3; d++)
      apart |= b->lo[d] > W->g.hi[d] + skin || b->hi[d] < W->g.lo[d] - skin;
    if (apart)
      return;
  }
  for (size_t k = sb->pt0; k < sb->pt0 + sb->npts; k++) {
    const double dist =
        sd_wall_distance(&W->g, sim->bodies.pts_world + 3 * k, n);
    if (dist >= r + skin || (W->g.type == SD_WALL_PLANE && dist <= -r - skin))
      continue;
    if (D->nwcand == D->cap_wcand) {
      D->cap_wcand = D->cap_wcand ? 2 * D->cap_wcand : 256;
      D->wcand = sd_realloc(D->wcand, D->cap_wcand * sizeof *D->wcand);
    }
    D->wcand[D->nwcand++] = (dem_wcand){(uint32_t)i, (uint32_t)k, w};
  }
}

static void make_lists(dem_state *D, const sd_sim *sim) {
  D->ncand = D->nwcand = 0;
  for (size_t i = 0; i < D->nb; i++)
    for (int w = 0; w < D->nw; w++)
      wall_candidates(D, sim, i, w);
  for (size_t i = 0; i < D->nb; i++)
    for (size_t j = i + 1; j < D->nb; j++)
      pair_candidates(D, sim, i, j);
  /* the spheres named, once each, by body and sphere */
  const size_t np = sim->bodies.npts;
  unsigned char *mark = sd_calloc(np ? np : 1, 1);
  for (size_t q = 0; q < D->nwcand; q++)
    mark[D->wcand[q].k] = 1;
  for (size_t q = 0; q < D->ncand; q++)
    mark[D->cand[q].ka] = mark[D->cand[q].kb] = 1;
  D->nactive = 0;
  for (size_t i = 0; i < D->nb; i++) {
    const sd_body *sb = &sim->bodies.b[i];
    for (size_t k = sb->pt0; k < sb->pt0 + sb->npts; k++) {
      if (!mark[k])
        continue;
      if (D->nactive == D->cap_active) {
        D->cap_active = D->cap_active ? 2 * D->cap_active : 256;
        D->active =
            sd_realloc(D->active, 2 * D->cap_active * sizeof *D->active);
      }
      D->active[2 * D->nactive] = (uint32_t)i;
      D->active[2 * D->nactive + 1] = (uint32_t)k;
      D->nactive++;
    }
  }
  free(mark);
  for (size_t i = 0; i < D->nb; i++)
    D->moved[i] = 0;
  D->lists_ok = 1;
  D->n_builds++;
}

void dem_moved(dem_state *D, const sd_sim *sim, double h) {
  double m1 = 0, m2 = 0; /* the two largest travels */
  for (size_t i = 0; i < D->nb; i++) {
    const sd_body *b = &sim->bodies.b[i];
    /* 1.5: the rotation over a sub-step follows w as L turns (rigid.h),
     * not w at its start; ample against that second-order difference */
    D->moved[i] +=
        1.5 * h *
        (sqrt(sd_dot(b->v, b->v)) + sqrt(sd_dot(b->w, b->w)) * D->b[i].rbound);
    if (D->moved[i] > m1) {
      m2 = m1;
      m1 = D->moved[i];
    } else if (D->moved[i] > m2)
      m2 = D->moved[i];
  }
  if (m1 + m2 >= D->skin || m1 >= D->skin) /* walls do not move */
    D->lists_ok = 0;
}

void dem_lists_free(dem_state *D) {
  free(D->cand);
  free(D->wcand);
  free(D->moved);
  free(D->active);
  D->active = NULL;
  D->nactive = D->cap_active = 0;
  D->cand = NULL;
  D->wcand = NULL;
  D->moved = NULL;
  D->ncand = D->nwcand = D->cap_cand = D->cap_wcand = 0;
}

/* Candidate pair c (spheres ka of body i, kb of body j) if it touches. */
static void sphere_contact(dem_state *D, sd_sim *sim, const dem_cand *c,
                           const hm_pair *p, double h, double t) {
  dem_body *A = &D->b[c->i], *B = &D->b[c->j];
  const sd_body *ba = &sim->bodies.b[c->i], *bb = &sim->bodies.b[c->j];
  const double *ca = sim->bodies.pts_world + 3 * (size_t)c->ka,
               *cb = sim->bodies.pts_world + 3 * (size_t)c->kb;
  const double ra = ba->pt_radius, rb = bb->pt_radius, reach = ra + rb;
  double dv[3] = {ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]};
  const double d2 = sd_dot(dv, dv);
  if (d2 >= reach * reach || d2 == 0)
    return;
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
  contact_force(D, p, key_spheres(c->ka, c->kb), delta, n, v12, h, F, &fn, &ft);
  apply(A, ba, xc, F, 1.0);
  apply(B, bb, xc, F, -1.0);
  log_contact(D, t, c->i, (long)c->j, delta, fn, ft);
}

void dem_contacts(dem_state *D, sd_sim *sim, double h, double t) {
  for (size_t i = 0; i < D->nb; i++) {
    memset(D->b[i].F, 0, sizeof D->b[i].F);
    memset(D->b[i].T, 0, sizeof D->b[i].T);
  }
  if (!D->moved)
    D->moved = sd_calloc(D->nb ? D->nb : 1, sizeof *D->moved);
  if (!D->lists_ok)
    make_lists(D, sim);
  dem_history_reset(&D->next, D->hist.n);
  D->e_elastic = 0;
  hm_pair p; /* the pair constants, made once per body and wall or body */
  for (size_t q = 0; q < D->nwcand; q++) {
    const dem_wcand *c = &D->wcand[q];
    if (q == 0 || c->i != c[-1].i || c->w != c[-1].w) {
      const sd_body *b = &sim->bodies.b[c->i];
      p = hm_pair_make(&D->mat[D->b[c->i].mat], &D->mat[D->w[c->w].mat],
                       b->pt_radius, 0, b->mass, 0);
    }
    wall_contact(D, sim, c->i, c->k, c->w, &p, h, t);
  }
  for (size_t q = 0; q < D->ncand; q++) {
    const dem_cand *c = &D->cand[q];
    if (q == 0 || c->i != c[-1].i || c->j != c[-1].j) {
      const sd_body *ba = &sim->bodies.b[c->i], *bb = &sim->bodies.b[c->j];
      p = hm_pair_make(&D->mat[D->b[c->i].mat], &D->mat[D->b[c->j].mat],
                       ba->pt_radius, bb->pt_radius, ba->mass, bb->mass);
    }
    sphere_contact(D, sim, c, &p, h, t);
  }
  /* Contacts that did not recur are open: their springs are dropped. */
  dem_history tmp = D->hist;
  D->hist = D->next;
  D->next = tmp;
}
