/**
 * @file sph_forces_pairs.h
 * @brief sph.forces' pair terms and the passes over one particle's
 * neighbours, written once for a real type and included by sph_forces.c
 * for each precision (SWIFT's pattern: one template, instantiated).
 *
 * The includer defines PAIRS_SINGLE: 0, the tile in double, names ending
 * in _d; 1, in float, names in _f.  A float tile holds the neighbour
 * relative to the particle: dx subtracted in double before it is rounded
 * (so float's relative precision applies to dx itself, not to x), dv in
 * float from the stage's float copy of the fields (sph_forces.c), and the
 * density as rho_i - rho_j of rho - rho0 (float would round rho itself to
 * 6e-5 kg/m^3, the difference of two densities near rho0 far worse).
 * Sums over a tile are in the tile's type, over tiles and particles in
 * double.
 */
#if PAIRS_SINGLE
#define PAIRS_REAL float
#define PAIRS_SFX _f
#define PAIRS_KSFX f
#define PAIRS_LANES 16
#else
#define PAIRS_REAL double
#define PAIRS_SFX _d
#define PAIRS_KSFX
#define PAIRS_LANES 8
#endif
#define PAIRS_CAT_(a, b) a##b
#define PAIRS_CAT(a, b) PAIRS_CAT_(a, b)
#define FN(name) PAIRS_CAT(name, PAIRS_SFX)
#define KERNEL(name) PAIRS_CAT(name, PAIRS_KSFX)
#define SQRT PAIRS_CAT(sqrt, PAIRS_KSFX)

typedef PAIRS_REAL FN(real);

/* The neighbours of one particle, copied side by side so that the pair
 * terms run as one vector loop with contiguous loads (forces_io.in's
 * order: dx, dv, rho or rho_i - rho_j, p/rho^2, m, m/rho), and the
 * neighbours' shares (o*) that a scalar pass then adds to them.  Room for
 * 16 past TILE: the copies store whole vectors. */
typedef struct FN(tile) {
  FN(real) in[T_IN][TILE + 16];
  FN(real) r2[TILE + 16];
  FN(real) ofx[TILE + 16], ofy[TILE + 16], ofz[TILE + 16], oD[TILE + 16];
  FN(real) osx[TILE + 16], osy[TILE + 16], osz[TILE + 16];
  size_t j[TILE + 16];
} FN(tile);

/* Eqs. (2.3)-(2.5) for particle i and the n neighbours in t, each pair
 * once (Newton's third law): i's terms are added to o, each neighbour's to
 * t->o*[u].  With dx = x_i - x_j and the common factor c = (p_i/rho_i^2 +
 * p_j/rho_j^2 + Pi_ij) F, grad_j W_ji = -grad_i W_ij gives a_i = -m_j c dx
 * and a_j = +m_i c dx; D_i = m_j v_ij.dx F and D_j = m_i v_ij.dx F; XSPH
 * and the diffusion flip sign with v_ij and rho_i - rho_j, Fourtakas'
 * hydrostatic part with dz.  Monaghan's (1992) Pi_ij = (-alpha c0 mu +
 * beta mu^2) / rho_ij, mu = h v.r/(r^2 + 0.01 h^2), for approaching pairs
 * (v.r < 0).  Fluid-boundary pairs (DBC) are the same terms with alpha x
 * visc_boundary, no diffusion and no XSPH (DIFF_NONE, XS 0): for a body's
 * particle on i's side, a_i is the mirror force (docs/method.md §6b, eq. (22)).
 */
static inline __attribute__((always_inline)) void
FN(pair_terms)(FN(tile) *restrict t, int n, const pair_k *restrict k,
               const int KT, const int DIFF, const int XS, const double alpha_,
               const pair_i *restrict pi, pair_sums *restrict o) {
  typedef FN(real) real;
  real D = 0, fx = 0, fy = 0, fz = 0, sx = 0, sy = 0, sz = 0, vmax = 0;
  const real h = (real)k->h, alpha_k = (real)k->alpha_k, inv_h = (real)k->inv_h,
             inv_h2 = (real)k->inv_h2, eta2 = (real)k->eta2, c0 = (real)k->c0,
             dcoef = (real)k->dcoef, hyd = (real)k->hyd, beta = (real)k->beta,
             alpha = (real)alpha_;
  const real h1 = (real)k->h1, h2 = (real)k->h2, h3 = (real)k->h3;
  const real rhoi = (real)pi->rho, pi2 = (real)pi->prho2, mi = (real)pi->m,
             voli = (real)pi->vol;
#pragma omp simd reduction(+ : D, fx, fy, fz, sx, sy, sz) reduction(max : vmax)
  for (int u = 0; u < n; u++) {
    const real r2 = t->r2[u], dx = t->in[T_X][u], dy = t->in[T_Y][u],
               dz = t->in[T_Z][u];
    /* Divisions are the dear part: one for 1/r, one for 1/(r^2 + eta^2),
     * volumes m/rho precomputed. */
    const real r = SQRT(r2), rinv = (real)1 / r, q = r * inv_h;
    const real F = KERNEL(sd_kernel_f_q_t)(KT, alpha_k, inv_h2, q, h * rinv);
    const real dvx = t->in[T_VX][u], dvy = t->in[T_VY][u], dvz = t->in[T_VZ][u];
    const real vr = dvx * dx + dvy * dy + dvz * dz;
#if PAIRS_SINGLE
    const real drh = t->in[T_RHO][u], rho_sum = (real)2 * rhoi - drh;
#else
    const real rhoj = t->in[T_RHO][u], rho_sum = rhoi + rhoj, drh = rhoi - rhoj;
#endif
    const real mj = t->in[T_M][u], ieta = (real)1 / (r2 + eta2);
    /* Monaghan's viscosity for approaching pairs only (v.r < 0) */
    const real vn = vr < 0 ? vr : 0, mu = h * vn * ieta;
    const real Pi = (-alpha * c0 * mu + beta * mu * mu) * (real)2 / rho_sum;
    vmax = -vn * ieta > vmax ? -vn * ieta : vmax;
    const real c = (pi2 + t->in[T_PRHO2][u] + Pi) * F; /* eq. (2.4) */
    fx -= mj * c * dx;
    fy -= mj * c * dy;
    fz -= mj * c * dz;
    t->ofx[u] = mi * c * dx;
    t->ofy[u] = mi * c * dy;
    t->ofz[u] = mi * c * dz;
    const real vrF = vr * F; /* eq. (2.3) */
    real Di = mj * vrF, Dj = mi * vrF;
    if (DIFF != DIFF_NONE) {
      const real g = dcoef * F * r2 * ieta;
      real di = drh, dj = -drh;
      if (DIFF == DIFF_FOURTAKAS) { /* + rho^H_ij, rho^H_ji (see forces_loop) */
        const real xp = hyd * dz, xm = -xp;
        di += xp * (h1 + xp * (h2 + xp * h3));
        dj += xm * (h1 + xm * (h2 + xm * h3));
      }
      Di += di * t->in[T_VOL][u] * g;
      Dj += dj * voli * g;
    }
    D += Di;
    t->oD[u] = Dj;
    if (XS) { /* eq. (2.5) */
      const real w =
          KERNEL(sd_kernel_w_t)(KT, alpha_k, q) / ((real)0.5 * rho_sum);
      sx -= mj * w * dvx;
      sy -= mj * w * dvy;
      sz -= mj * w * dvz;
      t->osx[u] = mi * w * dvx;
      t->osy[u] = mi * w * dvy;
      t->osz[u] = mi * w * dvz;
    }
  }
  o->D += D;
  o->fx += fx;
  o->fy += fy;
  o->fz += fz;
  o->sx += sx;
  o->sy += sy;
  o->sz += sz;
  o->visc_max = vmax > o->visc_max ? vmax : o->visc_max;
}

/* Pad the tile's n pairs to whole vectors with neighbours that add
 * nothing (no mass, no volume, at rest relative to the particle, at the
 * kernel's edge: F = 0, W = 0): the vector loop then has no scalar
 * remainder, which cost as much as the vector part for the few dozen
 * pairs of a tile.  Returns the padded count (at most TILE, a multiple of
 * the lanes). */
static inline int FN(pad_tile)(FN(tile) *restrict t, int n,
                               const pair_k *restrict k,
                               const pair_i *restrict p) {
  const int npad = (n + PAIRS_LANES - 1) & ~(PAIRS_LANES - 1);
  for (int u = n; u < npad; u++) {
    for (int f = 0; f < T_RHO; f++)
      t->in[f][u] = 0;
    t->in[T_RHO][u] = PAIRS_SINGLE ? 0 : (FN(real))p->rho;
    t->r2[u] = (FN(real))k->r2max;
    t->in[T_PRHO2][u] = t->in[T_M][u] = t->in[T_VOL][u] = 0;
  }
  return npad;
}

/* Add the shares the pair terms left in t->o* to the tile's n fluid
 * neighbours (distinct particles: no two lanes collide). */
static inline void FN(scatter_tile)(const FN(tile) *restrict t, int n,
                                    int with_xsph,
                                    const forces_io *restrict io) {
  double *restrict sums = io->sums;
  for (int u = 0; u < n; u++) {
    double *restrict sj = sums + 4 * t->j[u];
    sj[0] += t->ofx[u];
    sj[1] += t->ofy[u];
    sj[2] += t->ofz[u];
    sj[3] += t->oD[u];
  }
  if (with_xsph && io->xsx && io->xsy && io->xsz) {
    double *restrict xsx = io->xsx, *restrict xsy = io->xsy,
                     *restrict xsz = io->xsz;
    for (int u = 0; u < n; u++) {
      const size_t j = t->j[u];
      xsx[j] += t->osx[u];
      xsy[j] += t->osy[u];
      xsz[j] += t->osz[u];
    }
  }
}

/* Evaluate the tile's n pairs of fluid particle i (fluid neighbours, or
 * boundary ones) and, with `once`, add each fluid neighbour's share to
 * it. */
static inline __attribute__((always_inline)) void
FN(flush_tile)(FN(tile) *restrict t, int n, int walls, int once,
               const pair_k *restrict k, const int KT,
               const pair_i *restrict pi, pair_sums *restrict o,
               const forces_io *restrict io) {
  const int npad = FN(pad_tile)(t, n, k, pi);
  if (walls) { /* i's side only: each boundary particle takes its own */
    FN(pair_terms)(t, npad, k, KT, DIFF_NONE, 0, k->alpha_b, pi, o);
    return;
  }
  /* each variant its own vector loop: the compiler leaves a loop with
   * branches on these unvectorised (seen with GCC 12) */
#define FLUID_PAIRS(D, X)                                                      \
  case (D)*2 + (X):                                                            \
    FN(pair_terms)(t, npad, k, KT, (D), (X), k->alpha, pi, o);                 \
    break
  switch (k->diffusion * 2 + (k->xs > 0)) {
    FLUID_PAIRS(DIFF_NONE, 0);
    FLUID_PAIRS(DIFF_NONE, 1);
    FLUID_PAIRS(DIFF_MOLTENI, 0);
    FLUID_PAIRS(DIFF_MOLTENI, 1);
    FLUID_PAIRS(DIFF_FOURTAKAS, 0);
    FLUID_PAIRS(DIFF_FOURTAKAS, 1);
  default:
    break;
  }
#undef FLUID_PAIRS
  if (once) /* else each neighbour takes its own side in its own turn */
    FN(scatter_tile)(t, n, 1, io);
}

/* Copy a chunk of hits into the tile at nt: the fields the pair terms
 * read (vol for fluid neighbours only), relative to particle p where the
 * tile holds differences, and the neighbours' indices. */
static inline __attribute__((always_inline)) void
FN(take_chunk)(FN(tile) *restrict tb, int nt, const sd_near_hits *restrict H,
               int fluid, const pair_i *restrict p, const pair_k *restrict k,
               const forces_io *restrict io) {
  const double ref[6] = {p->x[0], p->x[1], p->x[2], p->v[0], p->v[1], p->v[2]};
  /* a boundary neighbour's volume is not read */
  const int nf = fluid ? T_IN : T_VOL;
#if PAIRS_SINGLE
  const float fref[4] = {(float)p->v[0], (float)p->v[1], (float)p->v[2],
                         (float)(p->rho - k->rho0)};
  sd_near_take_fields_f32(io->in, T_VX, ref, T_VX, H, &tb->in[0][nt],
                          TILE + 16);
  sd_near_take_floats(io->fin + T_VX, nf - T_VX, fref, 4, H, &tb->in[T_VX][nt],
                      TILE + 16);
#else
  (void)k;
  sd_near_take_fields(io->in, nf, ref, 6, H, &tb->in[0][nt], TILE + 16);
#endif
  /* off[0..n) are set by the filter (the analyser cannot follow its
   * branch-free compaction) */
  for (int u = 0; u < H->n; u++) {
    // NOLINTNEXTLINE(clang-analyzer-core.UndefinedBinaryOperatorResult)
    tb->j[nt + u] = H->j0 + (size_t)H->off[u];
    tb->r2[nt + u] = (FN(real))H->r2[u];
  }
}

/* The pairs of fluid particle i.  With `once`, with its fluid neighbours
 * after it in the store, each pair evaluated once (the others took their
 * pair with i when their turn came); without, with all its fluid
 * neighbours, its own side only.  With `walls`, also with its boundary
 * neighbours, its own side only (else the boundary particles evaluate
 * those pairs, both sides: boundary_particle). */
static inline __attribute__((always_inline)) void
FN(fluid_particle)(size_t i, int once, int walls_too, const sd_grid *g,
                   const double *const pos[3], double r2max,
                   FN(tile) *restrict tb, const pair_k *restrict pk,
                   const int KT, const forces_io *restrict io,
                   double *restrict visc_max) {
  const pair_i pi = pair_i_of(io, i);
  pair_sums o = {0, 0, 0, 0, 0, 0, 0, *visc_max};
  int nt = 0, walls = 0;
  const size_t nfluid = g->nfluid;
  /* chunks come fluid first: the tile holds one part at a time */
  SD_FOR_NEAR_HITS(g, pos, pi.x, r2max, SD_NEAR_NOT_SELF,
                   walls_too ? SD_NEAR_ALL : SD_NEAR_FLUID, once ? i + 1 : 0, H,
                   {
                     const int w = H->j0 >= nfluid;
                     if (nt + H->n > TILE || w != walls) {
                       FN(flush_tile)(tb, nt, walls, once, pk, KT, &pi, &o, io);
                       nt = 0;
                       walls = w;
                     }
                     FN(take_chunk)(tb, nt, H, !w, &pi, pk, io);
                     nt += H->n;
                   });
  FN(flush_tile)(tb, nt, walls, once, pk, KT, &pi, &o, io);
  *visc_max = o.visc_max;
  double *restrict si = io->sums + 4 * i;
  si[0] += o.fx;
  si[1] += o.fy;
  si[2] += o.fz;
  si[3] += o.D;
  if (io->xsx && io->xsy && io->xsz) {
    io->xsx[i] += o.sx;
    io->xsy[i] += o.sy;
    io->xsz[i] += o.sz;
  }
}

/* Evaluate the tile's n pairs of boundary particle b with its fluid
 * neighbours and, with `both`, add each neighbour's share to it. */
static inline __attribute__((always_inline)) void
FN(flush_boundary)(FN(tile) *restrict t, int n, int both,
                   const pair_k *restrict k, const int KT,
                   const pair_i *restrict pb, pair_sums *restrict o,
                   const forces_io *restrict io) {
  FN(pair_terms)
  (t, FN(pad_tile)(t, n, k, pb), k, KT, DIFF_NONE, 0, k->alpha_b, pb, o);
  if (both)
    FN(scatter_tile)(t, n, 0, io);
}

/* Boundary particle b and its fluid neighbours: both sides of each pair
 * with `both` (the fluid's passes then leave their boundary neighbours
 * out), else b's side only.  Its own continuity sum only where `own` (not
 * walls whose density a stage sets), the mirror force only for a body's
 * particle. */
static inline __attribute__((always_inline)) void
FN(boundary_particle)(size_t b, int both, int own, int body, const sd_grid *g,
                      const double *const pos[3], double r2max,
                      FN(tile) *restrict tb, const pair_k *restrict pk,
                      const int KT, const forces_io *restrict io,
                      double *restrict acc[3], double *restrict visc_max) {
  const pair_i pb = pair_i_of(io, b);
  pair_sums o = {0, 0, 0, 0, 0, 0, 0, *visc_max};
  int nt = 0;
  SD_FOR_NEAR_HITS(g, pos, pb.x, r2max, SD_NEAR_NOT_SELF, SD_NEAR_FLUID, 0, H, {
    if (nt + H->n > TILE) {
      FN(flush_boundary)(tb, nt, both, pk, KT, &pb, &o, io);
      nt = 0;
    }
    FN(take_chunk)(tb, nt, H, 0, &pb, pk, io);
    nt += H->n;
  });
  FN(flush_boundary)(tb, nt, both, pk, KT, &pb, &o, io);
  *visc_max = o.visc_max;
  if (own)
    io->drho[b] += o.D; /* eq. (2.3) */
  if (body) {
    acc[0][b] += o.fx;
    acc[1][b] += o.fy;
    acc[2][b] += o.fz;
  }
}

#undef SQRT
#undef KERNEL
#undef FN
#undef PAIRS_CAT
#undef PAIRS_CAT_
#undef PAIRS_REAL
#undef PAIRS_SFX
#undef PAIRS_KSFX
#undef PAIRS_LANES
