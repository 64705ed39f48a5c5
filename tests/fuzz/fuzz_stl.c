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
#include "fuzz_file.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fuzz_file(data, size, "stl");
  if (!path)
    return 0;
  sd_mesh m;
  sd_error err = {0};
  if (sd_mesh_read(path, 1.0, "fuzz.stl", &m, &err) == SD_OK)
    sd_mesh_free(&m);
  return 0;
}
