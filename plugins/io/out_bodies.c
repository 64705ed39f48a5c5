/**
 * @file out_bodies.c
 * @brief bodies.csv: one row per body per output time (DESIGN.md
 * contract): t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz, SI units, world
 * frame, centre of mass; `body` is the id in summary.json.
 */
#include <stdio.h>

#include "../../core/sim.h"
#include "csv.h"

typedef struct out_bodies {
  FILE *f;
} out_bodies;

static const char bodies_header[] =
    "t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz";

static int out_bodies_init(sd_sim *sim, void *priv, sd_error *err) {
  out_bodies *o = priv;
  return sd_csv_stage_open(sim, "bodies.csv", bodies_header, &o->f, err);
}

static int out_bodies_run(sd_sim *sim, void *priv) {
  out_bodies *o = priv;
  if (!o->f)
    return SD_OK;
  for (size_t i = 0; i < sim->bodies.n; i++) {
    const sd_body *b = &sim->bodies.b[i];
    fprintf(o->f,
            "%.17g,%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
            "%.17g,%.17g,%.17g,%.17g\n",
            sim->t, i, b->x[0], b->x[1], b->x[2], b->q[0], b->q[1], b->q[2],
            b->q[3], b->v[0], b->v[1], b->v[2], b->w[0], b->w[1], b->w[2]);
  }
  return sd_csv_stage_flush(sim, o->f, "bodies.csv");
}

static void out_bodies_uninit(sd_sim *sim, void *priv) {
  (void)sim;
  out_bodies *o = priv;
  if (o->f)
    fclose(o->f);
}

const sd_stage sd_stage_out_bodies = {
    .version = SD_STAGE_V1,
    .name = "out.bodies",
    .description = "bodies.csv: pose and velocity of every body's centre of "
                   "mass (world frame, SI)",
    .priv_size = sizeof(out_bodies),
    .phases = 1u << SD_PHASE_OUTPUT,
    .init = out_bodies_init,
    .run = out_bodies_run,
    .uninit = out_bodies_uninit,
};
