/* The header under each C and C++ standard it supports (examples/c/run.sh compiles this file with
 * -std=c99, c11, c17 and, as C++, c++11, c++17, c++20, each with -pedantic-errors): a use of its
 * types, enums and functions, so that a construct newer than the standard fails the build. C89 and
 * C++98 are not supported: the header's // comments (cbindgen writes them) need C99, its enums with
 * an underlying type (`enum dsmc_status : int32_t`) C++11. */
#include "dsmc.h"

int main(void) {
  dsmc_config_f32 config;
  dsmc_status status = dsmc_config_paper_f32(1.0f, &config);
  return status == DSMC_STATUS_OK && config.switching == DSMC_SWITCHING_SATURATION ? 0 : 1;
}
