/**
 * @file dem_case.c
 * @brief The case's "materials", "walls" and "bodies" for dem.bodies: option
 * tables (which also document them in `sphdem plugins`), the walls from
 * planes, boxes and tanks, each body's shape, clump, mass properties and
 * pose, the fluid particles a body displaces and the boundary particles it
 * carries for the fluid.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "../../core/case.h"
#include "../../core/sim.h"
#include "clump.h"
#include "dem.h"
#include "rigid.h"

/* clang-format off */
typedef struct material_opts {
  double E, nu, e, mu, density;
  int rigid;
} material_opts;

static const sd_option material_table[] = {
    {"E", "Young's modulus (required unless rigid)", "Pa", SD_OPT_DOUBLE, offsetof(material_opts, E), 0, 0, 1e13, 0, NULL, {0}},
    {"nu", "Poisson's ratio", "1", SD_OPT_DOUBLE, offsetof(material_opts, nu), 0.3, -0.99, 0.5, 0, NULL, {0}},
    {"rigid", "does not deform (E infinite): the pair's stiffness is the partner's", "", SD_OPT_BOOL, offsetof(material_opts, rigid), 0, 0, 1, 0, NULL, {0}},
    {"restitution", "coefficient of restitution (1: elastic; -1: none, the partner's value is used)", "1", SD_OPT_DOUBLE, offsetof(material_opts, e), -1, -1, 1, 0, NULL, {0}},
    {"friction", "Coulomb friction coefficient (-1: none, the partner's value is used)", "1", SD_OPT_DOUBLE, offsetof(material_opts, mu), -1, -1, 10, 0, NULL, {0}},
    {"density", "density of bodies made of it (0: the body gives its own)", "kg/m^3", SD_OPT_DOUBLE, offsetof(material_opts, density), 0, 0, 1e5, 0, NULL, {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};

typedef struct body_opts {
  char name[SD_OPT_STR_MAX];
  int shape;
  double size[3], radius, length;
  char file[SD_OPT_STR_MAX];
  double scale;
  char material[SD_OPT_STR_MAX];
  double density, mass;
  double position[3], axis[3], angle_deg, velocity[3], omega[3];
  int dim;
  double sparsity;
  int mass_from; /* MASS_FROM_* (option mass_from) */
} body_opts;

enum { MASS_FROM_SHAPE, MASS_FROM_CLUMP };

static const sd_option body_table[] = {
    {"name", "the body's name (summary.json)", "", SD_OPT_STRING, offsetof(body_opts, name), 0, 0, 0, 1, "", {0}},
    {"shape", "box, sphere, cylinder (axis z) or mesh (closed STL)", "", SD_OPT_CHOICE, offsetof(body_opts, shape), 0, 0, 0, 1, "box|sphere|cylinder|mesh", {0}},
    {"size", "box: edge lengths", "m", SD_OPT_VEC3, offsetof(body_opts, size), 0, 0, 1e4, 0, NULL, {0, 0, 0}},
    {"radius", "sphere, cylinder: radius", "m", SD_OPT_DOUBLE, offsetof(body_opts, radius), 0, 0, 1e4, 0, NULL, {0}},
    {"length", "cylinder: length along its axis", "m", SD_OPT_DOUBLE, offsetof(body_opts, length), 0, 0, 1e4, 0, NULL, {0}},
    {"file", "mesh: STL file (ASCII or binary), relative to the case file", "", SD_OPT_STRING, offsetof(body_opts, file), 0, 0, 0, 0, "", {0}},
    {"scale", "mesh: factor on the file's coordinates", "1", SD_OPT_DOUBLE, offsetof(body_opts, scale), 1, 1e-9, 1e9, 0, NULL, {0}},
    {"material", "name in \"materials\"", "", SD_OPT_STRING, offsetof(body_opts, material), 0, 0, 0, 1, "", {0}},
    {"density", "density (0: the material's)", "kg/m^3", SD_OPT_DOUBLE, offsetof(body_opts, density), 0, 0, 1e5, 0, NULL, {0}},
    {"mass", "mass (0: density x volume); inertia scales with it", "kg", SD_OPT_DOUBLE, offsetof(body_opts, mass), 0, 0, 1e9, 0, NULL, {0}},
    {"position", "where the shape's origin goes (box, sphere, cylinder: its centre)", "m", SD_OPT_VEC3, offsetof(body_opts, position), 0, -1e6, 1e6, 1, NULL, {0}},
    {"axis", "initial rotation of the shape: axis", "1", SD_OPT_VEC3, offsetof(body_opts, axis), 0, -1, 1, 0, NULL, {0, 0, 1}},
    {"angle_deg", "initial rotation of the shape: angle about axis", "deg", SD_OPT_DOUBLE, offsetof(body_opts, angle_deg), 0, -360, 360, 0, NULL, {0}},
    {"velocity", "initial velocity of the centre of mass", "m/s", SD_OPT_VEC3, offsetof(body_opts, velocity), 0, -1e4, 1e4, 0, NULL, {0, 0, 0}},
    {"omega", "initial angular velocity (world)", "rad/s", SD_OPT_VEC3, offsetof(body_opts, omega), 0, -1e5, 1e5, 0, NULL, {0, 0, 0}},
    {"dim", "clump resolution: voxels along the largest extent (0: extent / dp)", "1", SD_OPT_INT, offsetof(body_opts, dim), 0, 0, 512, 0, NULL, {0}},
    {"sparsity", "clump sparsity R: centre spacing / sphere radius (2: touching)", "1", SD_OPT_DOUBLE, offsetof(body_opts, sparsity), 1, 0.05, 4, 0, NULL, {0}},
    {"mass_from", "mass and inertia of the exact shape, or of the union of the spheres (clump: a box's comes out light, the more so the coarser the clump)", "", SD_OPT_CHOICE, offsetof(body_opts, mass_from), 0, 0, 0, 0, "shape|clump", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};

typedef struct wall_opts {
  int type;
  char from[SD_OPT_STR_MAX];
  double point[3], normal[3], min[3], max[3];
  int open_top;
  char material[SD_OPT_STR_MAX], floor_material[SD_OPT_STR_MAX];
} wall_opts;

static const sd_option wall_table[] = {
    {"type", "plane (half-space), box (solid obstacle) or tank (inner faces of a box)", "", SD_OPT_CHOICE, offsetof(wall_opts, type), 0, 0, 0, 1, "plane|box|tank", {0}},
    {"from", "box, tank: take min, max (and open_top) from the \"particles\" entry of this name", "", SD_OPT_STRING, offsetof(wall_opts, from), 0, 0, 0, 0, "", {0}},
    {"point", "plane: a point on it", "m", SD_OPT_VEC3, offsetof(wall_opts, point), 0, -1e6, 1e6, 0, NULL, {0, 0, 0}},
    {"normal", "plane: normal pointing to the free side", "1", SD_OPT_VEC3, offsetof(wall_opts, normal), 0, -1, 1, 0, NULL, {0, 0, 1}},
    {"min", "box, tank: lower corner", "m", SD_OPT_VEC3, offsetof(wall_opts, min), 0, -1e6, 1e6, 0, NULL, {0, 0, 0}},
    {"max", "box, tank: upper corner", "m", SD_OPT_VEC3, offsetof(wall_opts, max), 0, -1e6, 1e6, 0, NULL, {0, 0, 0}},
    {"open_top", "tank: no lid", "", SD_OPT_BOOL, offsetof(wall_opts, open_top), 1, 0, 1, 0, NULL, {0}},
    {"material", "name in \"materials\"", "", SD_OPT_STRING, offsetof(wall_opts, material), 0, 0, 0, 1, "", {0}},
    {"floor_material", "tank: material of the floor (default: material)", "", SD_OPT_STRING, offsetof(wall_opts, floor_material), 0, 0, 0, 0, "", {0}},
    {NULL, NULL, NULL, 0, 0, 0, 0, 0, 0, NULL, {0}}};
/* clang-format on */

static int find_material(const dem_state *D, const char *name, const char *path,
                         sd_error *err) {
  for (int k = 0; k < D->nmat; k++)
    if (strcmp(D->mat_name[k], name) == 0)
      return k;
  sd_error_set(err, SD_ERR_INPUT,
               "%s = \"%s\": no such material (the case's \"materials\" "
               "has %d)",
               path, name, D->nmat);
  return -1;
}

static int read_materials(dem_state *D, const cJSON *json, sd_error *err) {
  const cJSON *ms = cJSON_GetObjectItemCaseSensitive(json, "materials");
  if (!cJSON_IsObject(ms) || !ms->child)
    return sd_error_set(err, SD_ERR_INPUT,
                        "materials is required with bodies: an object of "
                        "named materials {\"glass\": {\"E\": ..., \"nu\": "
                        "..., \"restitution\": ..., \"friction\": ...}}");
  for (const cJSON *m = ms->child; m; m = m->next) {
    char p[128];
    sd_path_key(p, sizeof p, "materials", m->string);
    if (D->nmat == DEM_MAX_MATERIALS)
      return sd_error_set(err, SD_ERR_INPUT, "%s: more than %d materials", p,
                          DEM_MAX_MATERIALS);
    if (!cJSON_IsObject(m) || strlen(m->string) >= DEM_NAME_MAX)
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s must be an object with E, nu, restitution, "
                          "friction (name under %d characters)",
                          p, DEM_NAME_MAX);
    material_opts mo;
    int rc = sd_options_apply(material_table, m, p, NULL, &mo, err);
    if (rc)
      return rc;
    if (!mo.rigid && !(mo.E > 0))
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s.E is required: Young's modulus in Pa (or "
                          "\"rigid\": true)",
                          p);
    if ((mo.e >= 0 && mo.e < 1e-3) || (mo.mu < 0 && mo.mu != -1) ||
        (mo.e < 0 && mo.e != -1))
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s: restitution = %g, friction = %g: restitution "
                          "must lie in [0.001, 1], friction >= 0 (or -1: "
                          "the partner's)",
                          p, mo.e, mo.mu);
    snprintf(D->mat_name[D->nmat], DEM_NAME_MAX, "%s", m->string);
    D->mat[D->nmat] =
        (hm_material){mo.rigid ? INFINITY : mo.E, mo.nu, mo.e, mo.mu};
    D->mat_density[D->nmat] = mo.density;
    D->nmat++;
  }
  return SD_OK;
}

static const sd_geom *geom_named(const sd_sim *sim, const char *name) {
  for (int k = 0; k < sim->ngeom; k++)
    if (strcmp(sim->geom[k].name, name) == 0)
      return &sim->geom[k];
  return NULL;
}

static void add_wall(dem_state *D, const dem_wall *w) {
  D->w = sd_realloc(D->w, (size_t)(D->nw + 1) * sizeof *D->w);
  D->w[D->nw++] = *w;
}

/* The walls' geometry for other stages (sim->bodies.walls). */
static void publish_walls(const dem_state *D, sd_sim *sim) {
  sd_bodies *B = &sim->bodies;
  B->nwalls = D->nw;
  B->walls = sd_malloc((size_t)(D->nw ? D->nw : 1) * sizeof *B->walls);
  for (int w = 0; w < D->nw; w++)
    B->walls[w] = D->w[w].g;
}

static int read_walls(dem_state *D, const sd_sim *sim, const cJSON *json,
                      sd_error *err) {
  const cJSON *ws = cJSON_GetObjectItemCaseSensitive(json, "walls");
  if (!ws)
    return SD_OK;
  char b[96];
  if (!cJSON_IsArray(ws))
    return sd_error_set(err, SD_ERR_INPUT, "walls = %s must be an array",
                        sd_json_brief(ws, b, sizeof b));
  int k = 0;
  for (const cJSON *it = ws->child; it; it = it->next, k++) {
    char p[96], q[128];
    sd_path_index(p, sizeof p, "walls", k);
    wall_opts o;
    int rc = sd_options_apply(wall_table, it, p, NULL, &o, err);
    if (rc)
      return rc;
    sd_path_key(q, sizeof q, p, "material");
    const int mat = find_material(D, o.material, q, err);
    if (mat < 0)
      return SD_ERR_INPUT;
    int fmat = mat;
    if (*o.floor_material) {
      sd_path_key(q, sizeof q, p, "floor_material");
      if ((fmat = find_material(D, o.floor_material, q, err)) < 0)
        return SD_ERR_INPUT;
    }
    if (*o.from) {
      const sd_geom *g = geom_named(sim, o.from);
      sd_path_key(q, sizeof q, p, "from");
      if (!g)
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s = \"%s\": no \"particles\" entry has this "
                            "name",
                            q, o.from);
      if (g->type == SD_GEOM_MESH_OBSTACLE)
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s = \"%s\": a mesh obstacle is not a DEM wall "
                            "(bodies do not collide with it; only the fluid "
                            "sees it)",
                            q, o.from);
      memcpy(o.min, g->min, sizeof o.min);
      memcpy(o.max, g->max, sizeof o.max);
      o.open_top = g->open_top;
    }
    dem_wall w;
    memset(&w, 0, sizeof w);
    w.mat = mat;
    if (o.type == 0) {
      const double nn = sqrt(sd_dot(o.normal, o.normal));
      if (!(nn > 0))
        return sd_error_set(err, SD_ERR_INPUT, "%s.normal: zero vector", p);
      w.g.type = SD_WALL_PLANE;
      for (int d = 0; d < 3; d++) {
        w.g.p[d] = o.point[d];
        w.g.n[d] = o.normal[d] / nn;
      }
      snprintf(w.label, sizeof w.label, "%s", p);
      add_wall(D, &w);
      continue;
    }
    for (int d = 0; d < 3; d++)
      if (!(o.max[d] > o.min[d]))
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s: empty box: max[%d] = %g is not above min[%d] "
                            "= %g",
                            p, d, o.max[d], d, o.min[d]);
    if (o.type == 1) {
      w.g.type = SD_WALL_BOX;
      memcpy(w.g.lo, o.min, sizeof w.g.lo);
      memcpy(w.g.hi, o.max, sizeof w.g.hi);
      snprintf(w.label, sizeof w.label, "%s", p);
      add_wall(D, &w);
      continue;
    }
    /* Tank: its inner faces are planes facing inwards; the floor may be
     * of another material (the paper's steel floor, glass sides). */
    static const char *const face[6] = {"x-", "x+", "y-", "y+", "floor", "lid"};
    for (int f = 0; f < 6; f++) {
      const int d = f / 2, hi = f % 2;
      if (f == 5 && o.open_top)
        continue;
      dem_wall t;
      memset(&t, 0, sizeof t);
      t.g.type = SD_WALL_PLANE;
      t.mat = f == 4 ? fmat : mat;
      t.g.p[d] = hi ? o.max[d] : o.min[d];
      t.g.n[d] = hi ? -1 : 1;
      snprintf(t.label, sizeof t.label, "%s (%s)", p, face[f]);
      add_wall(D, &t);
    }
  }
  return SD_OK;
}

/* Rotation of the case (axis, angle) as a quaternion. */
static void axis_angle(const double axis[3], double deg, double q[4]) {
  const double n = sqrt(sd_dot(axis, axis));
  const double a = deg * M_PI / 180.0;
  q[0] = cos(0.5 * a);
  for (int d = 0; d < 3; d++)
    q[1 + d] = n > 0 ? sin(0.5 * a) * axis[d] / n : 0;
  if (!(n > 0))
    q[0] = 1;
}

static int read_shape(const body_opts *o, const sd_sim *sim, const char *p,
                      dem_shape *s, sd_error *err) {
  memset(s, 0, sizeof *s);
  s->type = o->shape;
  switch (o->shape) {
  case DEM_SHAPE_BOX:
    for (int d = 0; d < 3; d++)
      if (!(o->size[d] > 0))
        return sd_error_set(err, SD_ERR_INPUT,
                            "%s.size = [%g, %g, %g]: a box needs three "
                            "positive edges",
                            p, o->size[0], o->size[1], o->size[2]);
    memcpy(s->size, o->size, sizeof s->size);
    return SD_OK;
  case DEM_SHAPE_SPHERE:
  case DEM_SHAPE_CYLINDER:
    if (!(o->radius > 0))
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s.radius = %g: a %s needs a positive radius", p,
                          o->radius, o->shape == 1 ? "sphere" : "cylinder");
    if (o->shape == DEM_SHAPE_CYLINDER && !(o->length > 0))
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s.length = %g: a cylinder needs a positive length",
                          p, o->length);
    s->radius = o->radius;
    s->length = o->length;
    return SD_OK;
  default: {
    char q[128], file[1024];
    sd_path_key(q, sizeof q, p, "file");
    if (!*o->file)
      return sd_error_set(err, SD_ERR_INPUT, "%s is required for a mesh", q);
    sd_case_relative(sim->case_path, o->file, file, sizeof file);
    return sd_mesh_read(file, o->scale, q, &s->mesh, err);
  }
  }
}

/* Off dp by more than this, the log names the dp that would match the
 * body's lattice (the validation pages call a lattice within it matched). */
static const double LATTICE_TOLERANCE = 0.02;

/* The body's boundary particles fill its bounding box with a whole number
 * of cells along each axis, so their spacing is dp only where a side is a
 * whole number of dp; elsewhere the fluid meets a wall denser or sparser
 * than its own.  The log gives the cells and their spacing.  Whether that
 * matters was not found separable from where the fluid's lattice planes
 * fall against the faces: on the Qiu sinking cube, moving it 1 mm sideways
 * at a matched dp moved the RMS as much as the runs whose lattice was off
 * dp lay off the matched runs' trend (docs/validation/choices.md). */
static void log_lattice(const dem_shape *shape, double dp, size_t i) {
  int n[3], worst = 0;
  double step[3];
  dem_shape_lattice_step(shape, dp, n, step);
  for (int d = 1; d < 3; d++)
    if (fabs(step[d] / dp - 1) > fabs(step[worst] / dp - 1))
      worst = d;
  char match[96] = "";
  if (fabs(step[worst] / dp - 1) > LATTICE_TOLERANCE)
    snprintf(match, sizeof match,
             "; dp = %.4g m would make them dp apart along %c", step[worst],
             "xyz"[worst]);
  sd_log_detail("bodies[%zu]: boundary particles on %d x %d x %d cells of "
                "%.3f x %.3f x %.3f dp%s",
                i, n[0], n[1], n[2], step[0] / dp, step[1] / dp, step[2] / dp,
                match);
}

/* The fluid's start gap on each face of a box (in its own frame ps): the
 * nearest fluid kept beyond the face, inside the face's footprint. Opposite
 * faces differ when the box is moved by a fraction of dp (one gains what
 * the other loses), which the mean over the shell hides; the z(t) of the
 * Qiu sinking cube follows them (docs/validation/placement.md). */
static void box_face_gap(const dem_shape *shape, const double ps[3],
                         double gap[6]) {
  for (int a = 0; a < 3; a++) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    if (fabs(ps[b]) >= 0.5 * shape->size[b] ||
        fabs(ps[c]) >= 0.5 * shape->size[c])
      continue;
    const double g = fabs(ps[a]) - 0.5 * shape->size[a];
    double *side = &gap[2 * a + (ps[a] > 0)];
    if (g >= 0 && g < *side)
      *side = g;
  }
}

/* The slack (in dp) by which fluid exactly dp/2 outside a body is kept (see
 * the remover below); the face-gap warning's sums allow the same. */
#define FLUID_TIE_DP 1e-6

/* The move along a box's axis that puts its lower face half-way between the
 * fluid's planes: moving the box by +m takes that face m further from the
 * fluid below it, so m = 0.5 - gap (mod 1, in dp), the nearest one. */
static double face_align_move(double gap_dp) {
  double m = fmod(0.5 - gap_dp, 1.0);
  if (m > 0.5)
    m -= 1.0;
  else if (m <= -0.5)
    m += 1.0;
  return m;
}

static void log_face_gaps(const double gap[6], double dp, size_t i) {
  char f[6][8];
  for (int k = 0; k < 6; k++)
    if (isfinite(gap[k]))
      snprintf(f[k], sizeof f[k], "%.2f", gap[k] / dp);
    else
      snprintf(f[k], sizeof f[k], "-");
  sd_log_detail("bodies[%zu]: at its faces the fluid starts %s | %s (x), "
                "%s | %s (y), %s | %s (z) dp out (- | + side; 0.50: the "
                "lattices join, 1.50: a dp empty; -: no fluid)",
                i, f[0], f[1], f[2], f[3], f[4], f[5]);
  /* Gaps adding to 2 dp leave a layer of dp without fluid round the body
   * along that axis: the body acts about a dp larger (for the Qiu cube at
   * 4-5 dp across, its z(t) error moved from 1.7 to 7.0 mm with it,
   * docs/validation/placement.md). Along a side of a whole number of dp one
   * move aligns both faces, to the FLUID_TIE_DP dp by which the remover keeps
   * fluid exactly dp/2 out (so the move is printed to 10 digits); a side off a
   * whole number of dp cannot have both, and is left to the line above. */
  for (int a = 0; a < 3; a++) {
    if (!isfinite(gap[2 * a]) || !isfinite(gap[2 * a + 1]))
      continue;
    const double g = gap[2 * a] / dp, empty = g + gap[2 * a + 1] / dp - 1.0;
    if (fabs(empty - 1.0) < FLUID_TIE_DP) {
      const double m = face_align_move(g);
      sd_warning("bodies[%zu]: a layer of dp without fluid round it along its "
                 "%c axis (faces %.2f | %.2f dp from the fluid); moving it "
                 "%+.2f dp (%+.10g m) along that axis puts both faces half-way "
                 "between the fluid's planes",
                 i, "xyz"[a], g, gap[2 * a + 1] / dp, m, m * dp);
    }
  }
}

/*
 * What a body means for the fluid: the fluid particles inside it (or
 * closer than dp/2 to its surface) are removed, as a generator of the
 * initial state would; and when a coupling stage asks for them, boundary
 * particles on a dp lattice fill the body to the depth of the kernel
 * support (as DBC walls), kept in D->bp until all bodies are built.
 * qc, pos: the shape's rotation and origin in the world; R0, com: its
 * principal frame and centre of mass in the shape frame.
 */
static void fluid_and_particles(dem_state *D, sd_sim *sim,
                                const dem_shape *shape, const double qc[4],
                                const double pos[3], const double R0[3][3],
                                const double com[3], size_t i) {
  sd_particles *P = &sim->P;
  double Rc[3][3];
  q_to_mat(qc, Rc);
  const int8_t *kind = sd_i8(P, SD_KINDF);
  unsigned char *keep = sd_malloc(P->n ? P->n : 1);
  size_t removed = 0, shell = 0;
  double gap = 0, face_gap[6];
  for (int k = 0; k < 6; k++)
    face_gap[k] = INFINITY;
  for (size_t k = 0; k < P->n; k++) {
    keep[k] = 1;
    if (kind[k] != SD_KIND_FLUID)
      continue;
    double d[3], ps[3];
    for (int a = 0; a < 3; a++)
      d[a] = sd_f64(P, SD_POS, a)[k] - pos[a];
    mat_tvec(Rc, d, ps);
    /* A particle exactly dp/2 outside stays (round-off must not decide:
     * one side of a symmetric scene would lose its row, the other not). */
    const double depth = dem_shape_depth(shape, ps);
    if (depth > -(0.5 - FLUID_TIE_DP) * sim->dp) {
      keep[k] = 0;
      removed++;
    } else if (depth > -(1.5 - FLUID_TIE_DP) * sim->dp) {
      gap -= depth; /* the first shell of fluid left outside */
      shell++;
      if (shape->type == DEM_SHAPE_BOX)
        box_face_gap(shape, ps, face_gap);
    }
  }
  /* Where the body's faces are off the fluid's lattice the fluid starts up
   * to 1.5 dp from them and closes the gap only in part: a box then floats
   * high (docs/case-format.md, bodies). */
  if (shell)
    sd_log_detail("bodies[%zu]: the nearest fluid starts %.2f dp from its "
                  "surface (mean of %zu particles; faces half-way between "
                  "lattice planes give 0.50)",
                  i, gap / (double)shell / sim->dp, shell);
  if (shell && shape->type == DEM_SHAPE_BOX)
    log_face_gaps(face_gap, sim->dp, i);
  if (removed) {
    sd_particles_compact(P, keep);
    sd_log_detail("bodies[%zu]: %zu fluid particles inside it removed", i,
                  removed);
  }
  free(keep);
  if (D->f_offset < 0)
    return;
  /* Kernel support 2h deep, as the DBC walls' default layers. */
  double *pts, cellv;
  const size_t n =
      dem_shape_lattice(shape, sim->dp, 2.0 * sim->h, &pts, &cellv);
  log_lattice(shape, sim->dp, i);
  D->bp = sd_realloc(D->bp, 3 * (D->nbp + n) * sizeof *D->bp);
  D->bg = sd_realloc(D->bg, 3 * (D->nbp + n) * sizeof *D->bg);
  D->bm = sd_realloc(D->bm, (D->nbp + n) * sizeof *D->bm);
  D->bp_body = sd_realloc(D->bp_body, (D->nbp + n) * sizeof *D->bp_body);
  for (size_t k = 0; k < n; k++) {
    const double *ps = pts + 3 * k;
    double rel[3], g[3], ng[3];
    dem_shape_mirror(shape, ps, g);
    for (int a = 0; a < 3; a++) {
      rel[a] = ps[a] - com[a];
      ng[a] = g[a] - ps[a];
    }
    mat_tvec(R0, rel, D->bp + 3 * (D->nbp + k));
    mat_tvec(R0, ng, D->bg + 3 * (D->nbp + k));
    D->bm[D->nbp + k] = sim->rho0 * cellv;
    D->bp_body[D->nbp + k] = (int32_t)i;
  }
  D->nbp += n;
  free(pts);
}

/* Append the pending boundary particles of all bodies to the store. */
static void add_body_particles(dem_state *D, sd_sim *sim) {
  sd_particles *P = &sim->P;
  const size_t n0 = P->n;
  int64_t next_id = 0;
  for (size_t k = 0; k < n0; k++)
    next_id =
        sd_i64(P, SD_ID)[k] >= next_id ? sd_i64(P, SD_ID)[k] + 1 : next_id;
  sd_particles_resize(P, n0 + D->nbp);
  for (size_t k = 0; k < D->nbp; k++) {
    const size_t m = n0 + k;
    for (int a = 0; a < 3; a++) {
      sd_f64(P, D->f_offset, a)[m] = D->bp[3 * k + a];
      sd_f64(P, D->f_ghost, a)[m] = D->bg[3 * k + a];
    }
    sd_f64(P, SD_RHO, 0)[m] = sim->rho0;
    sd_f64(P, SD_MASS, 0)[m] = D->bm[k];
    sd_i8(P, SD_KINDF)[m] = SD_KIND_BODY;
    sd_i32(P, SD_BODY)[m] = D->bp_body[k];
    sd_i64(P, SD_ID)[m] = next_id + (int64_t)k;
  }
  sd_log_detail("dem.bodies: %zu boundary particles on the bodies", D->nbp);
  free(D->bp);
  free(D->bg);
  free(D->bm);
  free(D->bp_body);
  D->bp = D->bg = D->bm = NULL;
  D->bp_body = NULL;
}

/* Build one body: clump, mass properties, principal frame, initial pose. */
static int build_body(dem_state *D, sd_sim *sim, const cJSON *it, const char *p,
                      size_t i, sd_error *err) {
  body_opts o;
  int rc = sd_options_apply(body_table, it, p, NULL, &o, err);
  if (rc)
    return rc;
  char q[128];
  sd_path_key(q, sizeof q, p, "material");
  const int mat = find_material(D, o.material, q, err);
  if (mat < 0)
    return SD_ERR_INPUT;
  const double rho = o.density > 0 ? o.density : D->mat_density[mat];
  if (!(rho > 0) && !(o.mass > 0))
    return sd_error_set(err, SD_ERR_INPUT,
                        "%s: no density: give \"density\" or \"mass\", or a "
                        "density in materials.%s",
                        p, o.material);
  if (strlen(o.name) >= SD_BODY_NAME_MAX)
    return sd_error_set(err, SD_ERR_INPUT, "%s.name: longer than %d characters",
                        p, SD_BODY_NAME_MAX - 1);
  for (size_t k = 0; k < i; k++)
    if (strcmp(sim->bodies.b[k].name, o.name) == 0)
      return sd_error_set(err, SD_ERR_INPUT,
                          "%s.name = \"%s\": a body of this name exists", p,
                          o.name);
  dem_shape shape;
  if ((rc = read_shape(&o, sim, p, &shape, err)))
    return rc;
  double lo[3], hi[3], L = 0;
  dem_shape_bbox(&shape, lo, hi);
  for (int d = 0; d < 3; d++)
    L = fmax(L, hi[d] - lo[d]);
  const int dim = o.dim > 0 ? o.dim : (int)fmax(1.0, lround(L / sim->dp));
  dem_clump c;
  if ((rc = dem_clump_build(&shape, dim, o.sparsity, p, &c, err))) {
    sd_mesh_free(&shape.mesh);
    return rc;
  }
  dem_massprops mp;
  const double rho_calc = rho > 0 ? rho : 1.0;
  if (o.mass_from == MASS_FROM_CLUMP)
    dem_clump_union_mass(&c, rho_calc, &mp);
  else
    dem_shape_mass(&shape, rho_calc, &mp);
  if (o.mass > 0) { /* a prescribed mass scales density and inertia */
    const double f = o.mass / mp.mass;
    mp.mass = o.mass;
    for (int a = 0; a < 3; a++)
      for (int b2 = 0; b2 < 3; b2++)
        mp.I[a][b2] *= f;
  }
  double Ip[3], R0[3][3], q0[4], qc[4], qw[4];
  dem_principal(mp.I, Ip, R0);
  mat_to_q(R0, q0);
  axis_angle(o.axis, o.angle_deg, qc);
  q_mul(qc, q0, qw); /* body -> shape frame -> world */

  sd_body *sb = &sim->bodies.b[i];
  dem_body *db = &D->b[i];
  memset(sb, 0, sizeof *sb);
  snprintf(sb->name, sizeof sb->name, "%s", o.name);
  sb->mass = mp.mass;
  sb->volume = mp.volume;
  memcpy(sb->inertia, Ip, sizeof Ip);
  memcpy(db->Ib, Ip, sizeof Ip);
  db->mat = mat;
  /* Centre of mass in the world: the shape frame's com, rotated. */
  double Rc[3][3], cw[3];
  q_to_mat(qc, Rc);
  mat_vec(Rc, mp.com, cw);
  for (int d = 0; d < 3; d++) {
    sb->x[d] = o.position[d] + cw[d];
    sb->v[d] = o.velocity[d];
    sb->w[d] = o.omega[d];
  }
  memcpy(sb->q, qw, sizeof qw);
  rigid_momentum(sb->q, db->Ib, sb->w, db->L);
  /* Spheres in the principal body frame: s = R0^T (c - com).  Only the
   * surface ones are kept: interior spheres never touch first. */
  size_t nsurf = 0;
  for (size_t k = 0; k < c.n; k++)
    nsurf += c.surface[k];
  sd_bodies *B = &sim->bodies;
  B->pts = sd_realloc(B->pts, 3 * (B->npts + nsurf) * sizeof *B->pts);
  B->pts_body =
      sd_realloc(B->pts_body, (B->npts + nsurf) * sizeof *B->pts_body);
  sb->pt0 = B->npts;
  sb->npts = nsurf;
  sb->pt_radius = c.r;
  for (int s = 0; s < 2; s++)
    for (int d = 0; d < 3; d++)
      sb->bbox_body[s][d] = s ? -INFINITY : INFINITY;
  db->rbound = 0;
  for (size_t k = 0, m = B->npts; k < c.n; k++) {
    double rel[3], bf[3];
    for (int d = 0; d < 3; d++)
      rel[d] = c.c[3 * k + d] - mp.com[d];
    mat_tvec(R0, rel, bf);
    for (int d = 0; d < 3; d++) {
      sb->bbox_body[0][d] = fmin(sb->bbox_body[0][d], bf[d] - c.r);
      sb->bbox_body[1][d] = fmax(sb->bbox_body[1][d], bf[d] + c.r);
    }
    db->rbound = fmax(db->rbound, sqrt(sd_dot(bf, bf)) + c.r);
    if (!c.surface[k])
      continue;
    memcpy(B->pts + 3 * m, bf, sizeof bf);
    B->pts_body[m++] = (uint32_t)i;
  }
  B->npts += nsurf;
  sd_log_detail("%s \"%s\": P(dim %d, R %g): %zu spheres (%zu on the surface) "
                "of radius %.6g m; mass %.6g kg, volume %.6g m^3 (%s), "
                "principal inertia %.6g %.6g %.6g kg m^2",
                p, o.name, dim, o.sparsity, c.n, nsurf, c.r, mp.mass, mp.volume,
                o.mass_from == MASS_FROM_CLUMP ? "union of spheres"
                                               : "exact shape",
                Ip[0], Ip[1], Ip[2]);
  dem_clump_free(&c);
  sb->pt_volume = pow(L / dim, 3);
  fluid_and_particles(D, sim, &shape, qc, o.position, R0, mp.com, i);
  sd_mesh_free(&shape.mesh);
  return SD_OK;
}

/* Every pair that can touch needs a restitution and a friction: a
 * material may leave them to its partner, but not both members. */
static int check_pair(const dem_state *D, int a, int b, sd_error *err) {
  const hm_material *x = &D->mat[a], *y = &D->mat[b];
  if (hm_mix_mean(x->e, y->e) < 0 || hm_mix_mean(x->mu, y->mu) < 0)
    return sd_error_set(err, SD_ERR_INPUT,
                        "materials.%s and materials.%s can touch but neither "
                        "gives %s",
                        D->mat_name[a], D->mat_name[b],
                        hm_mix_mean(x->e, y->e) < 0 ? "a restitution"
                                                    : "a friction");
  if (isinf(x->E) && isinf(y->E))
    return sd_error_set(err, SD_ERR_INPUT,
                        "materials.%s and materials.%s can touch and both "
                        "are rigid: the contact would have no stiffness",
                        D->mat_name[a], D->mat_name[b]);
  return SD_OK;
}

static int check_pairs(const dem_state *D, sd_error *err) {
  for (size_t i = 0; i < D->nb; i++) {
    int rc;
    for (int w = 0; w < D->nw; w++)
      if ((rc = check_pair(D, D->b[i].mat, D->w[w].mat, err)))
        return rc;
    for (size_t j = i + 1; j < D->nb; j++)
      if ((rc = check_pair(D, D->b[i].mat, D->b[j].mat, err)))
        return rc;
  }
  return SD_OK;
}

/* A body at rest on a wall overlaps it by the Hertz deflection of its
 * weight, micrometres; a twentieth of the sphere radius (about 0.5 mm for
 * the canelas cubes) is far past that and far short of a placing mistake. */
static const double START_OVERLAP = 0.05;

/* The largest overlap of body i's spheres with wall w (m, > 0: into it),
 * and into n the wall's normal at the deepest sphere. */
static double wall_overlap(const sd_sim *sim, size_t i, const sd_wall *W,
                           double n[3]) {
  const sd_body *sb = &sim->bodies.b[i];
  double worst = -INFINITY;
  n[0] = n[1] = n[2] = 0;
  for (size_t k = sb->pt0; k < sb->pt0 + sb->npts; k++) {
    double nk[3];
    const double o =
        sb->pt_radius - sd_wall_distance(W, sim->bodies.pts_world + 3 * k, nk);
    if (o > worst) {
      worst = o;
      for (int d = 0; d < 3; d++)
        n[d] = nk[d];
    }
  }
  return worst;
}

/* The largest overlap of bodies i and j's spheres (m, > 0: overlapping). */
static double body_overlap(const dem_state *D, const sd_sim *sim, size_t i,
                           size_t j) {
  const sd_body *a = &sim->bodies.b[i], *b = &sim->bodies.b[j];
  for (int d = 0; d < 3; d++)
    if (D->b[i].hi[d] < D->b[j].lo[d] || D->b[j].hi[d] < D->b[i].lo[d])
      return -INFINITY; /* boxes apart */
  const double *w = sim->bodies.pts_world, rr = a->pt_radius + b->pt_radius;
  double worst = -INFINITY;
  for (size_t k = a->pt0; k < a->pt0 + a->npts; k++)
    for (size_t m = b->pt0; m < b->pt0 + b->npts; m++) {
      const double dx = w[3 * k] - w[3 * m], dy = w[3 * k + 1] - w[3 * m + 1],
                   dz = w[3 * k + 2] - w[3 * m + 2];
      worst = fmax(worst, rr - sqrt(dx * dx + dy * dy + dz * dz));
    }
  return worst;
}

int dem_check_start(const dem_state *D, const sd_sim *sim, sd_error *err) {
  static const char axis[] = "xyz";
  for (size_t i = 0; i < D->nb; i++) {
    const sd_body *sb = &sim->bodies.b[i];
    const dem_body *b = &D->b[i];
    for (int d = 0; d < 3; d++)
      if (b->lo[d] < sim->domain_min[d] || b->hi[d] > sim->domain_max[d])
        return sd_error_set(
            err, SD_ERR_INPUT,
            "bodies[%zu] \"%s\" lies outside the domain: it spans %c = %g "
            "to %g m, domain.min[%d] = %g, domain.max[%d] = %g (move it, or "
            "widen the domain)",
            i, sb->name, axis[d], b->lo[d], b->hi[d], d, sim->domain_min[d], d,
            sim->domain_max[d]);
    const double tol = START_OVERLAP * sb->pt_radius;
    for (int w = 0; w < D->nw; w++) {
      double n[3];
      const double o = wall_overlap(sim, i, &D->w[w].g, n);
      if (o > tol) {
        /* the wall on the other side too: the body does not fit */
        for (int v = 0; v < D->nw; v++) {
          double m[3] = {0, 0, 0};
          const double ov = v == w ? 0 : wall_overlap(sim, i, &D->w[v].g, m);
          if (ov > tol && n[0] * m[0] + n[1] * m[1] + n[2] * m[2] < -0.99)
            return sd_error_set(
                err, SD_ERR_INPUT,
                "bodies[%zu] \"%s\" does not fit between %s and %s: it "
                "reaches %.3g and %.3g m into them (make it smaller, or the "
                "tank wider)",
                i, sb->name, D->w[w].label, D->w[v].label, o, ov);
        }
        return sd_error_set(
            err, SD_ERR_INPUT,
            "bodies[%zu] \"%s\" starts %.3g m into %s, past its surface (a "
            "body at rest "
            "touches it, overlapping by micrometres): move its position by "
            "%.3g m along (%g, %g, %g), to [%.6g, %.6g, %.6g]",
            i, sb->name, o, D->w[w].label, o, n[0], n[1], n[2],
            sb->x[0] + o * n[0], sb->x[1] + o * n[1], sb->x[2] + o * n[2]);
      }
    }
    for (size_t j = i + 1; j < D->nb; j++) {
      const double o = body_overlap(D, sim, i, j),
                   tolj = START_OVERLAP *
                          fmin(sb->pt_radius, sim->bodies.b[j].pt_radius);
      if (o > tolj)
        return sd_error_set(
            err, SD_ERR_INPUT,
            "bodies[%zu] \"%s\" and bodies[%zu] \"%s\": their spheres overlap "
            "by %.3g m "
            "at the start (bodies at rest touch, overlapping by micrometres): "
            "move one of them apart",
            i, sb->name, j, sim->bodies.b[j].name, o);
    }
  }
  size_t counts[3];
  sd_sim_count_kinds(sim, counts);
  if (counts[0] && !sd_sim_count_flag(sim, SD_STAGE_COUPLING, NULL))
    sd_warning("the case has fluid and %zu bodies but no stage couples them "
               "(fsi.boundary_particles or fsi.contact_potential in "
               "pipeline.rates): the water will not move the bodies",
               D->nb);
  for (int e = 0; e < sim->ngeom; e++)
    if (sim->geom[e].type == SD_GEOM_MESH_OBSTACLE) {
      sd_warning("%s is a mesh obstacle: the fluid sees it, the %zu bodies "
                 "do not (they pass through it)",
                 sim->geom[e].path, D->nb);
      break;
    }
  return SD_OK;
}

int dem_read_case(dem_state *D, sd_sim *sim, sd_error *err) {
  const cJSON *json = sim->case_json;
  const cJSON *bs = cJSON_GetObjectItemCaseSensitive(json, "bodies");
  char b[96];
  if (!cJSON_IsArray(bs) || !bs->child)
    return sd_error_set(err, SD_ERR_INPUT,
                        "bodies = %s: dem.bodies needs a non-empty array of "
                        "bodies",
                        bs ? sd_json_brief(bs, b, sizeof b) : "(missing)");
  if (sim->dim != 3)
    return sd_error_set(err, SD_ERR_INPUT,
                        "dim = %d: DEM bodies need a 3D case", sim->dim);
  int rc = read_materials(D, json, err);
  if (rc || (rc = read_walls(D, sim, json, err)))
    return rc;
  /* Boundary particles only if a coupling stage in the pipeline uses them. */
  D->f_offset = D->f_ghost = -1;
  if (sd_sim_count_flag(sim, SD_STAGE_BODY_PARTICLES, NULL) &&
      ((D->f_offset = sd_particles_add_field(&sim->P, "body.offset", SD_F64, 3,
                                             SD_FIELD_CHECKPOINT)) < 0 ||
       (D->f_ghost = sd_particles_add_field(&sim->P, "body.ghost", SD_F64, 3,
                                            SD_FIELD_CHECKPOINT)) < 0))
    return sd_error_set(err, SD_ERR_FAIL, "dem.bodies: cannot add a field");
  D->nb = (size_t)cJSON_GetArraySize(bs);
  sim->bodies.n = D->nb;
  sim->bodies.b = sd_calloc(D->nb, sizeof(sd_body));
  D->b = sd_calloc(D->nb, sizeof(dem_body));
  size_t i = 0;
  for (const cJSON *it = bs->child; it; it = it->next, i++) {
    char p[64];
    sd_path_index(p, sizeof p, "bodies", (int)i);
    if ((rc = build_body(D, sim, it, p, i, err)))
      return rc;
  }
  if ((rc = check_pairs(D, err)))
    return rc;
  publish_walls(D, sim);
  if (D->f_offset >= 0)
    add_body_particles(D, sim);
  return SD_OK;
}

const sd_stage_section dem_sections[] = {
    {"materials", "map", "contact materials (mixing: see hertz_mindlin.h)",
     material_table},
    {"bodies", "list", "rigid bodies, each a clump of spheres P(dim, R)",
     body_table},
    {"walls", "list", "analytic walls the bodies touch", wall_table},
    {NULL, NULL, NULL, NULL}};
