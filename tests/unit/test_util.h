/** @file test_util.h  Common set-up for the CMocka unit tests. */
#ifndef SD_TEST_UTIL_H
#define SD_TEST_UTIL_H

#include <fenv.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <cJSON.h>
#include <string.h>

#include "sim.h"

/* A stage's options as a test writes them, the case's kernel among them
 * for brevity: "kernel" is taken out of o and set as the case reader sets
 * physics.kernel (sim->kernel at sim->h, cubic when absent); the rest is
 * for the stage's own table.  Call after sim->dim and sim->h are set. */
static inline void sd_test_take_kernel(sd_sim *sim, cJSON *o) {
  const cJSON *k = o ? cJSON_GetObjectItemCaseSensitive(o, "kernel") : NULL;
  const int type = cJSON_IsString(k) && !strcmp(k->valuestring, "wendland")
                       ? SD_KERNEL_WENDLAND
                       : SD_KERNEL_CUBIC;
  if (k)
    cJSON_DeleteItemFromObjectCaseSensitive(o, "kernel");
  sd_kernel_init(&sim->kernel, type, sim->dim, sim->h);
}

/* Trap invalid operations, division by zero and overflow in every test. */
static inline void sd_test_trap_fp(void) {
  feenableexcept(FE_DIVBYZERO | FE_INVALID | FE_OVERFLOW);
}

/* Deterministic uniform numbers in [0, 1) (xorshift64*). */
static inline double sd_test_rand(uint64_t *s) {
  *s ^= *s >> 12;
  *s ^= *s << 25;
  *s ^= *s >> 27;
  return (double)((*s * 2685821657736338717ull) >> 11) * 0x1.0p-53;
}

#endif
