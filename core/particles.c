/** @file particles.c  The structure-of-arrays particle store. */
#include "particles.h"

#include <stdlib.h>
#include <string.h>

#include "sd_error.h"

size_t sd_dtype_size(sd_dtype t) {
  switch (t) {
  case SD_F64:
  case SD_I64:
    return 8;
  case SD_F32:
  case SD_I32:
    return 4;
  case SD_I8:
    return 1;
  }
  return 0;
}

const char *sd_dtype_name(sd_dtype t) {
  static const char *const names[] = {"f64", "f32", "i64", "i32", "i8"};
  return names[t];
}

void sd_particles_init(sd_particles *p) {
  memset(p, 0, sizeof *p);
  const unsigned ck = SD_FIELD_CHECKPOINT;
  /* The order must match enum sd_core_field. */
  sd_particles_add_field(p, "position", SD_F64, 3, ck);
  sd_particles_add_field(p, "velocity", SD_F64, 3, ck);
  /* rates: zeroed after each sort, then summed by the rate stages */
  sd_particles_add_field(p, "acceleration", SD_F64, 3, SD_FIELD_SCRATCH);
  sd_particles_add_field(p, "density", SD_F64, 1, ck);
  sd_particles_add_field(p, "density_rate", SD_F64, 1, SD_FIELD_SCRATCH);
  sd_particles_add_field(p, "pressure", SD_F64, 1, ck);
  sd_particles_add_field(p, "mass", SD_F64, 1, ck);
  sd_particles_add_field(p, "kind", SD_I8, 1, ck);
  sd_particles_add_field(p, "body", SD_I32, 1, ck);
  sd_particles_add_field(p, "id", SD_I64, 1, ck);
}

void sd_particles_free(sd_particles *p) {
  for (int f = 0; f < p->nfields; f++)
    for (int c = 0; c < p->field[f].ncomp; c++)
      free(p->field[f].comp[c]);
  free(p->scratch);
  memset(p, 0, sizeof *p);
}

int sd_particles_find(const sd_particles *p, const char *name) {
  for (int f = 0; f < p->nfields; f++)
    if (strcmp(p->field[f].name, name) == 0)
      return f;
  return -1;
}

int sd_particles_add_field(sd_particles *p, const char *name, sd_dtype type,
                           int ncomp, unsigned flags) {
  int f = sd_particles_find(p, name);
  if (f >= 0)
    return (p->field[f].type == type && p->field[f].ncomp == ncomp) ? f : -1;
  if (p->nfields == SD_MAX_FIELDS || strlen(name) >= SD_FIELD_NAME_MAX ||
      ncomp < 1 || ncomp > 3)
    return -1;
  f = p->nfields++;
  sd_field *fd = &p->field[f];
  memset(fd, 0, sizeof *fd);
  memcpy(fd->name, name, strlen(name) + 1); /* length checked above */
  fd->type = type;
  fd->ncomp = ncomp;
  fd->flags = flags;
  for (int c = 0; c < ncomp; c++)
    fd->comp[c] = sd_calloc(p->cap ? p->cap : 1, sd_dtype_size(type));
  return f;
}

void sd_particles_resize(sd_particles *p, size_t n) {
  if (n > p->cap) {
    size_t cap = p->cap ? p->cap : 64;
    while (cap < n)
      cap += cap / 2 + 1;
    for (int f = 0; f < p->nfields; f++) {
      size_t es = sd_dtype_size(p->field[f].type);
      for (int c = 0; c < p->field[f].ncomp; c++)
        p->field[f].comp[c] = sd_realloc(p->field[f].comp[c], cap * es);
    }
    p->scratch = sd_realloc(p->scratch, cap * 8);
    p->cap = cap;
  }
  /* New elements are zero.  The tail past n is not kept zero (the sort
   * swaps arrays with the scratch buffer), so growing clears what it adds. */
  for (int f = 0; f < p->nfields && n > p->n; f++) {
    size_t es = sd_dtype_size(p->field[f].type);
    for (int c = 0; c < p->field[f].ncomp; c++)
      memset((char *)p->field[f].comp[c] + p->n * es, 0, (n - p->n) * es);
  }
  p->n = n;
}

/* dst[i] = src[perm[i]] for elements of es bytes. */
static void gather(const void *restrict src_, void *restrict dst_, size_t es,
                   const size_t *restrict perm, size_t n) {
  switch (es) {
  case 8: {
    const uint64_t *restrict src = src_;
    uint64_t *restrict dst = dst_;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++)
      dst[i] = src[perm[i]];
    break;
  }
  case 4: {
    const uint32_t *restrict src = src_;
    uint32_t *restrict dst = dst_;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++)
      dst[i] = src[perm[i]];
    break;
  }
  default: {
    const uint8_t *restrict src = src_;
    uint8_t *restrict dst = dst_;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++)
      dst[i] = src[perm[i]];
  }
  }
}

void sd_particles_permute(sd_particles *p, const size_t *perm) {
  if (p->n == 0 || !p->scratch) /* scratch exists once anything was stored */
    return;
  for (int f = 0; f < p->nfields; f++) {
    if (p->field[f].flags & SD_FIELD_SCRATCH)
      continue;
    const size_t es = sd_dtype_size(p->field[f].type);
    for (int c = 0; c < p->field[f].ncomp; c++) {
      void **a = &p->field[f].comp[c];
      gather(*a, p->scratch, es, perm, p->n);
      if (es == 8) { /* both cap * 8 bytes: trade them */
        void *t = *a;
        *a = p->scratch;
        p->scratch = t;
      } else {
        memcpy(*a, p->scratch, p->n * es);
      }
    }
  }
}

size_t sd_particles_compact(sd_particles *p, const unsigned char *keep) {
  size_t m = 0;
  size_t *perm = sd_malloc((p->n ? p->n : 1) * sizeof *perm);
  for (size_t i = 0; i < p->n; i++)
    if (keep[i])
      perm[m++] = i;
  size_t n_old = p->n;
  p->n = m; /* gather only the kept prefix */
  sd_particles_permute(p, perm);
  p->n = n_old;
  sd_particles_resize(p, m);
  free(perm);
  return m;
}

void sd_particles_copy_kept(sd_particles *dst, const sd_particles *src) {
  const unsigned ck = SD_FIELD_CHECKPOINT;
  if (dst->nfields != src->nfields || dst->cap < src->n) {
    /* the same fields, storage for the kept ones only, room to grow as
     * the source's */
    sd_particles_free(dst);
    dst->nfields = src->nfields;
    dst->cap = src->cap;
    for (int f = 0; f < src->nfields; f++) {
      dst->field[f] = src->field[f];
      for (int c = 0; c < 3; c++)
        dst->field[f].comp[c] =
            (src->field[f].flags & ck) && c < src->field[f].ncomp
                ? sd_malloc(dst->cap * sd_dtype_size(src->field[f].type))
                : NULL;
    }
  }
  dst->n = src->n;
  for (int f = 0; f < src->nfields; f++) {
    if (!(src->field[f].flags & ck))
      continue;
    const size_t es = sd_dtype_size(src->field[f].type);
    for (int c = 0; c < src->field[f].ncomp; c++)
      memcpy(dst->field[f].comp[c], src->field[f].comp[c], src->n * es);
  }
}

size_t sd_particles_bytes_per_particle(const sd_particles *p, unsigned flags) {
  size_t b = 0;
  for (int f = 0; f < p->nfields; f++)
    if ((p->field[f].flags & flags) == flags)
      b += sd_dtype_size(p->field[f].type) * (size_t)p->field[f].ncomp;
  return b;
}
