/**
 * @file sph_forces_pairs.h
 * @brief sph.forces' pair terms and the passes over one particle's
 * neighbours, written once for a real type and included by sph_forces.c
 * for each precision (SWIFT's pattern: one template, instantiated).
 *
 * The includer defines PAIRS_SINGLE: 0, the pair arithmetic in double,
 * names ending in _d; 1, in float, names in _f.  In float a pair's dx is
 * subtracted in double before it is rounded (so float's relative
 * precision applies to dx itself, not to x), dv in float from the stage's
 * float copy of the fields (sph_forces.c), and the density as rho_i -
 * rho_j of rho - rho0 (float would round rho itself to 6e-5 kg/m^3, the
 * difference of two densities near rho0 far worse).  A particle's sums
 * are kept lane by lane in the arithmetic's type over all its ranges, then
 * reduced and added in double; each neighbour's share is added to its
 * double sums.
 */
/* SD_FORCES_PROBE (a build option, tools/bench_split.sh; 0 in every real
 * build) stops the loop part way, to time its layers: 3, no neighbours
 * looked for; 2, the ranges found, none entered; 1, each vector's
 * candidates tested against the radius, none evaluated.  The physics is
 * then wrong: such a build only times. */
#ifndef SD_FORCES_PROBE
#define SD_FORCES_PROBE 0
#endif
#if PAIRS_SINGLE
#define PAIRS_SFX _f
#define PAIRS_LANES SD_WF
#define VR sd_vf
#define VM sd_mf
#define VAND sd_and_mf
#define VANY sd_any_mf
#else
#define PAIRS_SFX _d
#define PAIRS_LANES SD_WD
#define VR sd_vd
#define VM sd_md
#define VAND sd_and_md
#define VANY sd_any_md
#endif
#define PAIRS_CAT_(a, b) a##b
#define PAIRS_CAT(a, b) PAIRS_CAT_(a, b)
#define FN(name) PAIRS_CAT(name, PAIRS_SFX)
/* a vector operation of the precision's family (core/simd.h) */
#define V(op) PAIRS_CAT(sd_##op, PAIRS_SFX)

/* A particle's sums over its ranges, lane by lane (reduced once, at its
 * end). */
typedef struct FN(vsums) {
  VR D, fx, fy, fz, sx, sy, sz, mu_min; /* mu_min: least mu (<= 0) */
} FN(vsums);

/* Eqs. (2.3)-(2.5) for particle i and the candidates [j0, j1) of one row
 * of cells, each pair once (Newton's third law) where SCATTER: i's terms
 * are added to o, each neighbour's to the sums (io->sfx ...).  With dx =
 * x_i - x_j and the common factor c = (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij)
 * F, grad_j W_ji = -grad_i W_ij gives a_i = -m_j c dx and a_j = +m_i c dx;
 * D_i = m_j v_ij.dx F and D_j = m_i v_ij.dx F; XSPH and the diffusion flip
 * sign with v_ij and rho_i - rho_j, Fourtakas' hydrostatic part with dz.
 * Monaghan's (1992) Pi_ij = (-alpha c0 mu + beta mu^2) / rho_ij, mu = h
 * v.r/(r^2 + 0.01 h^2), for approaching pairs (v.r < 0).  Fluid-boundary
 * pairs (DBC) are the same terms with alpha x visc_boundary, no diffusion
 * and no XSPH (DIFF_NONE, XS 0): for a body's particle on i's side, a_i is
 * the mirror force (docs/method.md §6b, eq. (22)).
 *
 * The candidates are a contiguous range of the store, so a vector of them
 * is read with contiguous loads and their shares added with contiguous
 * stores: no gather, no scatter.  A candidate beyond the radius (or on top
 * of i) is evaluated at r = 2.2h with F = W = 0 and v.r taken as 0: it adds
 * exactly nothing.  Its lane costs what a neighbour's does, which the rows
 * trimmed to the sphere's chords keep to about one in two. */
static inline __attribute__((always_inline)) void
FN(pair_range)(size_t j0, size_t j1, const pair_k *restrict k, const int KT,
               const int DIFF, const int XS, const int SCATTER,
               const double alpha_, const pair_i *restrict pi,
               const forces_io *restrict io, FN(vsums) *restrict o) {
  const VR zero = V(set)(0);
  const VR h = V(set)(k->h), a_h2 = V(set)(k->alpha_k * k->inv_h2),
           alpha_k = V(set)(k->alpha_k), inv_h = V(set)(k->inv_h),
           eta2 = V(set)(k->eta2), dcoef = V(set)(k->dcoef),
           hyd = V(set)(k->hyd), beta = V(set)(k->beta),
           ac0 = V(set)(alpha_ * k->c0), r2max = V(set)(k->r2max),
           r2min = V(set)(1e-24 * k->r2max), r2far = V(set)(1.21 * k->r2max);
  const VR h1 = V(set)(k->h1), h2 = V(set)(k->h2), h3 = V(set)(k->h3);
  const VR pi2 = V(set)(pi->prho2), mi = V(set)(pi->m), voli = V(set)(pi->vol);
  const double *restrict X = io->in[T_X], *restrict Y = io->in[T_Y],
                         *restrict Z = io->in[T_Z];
#if PAIRS_SINGLE
  const float *restrict VX = io->fin[T_VX], *restrict VY = io->fin[T_VY],
                        *restrict VZ = io->fin[T_VZ];
  const float *restrict RH = io->fin[T_RHO], *restrict PR = io->fin[T_PRHO2],
                        *restrict M = io->fin[T_M],
                        *restrict VOL = io->fin[T_VOL];
  const VR rhoi = V(set)(pi->rho - k->rho0), /* rho - rho0, as RH */
      rho2 = V(set)(2 * k->rho0);
#else
  const double *restrict VX = io->in[T_VX], *restrict VY = io->in[T_VY],
                         *restrict VZ = io->in[T_VZ];
  const double *restrict RH = io->in[T_RHO], *restrict PR = io->in[T_PRHO2],
                         *restrict M = io->in[T_M],
                         *restrict VOL = io->in[T_VOL];
  const VR rhoi = V(set)(pi->rho);
#endif
  const VR vxi = V(set)(pi->v[0]), vyi = V(set)(pi->v[1]),
           vzi = V(set)(pi->v[2]);
  if (SD_FORCES_PROBE == 2) { /* keep the range's ends live */
    o->D = V(add)(o->D, V(set)((double)(j1 - j0)));
    return;
  }
  for (size_t j = j0; j < j1; j += PAIRS_LANES) {
    const VM tail = V(tail)(j1 - j < PAIRS_LANES ? (int)(j1 - j) : PAIRS_LANES);
    const VR dx = V(rsub)(pi->x[0], X + j, tail),
             dy = V(rsub)(pi->x[1], Y + j, tail),
             dz = V(rsub)(pi->x[2], Z + j, tail);
    const VR e2 = V(fma)(dz, dz, V(fma)(dy, dy, V(mul)(dx, dx)));
    const VM near = VAND(tail, VAND(V(lt)(e2, r2max), V(lt)(r2min, e2)));
    if (!VANY(near)) /* a vector wholly beyond the radius adds nothing */
      continue;
    if (SD_FORCES_PROBE == 1) { /* keep the test live */
      o->D = V(add)(o->D, e2);
      continue;
    }
    /* a lane not near is taken at r = 2.2 h, where both kernels and
     * their gradients are exactly 0 (their factor max(2 - q, 0) or
     * max(1 - q/2, 0)), so it adds exactly nothing */
    const VR r2 = V(sel)(near, e2, r2far);
    /* Three divisions and a square root per lane: h/r, 1/(r^2 + eta^2),
     * 1/rho_ij (volumes m/rho precomputed).  Their estimates and a Newton
     * step (rcp14, rsqrt14) measured slower on an AMD EPYC (Zen 4). */
    const VR r = V(sqrt)(r2), q = V(mul)(r, inv_h);
    const VR F = V(kernel_fv)(KT, a_h2, q, V(div)(h, r));
    const VR dvx = V(sub)(vxi, V(load)(VX + j, tail)),
             dvy = V(sub)(vyi, V(load)(VY + j, tail)),
             dvz = V(sub)(vzi, V(load)(VZ + j, tail));
    const VR vr = V(fma)(dvz, dz, V(fma)(dvy, dy, V(mul)(dvx, dx)));
    const VR rhoj = V(load)(RH + j, tail), drh = V(sub)(rhoi, rhoj);
#if PAIRS_SINGLE
    const VR rho_sum = V(add)(V(add)(rhoi, rhoj), rho2);
#else
    const VR rho_sum = V(add)(rhoi, rhoj);
#endif
    const VR inv_rm = V(div)(V(set)(2), rho_sum); /* 1 / rho_ij */
    const VR mj = V(load)(M + j, tail),
             ieta = V(div)(V(set)(1), V(add)(r2, eta2));
    /* Monaghan's viscosity for approaching neighbours only (v.r < 0) */
    const VR vn = V(sel)(VAND(near, V(lt)(vr, zero)), vr, zero);
    const VR mu = V(mul)(V(mul)(h, vn), ieta);
    const VR Pi =
        V(mul)(V(mul)(mu, V(fma)(beta, mu, V(sub)(zero, ac0))), inv_rm);
    o->mu_min = V(min)(o->mu_min, mu);
    const VR c =
        V(mul)(V(add)(V(add)(pi2, V(load)(PR + j, tail)), Pi), F); /* (2.4) */
    const VR mjc = V(mul)(mj, c);
    o->fx = V(fnma)(mjc, dx, o->fx);
    o->fy = V(fnma)(mjc, dy, o->fy);
    o->fz = V(fnma)(mjc, dz, o->fz);
    const VR vrF = V(mul)(vr, F); /* eq. (2.3) */
    VR Di = V(mul)(mj, vrF), Dj = V(mul)(mi, vrF);
    if (DIFF != DIFF_NONE) {
      const VR g = V(mul)(V(mul)(dcoef, F), V(mul)(r2, ieta));
      VR di = drh, dj = V(sub)(zero, drh);
      if (DIFF == DIFF_FOURTAKAS) { /* + rho^H_ij, rho^H_ji (see forces_loop) */
        const VR xp = V(mul)(hyd, dz), xm = V(sub)(zero, xp);
        di = V(fma)(xp, V(fma)(xp, V(fma)(xp, h3, h2), h1), di);
        dj = V(fma)(xm, V(fma)(xm, V(fma)(xm, h3, h2), h1), dj);
      }
      Di = V(fma)(V(mul)(di, V(load)(VOL + j, tail)), g, Di);
      Dj = V(fma)(V(mul)(dj, voli), g, Dj);
    }
    o->D = V(add)(o->D, Di);
    if (SCATTER) { /* 0 where not near: c = Dj = 0 there */
      const VR mic = V(mul)(mi, c);
      V(accum_mul)(io->sfx + j, mic, dx, tail);
      V(accum_mul)(io->sfy + j, mic, dy, tail);
      V(accum_mul)(io->sfz + j, mic, dz, tail);
      V(accum)(io->sD + j, Dj, tail);
    }
    if (XS) { /* eq. (2.5) */
      const VR w = V(mul)(V(kernel_wv)(KT, alpha_k, q), inv_rm);
      const VR mjw = V(mul)(mj, w);
      o->sx = V(fnma)(mjw, dvx, o->sx);
      o->sy = V(fnma)(mjw, dvy, o->sy);
      o->sz = V(fnma)(mjw, dvz, o->sz);
      if (SCATTER) {
        const VR miw = V(mul)(mi, w);
        V(accum_mul)(io->xsx + j, miw, dvx, tail);
        V(accum_mul)(io->xsy + j, miw, dvy, tail);
        V(accum_mul)(io->xsz + j, miw, dvz, tail);
      }
    }
  }
}

/* Add a particle's lanes to its sums. */
static inline __attribute__((always_inline)) void
FN(reduce)(const FN(vsums) *restrict v, pair_sums *restrict o) {
  o->D += V(hsum)(v->D);
  o->fx += V(hsum)(v->fx);
  o->fy += V(hsum)(v->fy);
  o->fz += V(hsum)(v->fz);
  o->sx += V(hsum)(v->sx);
  o->sy += V(hsum)(v->sy);
  o->sz += V(hsum)(v->sz);
  const double m = V(hmax)(V(sub)(V(set)(0), v->mu_min));
  o->mu_max = m > o->mu_max ? m : o->mu_max;
}

/* The pairs of fluid particle i.  With `once`, with its fluid neighbours
 * after it in the store, each pair evaluated once (the others took their
 * pair with i when their turn came); without, with all its fluid
 * neighbours, its own side only.  With `walls_too`, also with its boundary
 * neighbours, its own side only (else the boundary particles evaluate
 * those pairs, both sides: boundary_particle). */
static inline __attribute__((always_inline)) void
FN(fluid_particle)(size_t i, const int once, int walls_too, const sd_grid *g,
                   const pair_k *restrict k, const int KT,
                   const forces_io *restrict io, double *restrict mu_max) {
  const pair_i pi = pair_i_of(io, i);
  if (SD_FORCES_PROBE == 3)
    return;
  const VR z = V(set)(0);
  FN(vsums) v = {z, z, z, z, z, z, z, z};
  const size_t nfluid = g->nfluid;
  /* each diffusion/XSPH variant its own loop, DIFF and XS constants in
   * it: no branch on them per vector */
#define FLUID_PAIRS(DF, X)                                                     \
  case (DF)*2 + (X):                                                           \
    FN(pair_range)(j0, j1, k, KT, (DF), (X), once, k->alpha, &pi, io, &v);     \
    break
  const int variant = k->diffusion * 2 + (k->xs > 0);
  SD_FOR_NEAR_RANGES(g, pi.x, k->r2max, walls_too ? SD_NEAR_ALL : SD_NEAR_FLUID,
                     once ? i + 1 : 0, j0, j1, {
                       if (j0 >= nfluid) /* i's side only */
                         FN(pair_range)
                       (j0, j1, k, KT, DIFF_NONE, 0, 0, k->alpha_b, &pi, io,
                        &v);
                       else switch (variant) {
                         FLUID_PAIRS(DIFF_NONE, 0);
                         FLUID_PAIRS(DIFF_NONE, 1);
                         FLUID_PAIRS(DIFF_MOLTENI, 0);
                         FLUID_PAIRS(DIFF_MOLTENI, 1);
                         FLUID_PAIRS(DIFF_FOURTAKAS, 0);
                         FLUID_PAIRS(DIFF_FOURTAKAS, 1);
                       default:
                         break;
                       }
                     });
#undef FLUID_PAIRS
  pair_sums o = {0, 0, 0, 0, 0, 0, 0, *mu_max};
  FN(reduce)(&v, &o);
  *mu_max = o.mu_max;
  io->sfx[i] += o.fx;
  io->sfy[i] += o.fy;
  io->sfz[i] += o.fz;
  io->sD[i] += o.D;
  if (io->xsx && io->xsy && io->xsz) {
    io->xsx[i] += o.sx;
    io->xsy[i] += o.sy;
    io->xsz[i] += o.sz;
  }
}

/* Boundary particle b and its fluid neighbours: both sides of each pair
 * with `both` (the fluid's passes then leave their boundary neighbours
 * out), else b's side only.  Its own continuity sum only where `own` (not
 * walls whose density a stage sets), the mirror force only for a body's
 * particle. */
static inline __attribute__((always_inline)) void
FN(boundary_particle)(size_t b, const int both, int own, int body,
                      const sd_grid *g, const pair_k *restrict k, const int KT,
                      const forces_io *restrict io, double *restrict acc[3],
                      double *restrict mu_max) {
  const pair_i pb = pair_i_of(io, b);
  if (SD_FORCES_PROBE == 3)
    return;
  const VR z = V(set)(0);
  FN(vsums) v = {z, z, z, z, z, z, z, z};
  SD_FOR_NEAR_RANGES(g, pb.x, k->r2max, SD_NEAR_FLUID, 0, j0, j1, {
    FN(pair_range)(j0, j1, k, KT, DIFF_NONE, 0, both, k->alpha_b, &pb, io, &v);
  });
  pair_sums o = {0, 0, 0, 0, 0, 0, 0, *mu_max};
  FN(reduce)(&v, &o);
  *mu_max = o.mu_max;
  if (own)
    io->drho[b] += o.D; /* eq. (2.3) */
  if (body) {
    acc[0][b] += o.fx;
    acc[1][b] += o.fy;
    acc[2][b] += o.fz;
  }
}

#undef V
#undef VR
#undef VM
#undef VAND
#undef VANY
#undef FN
#undef PAIRS_CAT
#undef PAIRS_CAT_
#undef PAIRS_SFX
#undef PAIRS_LANES
