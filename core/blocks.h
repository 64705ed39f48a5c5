/**
 * @file blocks.h
 * @brief Blocks of cells in colours, for pair loops that write to both
 * particles of a pair (each pair evaluated once) without atomics and in
 * an order fixed by the grid.
 *
 * A particle's neighbours lie within R = reach cells of its own along
 * each axis (core/grid.h).  A loop that, for each particle of a block,
 * also adds to its neighbours writes to the block and to R cells around
 * it.  With blocks of 2R cells along x and y, two blocks of the same
 * parity along an axis have a whole block between them, of which each
 * writes at most R cells: they never write to the same particle.  Along
 * z the same holds with blocks of 2R, or of R where the loop writes only
 * upwards (each pair taken by the particle earlier in the store, which is
 * ordered by z first).  So the blocks of one parity along every axis, a
 * colour, run side by side, the eight colours one after the other, and
 * each particle receives its shares in an order that the grid fixes,
 * whatever the thread count (the restart and thread-count tests compare
 * runs bit for bit).
 *
 * sd_blocks_plan() lists, per colour, the blocks that hold particles of
 * one part of the store, the heaviest first: threads that take blocks in
 * that order finish a colour nearly together.  The order within a colour
 * changes no sum, as its blocks write to disjoint particles.
 */
#ifndef SD_BLOCKS_H
#define SD_BLOCKS_H

#include <stddef.h>

#include "grid.h"

#define SD_BLOCK_COLOURS 8

/** A block of a colour and the particles of the planned part in it. */
typedef struct sd_block_load {
  int b;
  size_t n;
} sd_block_load;

typedef struct sd_blocks {
  int side[3];         /**< cells per block along each axis */
  int per[3][2];       /**< blocks of parity 0 and 1 along each axis */
  sd_block_load *plan; /**< each colour's blocks with particles, heaviest
                            first: plan[start[c]] .. plan[start[c+1]-1] */
  size_t start[SD_BLOCK_COLOURS + 1], cap;
  size_t least; /**< fewest blocks with particles in a colour that has any
                     (0 when no colour has any) */
} sd_blocks;

void sd_blocks_free(sd_blocks *B);

/**
 * Plan the blocks of the grid for the particles of part `part`
 * (SD_GRID_FLUID or SD_GRID_OTHER): blocks of 2R x 2R x R cells when the
 * loop writes upwards only (`up_only`), else 2R x 2R x 2R.
 */
void sd_blocks_plan(sd_blocks *B, const sd_grid *g, int part, int up_only);

/** Cells [lo, hi) along each axis of block b of colour c. */
void sd_blocks_box(const sd_blocks *B, const sd_grid *g, int c, int b,
                   int lo[3], int hi[3]);

/* Run the body for every particle I (size_t) of part PART in the planned
 * block Q (an index into B->plan) of colour C, in store order.  Names
 * ending in _ are its own. */
#define SD_FOR_BLOCK(G, B, C, Q, PART, I, ...)                                 \
  do {                                                                         \
    int sd_lo_[3], sd_hi_[3];                                                  \
    sd_blocks_box((B), (G), (C), (B)->plan[Q].b, sd_lo_, sd_hi_);              \
    SD_FOR_CELLS((G), (PART), sd_lo_, sd_hi_, I, __VA_ARGS__);                 \
  } while (0)

#endif
