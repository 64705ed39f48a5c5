/**
 * @file fuzz_file.h
 * @brief For fuzz targets whose reader takes a path (STL, checkpoint): the
 * input's bytes written to a file of this process's own.
 */
#ifndef SD_FUZZ_FILE_H
#define SD_FUZZ_FILE_H

#include <stdint.h>
#include <stdio.h>
#include <unistd.h>

/* The input as /tmp/sphdem-fuzz-PID.EXT (EXT e.g. "stl"): its path, or NULL
 * when it could not be written whole.  The path is the same each call. */
static inline const char *fuzz_file(const uint8_t *data, size_t size,
                                    const char *ext) {
  static char path[64];
  if (!path[0])
    snprintf(path, sizeof path, "/tmp/sphdem-fuzz-%ld.%s", (long)getpid(), ext);
  FILE *f = fopen(path, "wb");
  if (!f)
    return NULL;
  const size_t put = fwrite(data, 1, size, f);
  fclose(f);
  return put == size ? path : NULL;
}

#endif
