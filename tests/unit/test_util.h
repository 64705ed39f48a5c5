/** @file test_util.h  Common set-up for the CMocka unit tests. */
#ifndef SD_TEST_UTIL_H
#define SD_TEST_UTIL_H

#include <fenv.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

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
