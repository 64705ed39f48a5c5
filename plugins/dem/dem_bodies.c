/**
 * @file dem_bodies.c
 * @brief The DEM stage `dem.bodies`: reads the case's "materials",
 * "bodies" and "walls", builds each body's clump P(dim, R) and mass
 * properties, and advances the bodies once per fluid step in sub-steps
 * short against the Hertz contact time (docs/method.md §5, eq. (20)).
 *
 * One sub-step of length h (velocity Verlet on V and on the world angular
 * momentum L; F, T are contact plus fluid loads, g gravity):
 *   V += h/2 (F/M + g),  L += h/2 T          (kick with the old forces)
 *   X += h V,  q <- rotate(q, L, h)          (Richardson, rigid.h)
 *   contacts at the new pose, with the half-step velocities
 *   V += h/2 (F/M + g),  L += h/2 T          (kick with the new forces)
 * The fluid's force and torque (sd_body f_fluid, t_fluid, summed by the
 * coupling stages during the fluid step) are held fixed over the
 * sub-steps.  Total linear and angular momentum are conserved to
 * round-off by the contacts: each pair force acts at one point on both.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "../../core/sim.h"
#include "../io/csv.h"
#include "clump.h"
#include "dem.h"
#include "rigid.h"

/* clang-format off */
static const sd_option dem_options[] = {
    {"steps_per_contact", "sub-steps per Hertz contact time t_H (docs/method.md §5: >= 50)", "1", SD_OPT_DOUBLE,
      offsetof(dem_state, steps_per_contact), 50, 5, 1e6, 0, NULL, {0}},
    {"v_ref", "smallest closing speed assumed for t_H (faster bodies shorten the sub-step)", "m/s", SD_OPT_DOUBLE,
      offsetof(dem_state, v_ref), 1.0, 1e-6, 1e4, 0, NULL, {0}},
    {"contact_log", "write contacts.csv: every open contact at every sub-step (small cases only)", "", SD_OPT_BOOL,
      offsetof(dem_state, contact_log), 0, 0, 1, 0, NULL, {0}},
    {"energy_probe", "if set, a probes.csv column of that name: kinetic + gravitational energy of the bodies + elastic energy of their contacts", "J", SD_OPT_STRING,
      offsetof(dem_state, energy_probe), 0, 0, 0, 0, "", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};

/* clang-format on */

/* Most spheres of body b that can touch one plane at once: the largest
 * face layer (surface spheres within r/2 of an extreme of the body frame). */
static size_t face_spheres(const sd_sim *sim, size_t i) {
  const sd_body *b = &sim->bodies.b[i];
  const double *p = sim->bodies.pts + 3 * b->pt0, r = b->pt_radius;
  size_t best = 1;
  for (int d = 0; d < 3; d++)
    for (int s = 0; s < 2; s++) {
      const double ext = b->bbox_body[s][d] + (s ? -r : r);
      size_t n = 0;
      for (size_t k = 0; k < b->npts; k++)
        n += fabs(p[3 * k + d] - ext) < 0.5 * r;
      best = n > best ? n : best;
    }
  return best;
}

/*
 * Shortest Hertz contact time at a closing speed of 1 m/s over every pair a
 * body can form (other bodies, walls), with the body masses as m*.  A flat
 * face lands on N spheres at once: N contacts in parallel oscillate like
 * one with N times the stiffness, whose contact time is N^(-2/5) shorter
 * (t_H goes as (m* over K)^(2/5)).  Without that factor a 16^3 cube landing
 * flat (N = 256) had 5 sub-steps per collective contact and gained energy
 * (tests/cases/dem_slide_over.json).  N: the smaller of the two faces.
 */
static double min_contact_time(const dem_state *D, const sd_sim *sim) {
  const sd_body *B = sim->bodies.b;
  double th = INFINITY, *nface = sd_malloc((D->nb ? D->nb : 1) * sizeof *nface);
  for (size_t i = 0; i < D->nb; i++)
    nface[i] = (double)face_spheres(sim, i);
  for (size_t i = 0; i < D->nb; i++) {
    const int ma = D->b[i].mat;
    for (int w = 0; w < D->nw; w++) {
      hm_pair p = hm_pair_make(&D->mat[ma], &D->mat[D->w[w].mat],
                               B[i].pt_radius, 0, B[i].mass, 0);
      th = fmin(th, hm_contact_time(&p, 1.0) * pow(nface[i], -0.4));
    }
    for (size_t j = i + 1; j < D->nb; j++) {
      hm_pair p =
          hm_pair_make(&D->mat[ma], &D->mat[D->b[j].mat], B[i].pt_radius,
                       B[j].pt_radius, B[i].mass, B[j].mass);
      const double n = fmin(nface[i], nface[j]);
      th = fmin(th, hm_contact_time(&p, 1.0) * pow(n, -0.4));
    }
  }
  free(nface);
  return th;
}

/* Kinetic + gravitational energy of the bodies + elastic energy in their
 * contacts: without fluid it may only fall (damping, friction). */
static double energy(const dem_state *D, const sd_sim *sim) {
  double e = D->e_elastic;
  for (size_t i = 0; i < D->nb; i++) {
    const sd_body *b = &sim->bodies.b[i];
    e += 0.5 * b->mass * sd_dot(b->v, b->v) + 0.5 * sd_dot(b->w, D->b[i].L) -
         b->mass * sd_dot(sim->gravity, b->x);
  }
  return e;
}

static void place_particles(const dem_state *D, sd_sim *sim);

static int dem_init(sd_sim *sim, void *priv, sd_error *err) {
  dem_state *D = priv;
  int rc = dem_read_case(D, sim, err);
  if (rc)
    return rc;
  place_particles(D, sim);
  const size_t np = sim->bodies.npts;
  sim->bodies.pts_world =
      sd_malloc(3 * (np ? np : 1) * sizeof *sim->bodies.pts_world);
  D->th1 = min_contact_time(D, sim);
  /* Broad-phase skin: a fifth of the smallest sphere radius.  At rest the
   * lists are made once; a body at 2 m/s sub-stepped at 1e-5 s crosses it
   * in about 100 sub-steps. */
  double rmin = INFINITY;
  for (size_t i = 0; i < D->nb; i++)
    rmin = fmin(rmin, sim->bodies.b[i].pt_radius);
  D->skin = isfinite(rmin) ? 0.2 * rmin : 0;
  D->energy_col = -1;
  if (*D->energy_probe &&
      (D->energy_col = sd_sim_add_probe(sim, D->energy_probe)) < 0)
    return sd_error_set(err, SD_ERR_INPUT,
                        "energy_probe = \"%s\": the probe name is taken",
                        D->energy_probe);
  /* Place the spheres and evaluate the contacts of the initial pose, so
   * that writers and the energy at t = 0 see them.  A restart replaces the
   * pose afterwards: then the saved state (dem_load) or the first run
   * evaluates them again.  (The log opens after: no row for t = 0.) */
  dem_place(D, sim);
  if (!sim->restarted && (rc = dem_check_start(D, sim, err)))
    return rc;
  dem_contacts(D, sim, 0.0, sim->t);
  D->primed = !sim->restarted;
  if (D->energy_col >= 0)
    sim->probe_value[D->energy_col] = energy(D, sim);
  if (D->contact_log &&
      (rc = sd_csv_stage_open(sim, "contacts.csv", "t,body,other,overlap,fn,ft",
                              &D->log, err)))
    return rc;
  return SD_OK;
}

/* The bodies' boundary particles follow the rigid motion exactly
 * (docs/method.md §6b): x = X + R(q) s, v = V + omega x (x - X); placed, not
 * integrated, so they cannot drift from the body. */
static void place_particles(const dem_state *D, sd_sim *sim) {
  if (D->f_offset < 0)
    return;
  sd_particles *P = &sim->P;
  const size_t nb = sim->bodies.n;
  double(*R)[3][3] = sd_malloc((nb ? nb : 1) * sizeof *R);
  for (size_t b = 0; b < nb; b++)
    q_to_mat(sim->bodies.b[b].q, R[b]);
  const int8_t *restrict kind = sd_i8(P, SD_KINDF);
  const int32_t *restrict body = sd_i32(P, SD_BODY);
  double *x[3], *v[3];
  const double *s[3];
  for (int d = 0; d < 3; d++) {
    x[d] = sd_f64(P, SD_POS, d);
    v[d] = sd_f64(P, SD_VEL, d);
    s[d] = sd_f64(P, D->f_offset, d);
  }
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < P->n; i++) {
    if (kind[i] != SD_KIND_BODY)
      continue;
    const sd_body *b = &sim->bodies.b[body[i]];
    const double sb[3] = {s[0][i], s[1][i], s[2][i]};
    double r[3], wr[3];
    mat_vec(R[body[i]], sb, r);
    sd_cross(b->w, r, wr);
    for (int d = 0; d < 3; d++) {
      x[d][i] = b->x[d] + r[d];
      v[d][i] = b->v[d] + wr[d];
    }
  }
  free(R);
  sim->grid_fresh = 0;
}

/* Half a kick: V += h/2 (F/M + g), L += h/2 T, with fluid loads. */
static void kick(dem_state *D, sd_sim *sim, double hh) {
  for (size_t i = 0; i < D->nb; i++) {
    sd_body *b = &sim->bodies.b[i];
    dem_body *db = &D->b[i];
    for (int d = 0; d < 3; d++) {
      b->v[d] += hh * ((db->F[d] + b->f_fluid[d]) / b->mass + sim->gravity[d]);
      db->L[d] += hh * (db->T[d] + b->t_fluid[d]);
    }
    rigid_omega(b->q, db->Ib, db->L, b->w);
  }
}

static int dem_run(sd_sim *sim, void *priv) {
  dem_state *D = priv;
  const double t0 = sim->t - sim->dt;
  if (!D->primed) { /* forces of the initial (or restarted) pose */
    for (size_t i = 0; i < D->nb; i++)
      rigid_momentum(sim->bodies.b[i].q, D->b[i].Ib, sim->bodies.b[i].w,
                     D->b[i].L);
    dem_place(D, sim);
    dem_contacts(D, sim, 0.0, t0);
    D->primed = 1;
  }
  /* Sub-step from t_H at the fastest closing speed now possible. */
  double vmax = 0;
  for (size_t i = 0; i < D->nb; i++) {
    const sd_body *b = &sim->bodies.b[i];
    vmax = fmax(vmax, sqrt(sd_dot(b->v, b->v)) +
                          sqrt(sd_dot(b->w, b->w)) * D->b[i].rbound);
  }
  const double v = fmax(D->v_ref, 2.0 * vmax);
  const double hmax = D->th1 * pow(v, -0.2) / D->steps_per_contact;
  const long nsub = isfinite(hmax) ? (long)ceil(sim->dt / hmax - 1e-9) : 1;
  const double h = sim->dt / (double)(nsub > 0 ? nsub : 1);
  for (long s = 0; s < nsub; s++) {
    kick(D, sim, 0.5 * h);
    for (size_t i = 0; i < D->nb; i++) {
      sd_body *b = &sim->bodies.b[i];
      for (int d = 0; d < 3; d++)
        b->x[d] += h * b->v[d];
      rigid_rotate(b->q, D->b[i].Ib, D->b[i].L, h);
      rigid_omega(b->q, D->b[i].Ib, D->b[i].L, b->w);
    }
    dem_moved(D, sim, h);
    dem_place_substep(D, sim);
    dem_contacts(D, sim, h, t0 + (s + 1) * h);
    kick(D, sim, 0.5 * h);
  }
  D->n_substeps += (size_t)nsub;
  dem_place(D, sim); /* every sphere, for the writers and the coupling */
  place_particles(D, sim);
  for (size_t i = 0; i < D->nb; i++) {
    const sd_body *b = &sim->bodies.b[i];
    for (int d = 0; d < 3; d++)
      if (!isfinite(b->x[d]) || !isfinite(b->v[d]) || !isfinite(b->w[d]))
        return sd_sim_fail(sim, SD_ERR_UNPHYSICAL,
                           "body %zu \"%s\" has a non-finite state at t = %g s",
                           i, b->name, sim->t);
    for (int d = 0; d < 3; d++)
      if (b->x[d] < sim->domain_min[d] || b->x[d] > sim->domain_max[d])
        return sd_sim_fail(sim, SD_ERR_UNPHYSICAL,
                           "body %zu \"%s\" left the domain at t = %g s: "
                           "centre (%g, %g, %g)",
                           i, b->name, sim->t, b->x[0], b->x[1], b->x[2]);
  }
  if (D->energy_col >= 0)
    sim->probe_value[D->energy_col] = energy(D, sim);
  if (D->log)
    return sd_csv_stage_flush(sim, D->log, "contacts.csv");
  return SD_OK;
}

static void dem_uninit(sd_sim *sim, void *priv) {
  (void)sim;
  dem_state *D = priv;
  if (D->log)
    fclose(D->log);
  dem_history_free(&D->hist);
  dem_history_free(&D->next);
  dem_lists_free(D);
  free(D->b);
  free(D->w);
}

/* State beyond sim->bodies: per body L, F, T (9 numbers), then the springs
 * (key, xi: 4 numbers each; keys < 2^53 are exact in a double). */
static size_t dem_state_size(const sd_sim *sim, const void *priv) {
  (void)sim;
  const dem_state *D = priv;
  return 2 + 9 * D->nb + 4 * D->hist.n;
}

static void dem_save(const sd_sim *sim, const void *priv, double *out) {
  (void)sim;
  const dem_state *D = priv;
  size_t k = 0;
  out[k++] = (double)D->nb;
  out[k++] = (double)D->hist.n;
  for (size_t i = 0; i < D->nb; i++)
    for (int d = 0; d < 3; d++) {
      out[k++] = D->b[i].L[d];
      out[k++] = D->b[i].F[d];
      out[k++] = D->b[i].T[d];
    }
  for (size_t s = 0; s < D->hist.cap; s++)
    if (D->hist.e[s].key) {
      out[k++] = (double)D->hist.e[s].key;
      for (int d = 0; d < 3; d++)
        out[k++] = D->hist.e[s].xi[d];
    }
}

static int dem_load(sd_sim *sim, void *priv, const double *in, size_t n) {
  (void)sim;
  dem_state *D = priv;
  if (n < 2 || (size_t)in[0] != D->nb || n != 2 + 9 * D->nb + 4 * (size_t)in[1])
    return SD_ERR_INPUT;
  size_t k = 2;
  for (size_t i = 0; i < D->nb; i++)
    for (int d = 0; d < 3; d++) {
      D->b[i].L[d] = in[k++];
      D->b[i].F[d] = in[k++];
      D->b[i].T[d] = in[k++];
    }
  const size_t ns = (size_t)in[1];
  dem_history_reset(&D->hist, ns);
  for (size_t s = 0; s < ns; s++, k += 4)
    memcpy(dem_history_insert(&D->hist, (uint64_t)in[k])->xi, in + k + 1,
           3 * sizeof(double));
  dem_place(D, sim);
  D->lists_ok = 0; /* the pose moved: the broad phase starts afresh */
  D->primed = 1;
  return SD_OK;
}

const sd_stage sd_stage_dem_bodies = {
    .version = SD_STAGE_V2,
    .name = "dem.bodies",
    .description = "rigid bodies as clumps of spheres P(dim, R) with "
                   "Hertz-Mindlin contacts (paper sec. 3; docs/method.md §5), "
                   "sub-stepped at t_H/steps_per_contact",
    .options = dem_options,
    .priv_size = sizeof(dem_state),
    .phases = 1u << SD_PHASE_AFTER_STEP,
    .flags = SD_STAGE_BODIES,
    .init = dem_init,
    .run = dem_run,
    .uninit = dem_uninit,
    .state_size = dem_state_size,
    .save = dem_save,
    .load = dem_load,
    .sections = dem_sections,
};
