/**
 * @file fuzz_checkpoint.c
 * @brief libFuzzer target: the checkpoint reader (make fuzz).
 *
 * An input is a checkpoint file's bytes (the seed: a real checkpoint of a
 * block of eight particles), written to a file of its own and read as
 * `sphdem run --restart` reads one: its stored case (HDF5 string, then
 * JSON), its clock, then its state into a simulation set up from the
 * seed's case, whose fields the state must match.  Each read must succeed
 * or return an error; ASan and UBSan watch.  The HDF5 library's own parser
 * is fuzzed with it: a crash inside libhdf5 is reported like ours.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cJSON.h>

#include "case.h"
#include "checkpoint.h"
#include "fuzz_file.h"
#include "h5util.h"
#include "sim.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The seed's case: tests/fuzz/corpus/checkpoint/block8.h5 was written by
 * `sphdem run` from it (cases/ballistic.json at dp 0.25). */
static const char seed_case[] =
    "{\"name\":\"block8\",\"dim\":3,\"dp\":0.25,\"time\":{\"end\":0.01,"
    "\"dt_max\":0.001},\"physics\":{\"gravity\":[0,0,-9.81],\"rho0\":1000},"
    "\"domain\":{\"min\":[-1,-1,-10],\"max\":[10,1,10]},\"particles\":[{"
    "\"type\":\"fluid_box\",\"name\":\"block\",\"min\":[0,0,0],\"max\":[0.5,"
    "0.5,0.5],\"velocity\":[3,0.5,4]}],\"integrator\":{\"type\":"
    "\"symplectic\"},\"pipeline\":{\"rates\":[\"gravity\"]}}";

static sd_sim *seed_sim(void) {
  static sd_sim sim;
  static int ready;
  if (!ready) {
    sd_error err = {0};
    cJSON *json = cJSON_Parse(seed_case);
    if (!json || sd_sim_setup(&sim, json, "block8.json", &err) != SD_OK ||
        sd_sim_allocate(&sim, &err) != SD_OK) {
      fprintf(stderr, "fuzz_checkpoint: the seed case fails: %s\n", err.msg);
      abort();
    }
    ready = 1;
  }
  return &sim;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  sd_h5_quiet();
  const char *path = fuzz_file(data, size, "h5");
  if (!path)
    return 0;
  sd_error err = {0};
  cJSON *json = NULL;
  if (sd_checkpoint_read_case(path, &json, &err) == SD_OK)
    cJSON_Delete(json);
  double t;
  long step;
  memset(&err, 0, sizeof err);
  sd_sim *sim = seed_sim();
  if (sd_checkpoint_read_clock(path, &t, &step, &err) == SD_OK) {
    memset(&err, 0, sizeof err);
    sd_checkpoint_read_state(sim, path, &err);
  }
  return 0;
}
