/** @file version.h  The version of sphdem (semantic versioning). */
#ifndef SD_VERSION_H
#define SD_VERSION_H
#define SD_VERSION "0.1.0"
#endif
