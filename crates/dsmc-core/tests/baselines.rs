//! The baselines on the paper's pendulum, through the same simulator as the paper's controller.

mod common;

use common::SAMPLED;
use dsmc_core::baselines::{Pid, PidGains, Smc, SmcGains, SuperTwisting, SuperTwistingGains};
use dsmc_core::{
    AccelerationSource, ControlLaw, Error, InvertedPendulum, Measurement, Mode, Model, ReferenceValues,
    Sample, SimConfig, Sine, Switching, simulate,
};

fn run<C: ControlLaw<f64>>(mut c: C, mode: Mode) -> Vec<Sample<f64>> {
    let sim = SimConfig::over(10.0, 1e-3, mode, AccelerationSource::Nominal).unwrap();
    let mut out = Vec::new();
    simulate(&mut c, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |s| out.push(*s))
        .unwrap();
    out
}

fn max_after(run: &[Sample<f64>], t0: f64, f: impl Fn(&Sample<f64>) -> f64) -> f64 {
    run.iter().filter(|p| p.t >= t0).map(f).fold(0.0, f64::max)
}

fn total_variation(run: &[Sample<f64>]) -> f64 {
    run.windows(2).map(|w| (w[1].output.u - w[0].output.u).abs()).sum()
}

/// max |d| along a run: 0.3 |cos x1| + 0.2 |cos pi t| + 0.1 |sin 1.5 t| |u|, bounded crudely by its terms.
fn disturbance_bound(run: &[Sample<f64>]) -> f64 {
    0.5 + 0.1 * max_after(run, 0.0, |p| p.output.u.abs())
}

#[test]
fn conventional_smc_holds_s_within_one_sample_of_switching() {
    // Sampled at dt, s' = -k sgn(s) + d overshoots zero by at most (k + max|d|) dt per sample, and
    // e follows s through e' = -c e + s, so |e| <= max|s| / c once the transient has gone.
    let g = SmcGains::paper_like(Switching::Sign);
    let r = run(Smc::new(g, None).unwrap(), SAMPLED);
    let s_bound = (g.k + disturbance_bound(&r)) * 1e-3;
    let s_max = max_after(&r, 3.0, |p| p.output.s.abs());
    assert!(s_max <= s_bound, "|s| {s_max} > {s_bound}");
    assert!(max_after(&r, 5.0, |p| p.output.e.abs()) <= s_bound / g.c);
    assert!(total_variation(&r) > 1e3, "u chatters: the switching acts on u itself");
}

#[test]
fn boundary_layer_smc_stays_in_its_layer_without_chattering() {
    // Inside the layer s' = -(k / phi) s + d, so |s| <= phi max|d| / k, and |e| <= that / c.
    let phi = 0.05;
    let g = SmcGains::paper_like(Switching::Saturation { phi });
    for mode in [SAMPLED, Mode::Continuous] {
        let r = run(Smc::new(g, None).unwrap(), mode);
        let s_bound = phi * disturbance_bound(&r) / g.k;
        let s_max = max_after(&r, 3.0, |p| p.output.s.abs());
        assert!(s_max <= s_bound, "{mode:?}: |s| {s_max} > {s_bound}");
        assert!(max_after(&r, 5.0, |p| p.output.e.abs()) <= s_bound / g.c);
        assert!(total_variation(&r) < 100.0, "{mode:?}: no chattering, TV(u) {}", total_variation(&r));
    }
}

#[test]
fn super_twisting_reaches_second_order_sliding_accuracy() {
    // Sampled super-twisting keeps |s| = O(dt^2) (Levant 2003): halving dt must divide max |s| by
    // about 4 (more than 3 allows for the constant's own variation), where a first-order sliding mode
    // would only halve it.
    let g = SuperTwistingGains::paper_like();
    let r = run(SuperTwisting::new(g, None).unwrap(), SAMPLED);
    let s_max = max_after(&r, 3.0, |p| p.output.s.abs());
    let sim = SimConfig::over(10.0, 5e-4, SAMPLED, AccelerationSource::Nominal).unwrap();
    let mut fine = 0.0f64;
    let mut c = SuperTwisting::new(g, None).unwrap();
    simulate(&mut c, &InvertedPendulum::paper(), &Sine::paper(), [0.5, -1.0], &sim, |p| {
        if p.t >= 3.0 {
            fine = fine.max(p.output.s.abs());
        }
    })
    .unwrap();
    assert!(s_max / fine > 3.0, "|s| {s_max} at dt 1 ms, {fine} at 0.5 ms");
    assert!(total_variation(&r) < 100.0, "u is continuous: TV(u) {}", total_variation(&r));
    let cont = run(SuperTwisting::new(g, None).unwrap(), Mode::Continuous);
    assert!(max_after(&cont, 5.0, |p| p.output.e.abs()) < 1e-3);
}

#[test]
fn pid_respects_its_limit_and_stops_integrating_while_saturated() {
    use dsmc_core::{Measurement, Plant, Reference};
    let plant = InvertedPendulum::paper();
    let mut pid = Pid::new(PidGains::paper_like(), Some(8.0)).unwrap();
    let step = |pid: &mut Pid<f64>, x1: f64| {
        let m = Measurement { x1, x2: 0.0, acceleration: None };
        pid.step(&m, &0.0.at(0.0), &plant.model(0.0, x1, 0.0), 1e-3).unwrap()
    };
    // e = 0.5: raw u = -31 N, held at -8 N; integrating e > 0 would push u further down: frozen.
    let out = step(&mut pid, 0.5);
    assert!(out.saturated && out.u == -8.0);
    assert_eq!(pid.states()[0], 0.0, "no windup while saturated and pushing");
    // e = 0.05: raw u = -3.1 N, inside the limit: the integrator runs again.
    assert!(!step(&mut pid, 0.05).saturated);
    assert!((pid.states()[0] - 0.05e-3).abs() < 1e-15);

    let r = run(Pid::new(PidGains::paper_like(), Some(8.0)).unwrap(), SAMPLED);
    assert!(max_after(&r, 0.0, |p| p.output.u.abs()) <= 8.0);
    assert!(r.iter().any(|p| p.output.saturated), "the 8 N limit is reached (unlimited |u| peaks at 15.6 N)");
    // Linear, so it rejects d only partly: e follows d through the closed loop's sensitivity.
    assert!(max_after(&r, 3.0, |p| p.output.e.abs()) < 0.1, "the PID tracks, if loosely");
}

/// An error e = x1 - x1d that overflows while u stays finite (x1 and x1d near the largest double
/// with opposite signs; u bounded by sgn(s) or an output limit) is refused with the error the
/// paper's controller gives, and leaves the controller as it was.
#[test]
fn an_overflowing_error_is_refused_and_leaves_the_baseline_unchanged() {
    fn refused<C: ControlLaw<f64> + PartialEq + std::fmt::Debug + Copy>(mut c: C) {
        let m = Measurement { x1: 1.5e308, x2: 0.0, acceleration: None };
        let r = ReferenceValues { r: -1.5e308, ..ReferenceValues::default() };
        let model = Model { b: 1.0, ..Model::default() };
        let before = c;
        assert_eq!(c.step(&m, &r, &model, 1e-3), Err(Error::Overflow("the law's outputs")));
        assert_eq!(c, before);
    }
    refused(Smc::new(SmcGains::paper_like(Switching::Sign), None).unwrap());
    refused(Smc::new(SmcGains::paper_like(Switching::Saturation { phi: 0.05 }), None).unwrap());
    refused(SuperTwisting::new(SuperTwistingGains::paper_like(), Some(10.0)).unwrap());
    refused(Pid::new(PidGains::paper_like(), Some(10.0)).unwrap());
}
