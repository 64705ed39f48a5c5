/**
 * @file fuzz_stl.c
 * @brief libFuzzer target: the STL reader of body shapes (make fuzz).
 *
 * An input is an STL file's bytes, ASCII or binary, written to a file of
 * its own (the reader takes a path, as a case names one) and read with
 * sd_mesh_read: a mesh or an error, never a crash, a hang or a leak.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "../../core/mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static char path[64];
  if (!path[0])
    snprintf(path, sizeof path, "/tmp/sphdem-fuzz-%ld.stl", (long)getpid());
  FILE *f = fopen(path, "wb");
  if (!f)
    return 0;
  const size_t put = fwrite(data, 1, size, f);
  fclose(f);
  if (put != size)
    return 0;
  sd_mesh m;
  sd_error err = {0};
  if (sd_mesh_read(path, 1.0, "fuzz.stl", &m, &err) == SD_OK)
    sd_mesh_free(&m);
  return 0;
}
