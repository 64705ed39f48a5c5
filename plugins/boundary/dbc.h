/**
 * @file dbc.h
 * @brief Dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple
 * 2007; docs/method.md §3.1): the density of a boundary particle (wall or
 * body) never falls below rho0, so a wall only ever pushes.  Every
 * integrator applies this after its density updates.
 */
#ifndef SD_DBC_H
#define SD_DBC_H

#include <stdint.h>

#include "../../core/particles.h"

static inline double sd_dbc_density(int8_t kind, double rho, double rho0) {
  return (kind != SD_KIND_FLUID && rho < rho0) ? rho0 : rho;
}

#endif
