/* dsmc_design_f64 from C: the DC motor of docs/tuning.md sized by a design call (no hand sizing),
 * compared with dsmc-core's own Config::design on the same points (design_f64.h, written by
 * crates/dsmc-ffi/examples/c_reference.rs), then run in closed loop on a motor with 10 % more
 * inertia and 50 % more friction. Needs common.h (CHECK) and design_f64.h. */

#define MOTOR_J 2.0e-3
#define MOTOR_B 1.0e-3
#define MOTOR_KT 0.1
#define MOTOR_TC 0.02
#define MOTOR_VC 0.05

/* The model at (x1, x2): f, b and the one nonzero partial df/dx2. */
static dsmc_model_f64 motor_model(double x2) {
  double sech = 1.0 / cosh(x2 / MOTOR_VC);
  dsmc_model_f64 m = {0};
  m.f = (-MOTOR_B * x2 - MOTOR_TC * tanh(x2 / MOTOR_VC)) / MOTOR_J;
  m.b = MOTOR_KT / MOTOR_J;
  m.df_dx2 = (-MOTOR_B - MOTOR_TC / MOTOR_VC * sech * sech) / MOTOR_J;
  return m;
}

/* x1d = sin(2 t) and its derivatives. */
static dsmc_reference_f64 motor_reference(double t) {
  double s = sin(2.0 * t), c = cos(2.0 * t);
  dsmc_reference_f64 r = {s, 2.0 * c, -4.0 * s, -8.0 * c};
  return r;
}

static void check_design(void) {
  static dsmc_design_point_f64 points[DESIGN_POINTS];
  for (int k = 0; k < DESIGN_POINTS; k++) {
    double t = DESIGN_PERIOD * k / DESIGN_POINTS;
    points[k].reference = motor_reference(t);
    points[k].model = motor_model(points[k].reference.r1);
  }
  dsmc_design_task_f64 task = {0};
  task.dt = 1e-3;
  task.output_limit = 2.0;
  task.d_max = 32.0;
  task.d_rate_max = 300.0;
  task.period = DESIGN_PERIOD;
  task.start_model = motor_model(0.0);
  task.sensors = DSMC_SENSORS_STATE;
  dsmc_config_f64 config;
  dsmc_design_report_f64 report;
  dsmc_status s = dsmc_design_f64(&task, points, DESIGN_POINTS, &config, &report);
  CHECK(s == DSMC_STATUS_OK, "dsmc_design_f64: %s", dsmc_status_name(s));
  double got[DESIGN_VALUES] = {config.kp, config.ki, config.g1, config.gamma, config.phi, config.psi,
                               config.chi_hat_max, config.leakage, config.terminal_time, config.u0,
                               report.pole, report.required_input};
  double worst = 0.0;
  for (int i = 0; i < DESIGN_VALUES; i++) {
    double scale = fabs(DESIGN_F64[i]) > 1.0 ? fabs(DESIGN_F64[i]) : 1.0;
    double off = fabs(got[i] - DESIGN_F64[i]) / scale;
    worst = off > worst ? off : worst;
  }
  CHECK(worst <= 1e-12, "C's design is Rust's to 1e-12: worst relative difference %.3g", worst);
  printf("design f64: C's dsmc_design_f64 against Rust's Config::design on the motor, %d values, worst "
         "relative difference %.3g\n", DESIGN_VALUES, worst);

  /* The designed loop on the true motor (10 % more inertia, 50 % more friction), 4 s at 1 kHz,
   * the plant by 10 Euler substeps per sample. */
  dsmc_controller_f64 c;
  CHECK(dsmc_init_f64(&c, &config) == DSMC_STATUS_OK, "init from the design");
  double x1 = 0.0, x2 = 0.0, worst_error = 0.0, largest_u = 0.0;
  for (int k = 0; k < 4000; k++) {
    double t = k * 1e-3;
    dsmc_model_f64 m = motor_model(x2);
    dsmc_reference_f64 r = motor_reference(t);
    dsmc_measurement_f64 meas = {x1, x2, 0.0, 0};
    dsmc_output_f64 out;
    if (dsmc_step_f64(&c, &meas, &r, &m, 1e-3, &out) != DSMC_STATUS_OK) {
      CHECK(0, "a step of the designed loop failed at t = %g", t);
      return;
    }
    for (int j = 0; j < 10; j++) {
      double a = (-MOTOR_B * x2 - 1.5 * MOTOR_TC * tanh(x2 / MOTOR_VC) + MOTOR_KT * out.u) / (1.1 * MOTOR_J);
      x1 += 1e-4 * x2;
      x2 += 1e-4 * a;
    }
    if (t >= 2.0 && fabs(x1 - sin(2.0 * (t + 1e-3))) > worst_error) worst_error = fabs(x1 - sin(2.0 * (t + 1e-3)));
    if (fabs(out.u) > largest_u) largest_u = fabs(out.u);
  }
  CHECK(worst_error < 0.02 && largest_u <= 2.0, "the designed loop: max |e| after 2 s %.3g rad, max |u| %.3g A",
        worst_error, largest_u);
  printf("design loop: max |e| after 2 s %.3g rad on the true motor (nominal acceleration), max |u| %.3g A\n",
         worst_error, largest_u);
}
