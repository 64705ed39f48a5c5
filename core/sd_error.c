/** @file sd_error.c  Error records, log lines and checked allocation. */
#include "sd_error.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int sd_error_set(sd_error *err, int code, const char *fmt, ...) {
  if (err == NULL || err->code != SD_OK)
    return err ? err->code : code;
  err->code = code;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err->msg, sizeof err->msg, fmt, ap);
  va_end(ap);
  return code;
}

/* The log sink is the core's own service; stages reach it only through
 * sd_message/sd_warning, so no state is shared behind the core's back. */
static int log_quiet;
static FILE *log_file;

void sd_log_set_quiet(int quiet) { log_quiet = quiet; }
int sd_log_is_quiet(void) { return log_quiet; }

void sd_log_set_file(const char *path) {
  if (log_file)
    fclose(log_file);
  log_file = path ? fopen(path, "a") : NULL;
}

static void log_line(int always, const char *tag, const char *fmt, va_list ap) {
  va_list copy;
  va_copy(copy, ap);
  if (always || !log_quiet) {
    fprintf(stderr, "sphdem: %s", tag);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
  }
  if (log_file) {
    fputs(tag, log_file);
    vfprintf(log_file, fmt, copy);
    fputc('\n', log_file);
    fflush(log_file);
  }
  va_end(copy);
}

void sd_message(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  log_line(0, "", fmt, ap);
  va_end(ap);
}

void sd_log_detail(const char *fmt, ...) {
  if (!log_file)
    return;
  va_list ap;
  va_start(ap, fmt);
  vfprintf(log_file, fmt, ap);
  va_end(ap);
  fputc('\n', log_file);
  fflush(log_file);
}

void sd_warning(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  log_line(1, "warning: ", fmt, ap);
  va_end(ap);
}

void sd_fatal_at(const char *file, int line, const char *func, const char *fmt,
                 ...) {
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "sphdem: internal error in %s (%s:%d): ", func, file, line);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
  abort();
}

void *sd_malloc(size_t n) {
  void *p = malloc(n ? n : 1);
  if (!p)
    sd_fatal("out of memory allocating %zu bytes", n);
  return p;
}

void *sd_calloc(size_t count, size_t size) {
  void *p = calloc(count ? count : 1, size ? size : 1);
  if (!p)
    sd_fatal("out of memory allocating %zu x %zu bytes", count, size);
  return p;
}

void *sd_realloc(void *p, size_t n) {
  void *q = realloc(p, n ? n : 1);
  if (!q)
    sd_fatal("out of memory reallocating to %zu bytes", n);
  return q;
}

char *sd_strdup(const char *s) {
  size_t n = strlen(s) + 1;
  return memcpy(sd_malloc(n), s, n);
}
