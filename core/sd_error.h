/**
 * @file sd_error.h
 * @brief Error codes, error records and the run log of sphdem.
 *
 * Set-up code returns an error code and fills an sd_error; only main()
 * turns it into an exit status (the contract in DESIGN.md: 0 done, 1 other,
 * 2 bad input, 3 unphysical simulation).  Messages about bad input always
 * name the JSON path and the offending value.
 */
#ifndef SD_ERROR_H
#define SD_ERROR_H

#include <stdarg.h>
#include <stddef.h>

enum sd_status {
  SD_OK = 0,
  SD_ERR_FAIL = 1,       /**< anything else: I/O, out of memory, internal */
  SD_ERR_INPUT = 2,      /**< bad case file, bad option, bad command line */
  SD_ERR_UNPHYSICAL = 3, /**< NaN, particles lost in bulk, ... */
};

/** An error record: the first error set wins, later ones are ignored. */
typedef struct sd_error {
  int code;
  char msg[1024];
} sd_error;

/** Record an error (printf format) unless one is already set; returns code. */
int sd_error_set(sd_error *err, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/** Log verbosity: quiet runs print only warnings and errors. */
void sd_log_set_quiet(int quiet);
int sd_log_is_quiet(void);
/** Also copy every log line into this file (NULL stops copying). */
void sd_log_set_file(const char *path);

/** An informational line on stderr (and the log file). */
void sd_message(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/** A line for the log file only (per-step detail: dt and its limit). */
void sd_log_detail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/** A warning: always printed. */
void sd_warning(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/** Internal error that cannot be recovered: prints where and aborts. */
_Noreturn void sd_fatal_at(const char *file, int line, const char *func,
                           const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
#define sd_fatal(...) sd_fatal_at(__FILE__, __LINE__, __func__, __VA_ARGS__)

/** malloc/calloc/realloc that never return NULL for a non-zero size. */
void *sd_malloc(size_t n);
void *sd_calloc(size_t count, size_t size);
void *sd_realloc(void *p, size_t n);
char *sd_strdup(const char *s);

#endif
