/*
 * The host C test: the paper's closed loop (Section 4) run from C through libdsmc_ffi.a, with the
 * pendulum, the reference and the RK4 plant step written in C (loop.inc), checked against the
 * trajectory dsmc-core computes in Rust (reference_f64.h, by examples/c_reference.rs); then bad
 * input from C (checks.inc). Exits non-zero on any failure.
 *
 * The f64 tolerance. The C loop performs the Rust loop's IEEE-754 double operations in the same
 * order (no fused multiply-add: -ffp-contract=off), and both call the same libm (glibc's sin, cos
 * and pow, through std in Rust), so the trajectories should agree to the last bit. A check of
 * equality would however fail for a harmless reordering, so the tolerance is the size of one: a run
 * that rounds differently strays from the exact loop by about K u, u the unit roundoff and K how
 * this contracting loop amplifies rounding. The reference table gives K u_f32 for this loop, D = max
 * |Rust f32 - Rust f64| (x1 3.5e-7 rad, u 8.5e-6 N, chi^ 4.1e-6); K u_f64 is D 2^-29, and as in
 * examples/cortex-m the tolerance is 4 times that: 2.6e-15 rad, 6.3e-14 N, 3.1e-14. A wrong constant
 * or formula moves the trajectory by 1e-6 or more, a billion times that.
 *
 * The f32 run on the host is checked as the firmware checks itself: every 10 ms against the f64
 * run rounded to float, within 4 D (see firmware.c).
 */
#include <stdlib.h>

#include "reference_f32.h"
#include "reference_f64.h"
#include "design_f64.h"
#include "common.h"
#include "design.inc"

static int check_trajectory_f64(void) {
  double tolerance[3];
  for (int i = 0; i < 3; i++) tolerance[i] = 4.0 * REFERENCE_HOST_F32_DEVIATION[i] * ldexp(1.0, -29);
  dsmc_config_f64 config;
  loop_f64 lp;
  if (dsmc_config_paper_f64(REFERENCE_TERMINAL_TIME, &config) != DSMC_STATUS_OK ||
      loop_init_f64(&lp, &config, REFERENCE_DT) != DSMC_STATUS_OK) {
    printf("  FAIL: the paper's configuration was refused\n");
    return 0;
  }
  deviation d = {0};
  unsigned long exact = 0;
  for (unsigned long k = 0; k <= REFERENCE_STEPS; k++) {
    inputs_f64 in;
    dsmc_output_f64 out;
    double x1 = lp.x[0];
    dsmc_status s = loop_advance_f64(&lp, &in, &out);
    if (s != DSMC_STATUS_OK) {
      printf("  FAIL: step %lu: %s\n", k, dsmc_status_name(s));
      return 0;
    }
    double got[3] = {x1, out.u, out.chi_hat};
    deviation_add(&d, (double)k * REFERENCE_DT, got, REFERENCE_F64[k], tolerance);
    exact += got[0] == REFERENCE_F64[k][0] && got[1] == REFERENCE_F64[k][1] && got[2] == REFERENCE_F64[k][2];
  }
  printf("trajectory f64: %lu samples of 10 s at 1 kHz from C, compared with Rust's f64 run at every "
         "sample; %lu of them bit-identical\n", d.compared, exact);
  deviation_print(&d, tolerance, "4 D 2^-29");
  return d.outside == 0 && d.compared == REFERENCE_STEPS + 1;
}

static int check_trajectory_f32(void) {
  double tolerance[3];
  for (int i = 0; i < 3; i++) tolerance[i] = 4.0 * REFERENCE_HOST_F32_DEVIATION[i];
  dsmc_config_f32 config;
  loop_f32 lp;
  if (dsmc_config_paper_f32((float)REFERENCE_TERMINAL_TIME, &config) != DSMC_STATUS_OK ||
      loop_init_f32(&lp, &config, (float)REFERENCE_DT) != DSMC_STATUS_OK) {
    printf("  FAIL: the paper's configuration was refused\n");
    return 0;
  }
  deviation d = {0};
  for (unsigned long k = 0; k <= REFERENCE_STEPS; k++) {
    inputs_f32 in;
    dsmc_output_f32 out;
    float x1 = lp.x[0];
    dsmc_status s = loop_advance_f32(&lp, &in, &out);
    if (s != DSMC_STATUS_OK) {
      printf("  FAIL: step %lu: %s\n", k, dsmc_status_name(s));
      return 0;
    }
    if (k % REFERENCE_EVERY == 0) {
      double got[3] = {x1, out.u, out.chi_hat};
      const float *e = REFERENCE_F32[k / REFERENCE_EVERY];
      double expected[3] = {e[0], e[1], e[2]};
      deviation_add(&d, (double)k * REFERENCE_DT, got, expected, tolerance);
    }
  }
  printf("trajectory f32: the same loop in float, compared every 10 ms with Rust's f64 run\n");
  deviation_print(&d, tolerance, "4 D");
  return d.outside == 0 && d.compared == REFERENCE_STEPS / REFERENCE_EVERY + 1;
}

static void check_names(void) {
  static const struct {
    int code;
    const char *name;
  } names[] = {
      {DSMC_STATUS_OK, "DSMC_STATUS_OK"},
      {DSMC_STATUS_NON_FINITE, "DSMC_STATUS_NON_FINITE"},
      {DSMC_STATUS_NOT_POSITIVE, "DSMC_STATUS_NOT_POSITIVE"},
      {DSMC_STATUS_NEGATIVE, "DSMC_STATUS_NEGATIVE"},
      {DSMC_STATUS_EXPONENT_OUT_OF_RANGE, "DSMC_STATUS_EXPONENT_OUT_OF_RANGE"},
      {DSMC_STATUS_OUT_OF_RANGE, "DSMC_STATUS_OUT_OF_RANGE"},
      {DSMC_STATUS_INITIAL_OUTPUT_OUTSIDE_LIMIT, "DSMC_STATUS_INITIAL_OUTPUT_OUTSIDE_LIMIT"},
      {DSMC_STATUS_SINGULAR_INPUT_GAIN, "DSMC_STATUS_SINGULAR_INPUT_GAIN"},
      {DSMC_STATUS_ILL_CONDITIONED_INPUT_GAIN, "DSMC_STATUS_ILL_CONDITIONED_INPUT_GAIN"},
      {DSMC_STATUS_NOT_STARTED, "DSMC_STATUS_NOT_STARTED"},
      {DSMC_STATUS_NEEDS_SAMPLED_MODE, "DSMC_STATUS_NEEDS_SAMPLED_MODE"},
      {DSMC_STATUS_LENGTH_MISMATCH, "DSMC_STATUS_LENGTH_MISMATCH"},
      {DSMC_STATUS_OVERFLOW, "DSMC_STATUS_OVERFLOW"},
      {DSMC_STATUS_DIVERGED, "DSMC_STATUS_DIVERGED"},
      {DSMC_STATUS_STOPPED, "DSMC_STATUS_STOPPED"},
      {DSMC_STATUS_UNSUPPORTED, "DSMC_STATUS_UNSUPPORTED"},
      {DSMC_STATUS_NULL_POINTER, "DSMC_STATUS_NULL_POINTER"},
      {DSMC_STATUS_MISALIGNED_POINTER, "DSMC_STATUS_MISALIGNED_POINTER"},
      {DSMC_STATUS_NOT_INITIALISED, "DSMC_STATUS_NOT_INITIALISED"},
      {DSMC_STATUS_INVALID_KIND, "DSMC_STATUS_INVALID_KIND"},
      {1, "DSMC_STATUS_UNKNOWN"},
      {-16, "DSMC_STATUS_UNKNOWN"},
  };
  for (unsigned i = 0; i < sizeof names / sizeof names[0]; i++)
    CHECK(strcmp(dsmc_status_name(names[i].code), names[i].name) == 0, "dsmc_status_name(%d) = %s",
          names[i].code, dsmc_status_name(names[i].code));
  /* Truncation: the message is cut to the buffer and NUL-terminated. */
  dsmc_config_f64 config;
  dsmc_config_paper_f64(1.0, &config);
  config.kp = 0.0;
  char small[6];
  CHECK(dsmc_explain_config_f64(&config, small, sizeof small) == DSMC_STATUS_NOT_POSITIVE &&
            strcmp(small, "kp mu") == 0,
        "a truncated message: \"%s\"", small);
  char ok[8];
  dsmc_config_paper_f64(1.0, &config);
  CHECK(dsmc_explain_config_f64(&config, ok, sizeof ok) == DSMC_STATUS_OK && strcmp(ok, "ok") == 0,
        "the message of a valid config: \"%s\"", ok);
}

int main(void) {
  _Static_assert(sizeof(dsmc_controller_f32) == 152 && _Alignof(dsmc_controller_f32) == 4, "f32 layout");
  _Static_assert(sizeof(dsmc_controller_f64) == 304 && _Alignof(dsmc_controller_f64) == 8, "f64 layout");
  int trajectories = check_trajectory_f64();
  trajectories &= check_trajectory_f32();
  CHECK(trajectories, "the trajectories");
  check_names();
  check_design();
  check_bad_input_f64();
  check_bad_input_f32();
  check_api_f64();
  check_api_f32();
  printf("host: %u passed, %u failed\n", checks_passed, checks_failed);
  if (checks_failed == 0) printf("host C test: PASS\n");
  return checks_failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
