/**
 * @file fuzz_case.c
 * @brief libFuzzer target: the case reader (make fuzz; docs/errors.md).
 *
 * An input is a case file's text, then optionally a NUL and --set
 * assignments, each ended by a NUL: what a user gives `sphdem check`.  The
 * text is parsed (sd_case_parse), the assignments applied (sd_case_set)
 * and the case validated (sd_sim_setup), as the command line does before
 * it allocates particles.  Whatever the bytes, each step must return an
 * error or succeed, and free what it took: ASan and UBSan watch.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "case.h"
#include "sim.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  /* the input as NUL-separated strings, each ended */
  char *t = malloc(size + 1);
  if (!t)
    return 0;
  memcpy(t, data, size);
  t[size] = '\0';
  sd_error err = {0};
  cJSON *json = NULL;
  size_t p = strlen(t) + 1;
  if (sd_case_parse(t, "fuzz.json", &json, &err) == SD_OK) {
    int rc = SD_OK;
    for (; rc == SD_OK && p < size + 1; p += strlen(t + p) + 1)
      if (t[p])
        rc = sd_case_set(json, t + p, &err);
    if (rc == SD_OK) {
      sd_sim sim;
      memset(&sim, 0, sizeof sim);
      sd_sim_setup(&sim, json, "fuzz.json", &err); /* owns json now */
      sd_sim_free(&sim);
    } else
      cJSON_Delete(json);
  }
  free(t);
  return 0;
}
