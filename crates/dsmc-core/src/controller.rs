//! The controller a firmware loop calls once per sample, and the bumpless changes a controller that
//! runs for days needs: a new reference or set point, new gains, a start from the actuator's output.

use crate::clock::Clock;
use crate::control_law::{ControlLaw, Instant, States};
use crate::error::{Error, positive};
use crate::estimator::Estimator;
use crate::law::{Measurement, Output, evaluate, initial_errors};
use crate::{Config, Gains, Model, Real, ReferenceValues, TerminalFunction};

/// The controller's integrated states.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State<R> {
    /// The control u, the integral of u'.
    pub u: R,
    /// The integral of s in sigma (eq. 11), since the last fit.
    pub integral_s: R,
    /// The switching gain chi^ (eq. 22), or the fixed chi.
    pub chi_hat: R,
}

/// What the actuator did with the control the controller asked for at its previous step, over the
/// interval that just ended (see [`Controller::step_actuated`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Actuation<R> {
    /// It applied the controller's own u.
    #[default]
    Commanded,
    /// It applied this u instead: a downstream limiter, a safety override, a manual mode, a motor
    /// driver's current limit.
    Applied(R),
    /// It held u at a limit the controller is not told of (the cheap form of `Applied`, for an
    /// actuator that reports only a saturation flag): the controller treats its present u as an
    /// output limit, |u| <= |u now|.
    Saturated,
}

/// The terminal function fitted at the first step (or at the first step after a bumpless change),
/// and the time elapsed since.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit<R> {
    /// l(t), fitted to e, e', e'' at the step that made it (Assumption 1, eq. 7).
    pub terminal: TerminalFunction<R>,
    /// Time since that step, from the dt of each step, held at T.
    pub clock: Clock<R>,
}

/// The adaptive PID dynamic sliding mode controller (Theorem 2; Theorem 1 with a fixed chi).
///
/// The controller has no notion of absolute time: it counts the time since its terminal function
/// was fitted from the dt it is given. Size: 35 `R`s and a few tags (148 bytes in f32): the
/// [`Config`], three states, the terminal function's seven coefficients and its clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller<R> {
    pub(crate) config: Config<R>,
    pub(crate) state: State<R>,
    /// `None` until the next step fits the terminal function.
    pub(crate) fit: Option<Fit<R>>,
}

impl<R: Real> Controller<R> {
    /// A controller with validated parameters, in its initial state. In a `const` or `static`:
    /// `Controller::<f32>::const_new`.
    pub fn new(config: Config<R>) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self { config, state: config.initial_state(), fit: None })
    }

    /// A controller in a given state, such as one saved from [`Controller::config`],
    /// [`Controller::state`] and [`Controller::fit`] (across a reboot, or a process boundary).
    /// Errors: an invalid `config`, a non-finite state, u past the output limit, chi^ outside its
    /// bound (or not the fixed chi), or a fit whose terminal time is not the configuration's or
    /// whose clock is past it. Cost: one [`Config::validate`] and a few comparisons.
    pub fn from_parts(config: Config<R>, state: State<R>, fit: Option<Fit<R>>) -> Result<Self, Error> {
        config.validate()?;
        let state = config.checked_state(state)?;
        if let Some(fit) = fit {
            check_fit(&[fit.terminal], fit.clock, core::iter::once(config.terminal_time))?;
        }
        Ok(Self { config, state, fit })
    }

    /// The parameters.
    pub fn config(&self) -> &Config<R> {
        &self.config
    }

    /// The integrated states u, int(s), chi^.
    pub fn state(&self) -> State<R> {
        self.state
    }

    /// The terminal function and the time since it was fitted; `None` until the next step fits it.
    pub fn fit(&self) -> Option<Fit<R>> {
        self.fit
    }

    /// Back to the initial state (u = u0, chi^ = chi^(0)); the next step fits a new terminal
    /// function. Under load this drops u to u0: [`Controller::start_from`] keeps the actuator where it is.
    pub fn reset(&mut self) {
        self.state = self.config.initial_state();
        self.fit = None;
    }

    /// A bumpless start from the actuator's present output `u`: the initial state with u in place
    /// of u0, and the next step fits the terminal function (so that s = sigma = 0 there and u goes
    /// on from `u`). Errors, leaving the controller as it was: `u` not finite, outside u0's range
    /// [-1e9, 1e9], or past the output limit.
    pub fn start_from(&mut self, u: R) -> Result<(), Error> {
        self.state = self.config.bumpless_start(u)?;
        self.fit = None;
        Ok(())
    }

    /// A bumpless change of reference or set point: the next step fits a new terminal function to
    /// the errors it measures (the paper's Assumption 1, applied at the change instead of only at
    /// t = 0), so that s, s' and sigma restart at 0 there, int(s) restarts at 0, and u and chi^ go
    /// on as they were. Call it at the sample where the reference jumps. Cost: none until that step.
    pub fn retarget(&mut self) {
        self.fit = None;
    }

    /// A bumpless change of gains or settings while running: `config` replaces the present one, u
    /// and chi^ are kept (u clamped to a new output limit, chi^ projected onto a new bound, or set to
    /// a new fixed chi), and the next step fits a new terminal function as [`Controller::retarget`]
    /// does. An invalid `config` is an error and changes nothing.
    pub fn set_config(&mut self, config: Config<R>) -> Result<(), Error> {
        config.validate()?;
        self.state = config.carried_over(&self.state);
        self.config = config;
        self.fit = None;
        Ok(())
    }

    /// A continuous change of gains while running, as a gain schedule makes it every sample
    /// ([`crate::Schedule`]): `gains` replace the present ones, and u, int(s), chi^ and the
    /// terminal function all go on. s and sigma then move by the change of g1, g2 and kp, ki, kd
    /// times their present arguments, so gains that move continuously keep them continuous; u,
    /// the integral of u', never jumps. For a change that should restart s and sigma at 0, use
    /// [`Controller::set_config`]. Invalid `gains` are an error and change nothing.
    /// Cost: one [`Gains::validate`].
    pub fn set_gains(&mut self, gains: Gains<R>) -> Result<(), Error> {
        gains.validate()?;
        self.config.gains = gains;
        Ok(())
    }

    /// One sample: evaluates the law at the current state, then integrates u, int(s) and chi^ over
    /// `dt` (explicit Euler, clamping u to the output limit), advances the controller's clock by
    /// `dt`, and returns the law's outputs with `u` = u(t + dt), the control to hold until the
    /// next call.
    ///
    /// The first call (and the first after [`Controller::reset`], [`Controller::retarget`],
    /// [`Controller::set_config`] or [`Controller::start_from`]) fits the terminal function to e,
    /// e', e'' at `m` (Assumption 1), so that s = s' = sigma = 0 there. `reference` and `model` are
    /// evaluated by the caller at its own clock: a Model (f, b and partials at this x) is all
    /// the controller needs of the plant. On any error the controller is left exactly as it was.
    /// Cost: one [`evaluate`] and about 15 flops (plus one terminal-function fit, ~20 flops, after a change).
    ///
    /// With [`crate::Discretization::Implicit`] the switching term is solved for the sample (see
    /// [`crate::Switching::implicit`]); with a rate limit, |u(t + dt) - u(t)| <= rate_limit dt.
    pub fn step(
        &mut self,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
        dt: R,
    ) -> Result<Output<R>, Error> {
        self.step_as(m, reference, model, dt, Actuation::Commanded)
    }

    /// [`Controller::step`] for a caller that needs only the control: the same computation, the
    /// same u(t + dt) (returned), the same new state and the same errors, without the 20-field
    /// [`Output`] (a firmware's timer interrupt that writes u to its actuator). Cost: as
    /// [`Controller::step`] less handing the output back (the law still computes every output:
    /// its finite check reads them all).
    pub fn step_u(
        &mut self,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
        dt: R,
    ) -> Result<R, Error> {
        self.step_as(m, reference, model, dt, Actuation::Commanded).map(|out| out.u)
    }

    /// [`Controller::step`] told what the actuator did with the u of the previous step.
    ///
    /// - [`Actuation::Applied`]: the controller continues from the applied u (clamped to its output
    ///   limit): u is reset to it before the law is evaluated, which is back-calculation of u with a
    ///   tracking time constant of one sample. int(s) and chi^ are conditionally integrated: held
    ///   (as at the output limit, [`Output::saturated`] set) while the applied u lies short of the
    ///   controller's own in the direction the law pushes u, (u_own - u_applied) u' > 0, and
    ///   integrated again at the first sample the actuator follows. Conditional integration, not
    ///   back-calculation, because it is the rule the output and rate limits already apply to the
    ///   same two states, and it has no tracking gain to tune: back-calculation would need a time
    ///   constant for int(s) and one for chi^, whose right values depend on ki and psi. While the
    ///   limit lasts, u itself steps one sample's u' dt past the applied value, so the condition
    ///   keeps holding; after it, nothing has wound up, and the loop recovers as from a bumpless
    ///   start. A quantizer's rounding is not a limit: pass the unquantized value, or
    ///   [`Actuation::Commanded`].
    /// - [`Actuation::Saturated`]: as an output limit at |u now|: u', int(s) and chi^ held while the
    ///   law pushes |u| further, free as soon as it pulls u back.
    ///
    /// Errors: as [`Controller::step`], or a non-finite applied u; on any error the controller is
    /// left as it was. Cost: as [`Controller::step`] and a few comparisons.
    pub fn step_actuated(
        &mut self,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
        dt: R,
        actuation: Actuation<R>,
    ) -> Result<Output<R>, Error> {
        self.step_as(m, reference, model, dt, actuation)
    }

    /// The body of [`Controller::step_actuated`], inlined into each entry point so that
    /// [`Controller::step`] meets [`Actuation::Commanded`] as a constant: the plain step carries
    /// no branch of the other two.
    #[inline(always)]
    fn step_as(
        &mut self,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
        dt: R,
        actuation: Actuation<R>,
    ) -> Result<Output<R>, Error> {
        positive(dt, "dt")?;
        let own = self.state.u;
        let start = match actuation {
            Actuation::Applied(applied) => {
                crate::error::finite(applied, "applied u")?;
                State { u: self.config.clamp(applied), ..self.state }
            }
            Actuation::Commanded | Actuation::Saturated => self.state,
        };
        // The usual case keeps its terminal function and moves only its clock; the first step after
        // a start or a change fits a new one (committed only if the step succeeds).
        let (fit, state) = self.fitted(start, m, reference, model)?;
        let l = fit.terminal.eval(fit.clock.tau());
        let mut out = evaluate(&self.config, l, &state, m, reference, model, Some(dt))?;
        let held = match actuation {
            Actuation::Commanded => false,
            Actuation::Applied(_) => (own - state.u) * out.u_dot > R::zero(),
            Actuation::Saturated => own * out.u_dot > R::zero(),
        };
        if held {
            out.saturated = true;
            out.chi_hat_dot = R::zero();
            if actuation == Actuation::Saturated {
                out.u_dot = R::zero();
            }
        }
        let next = self.config.advance(&state, &out, dt)?;
        self.state = next;
        self.fit = Some(Fit { clock: fit.clock.advanced(dt, self.config.terminal_time), ..fit });
        out.u = next.u;
        Ok(out)
    }

    /// One sample from a position `x1` alone, x2 and x2' from `estimator` (position-only control):
    /// `model` is the model at (x1, `estimator.velocity()`), evaluated by the caller before the
    /// call. Steps as [`Controller::step`] on [`Estimator::measurement`], then feeds the estimator
    /// the sample, with the new u for the observer. On any error neither changes.
    /// Cost: one step and one estimator update.
    pub fn step_estimated(
        &mut self,
        estimator: &mut Estimator<R>,
        x1: R,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
        dt: R,
    ) -> Result<Output<R>, Error> {
        crate::estimator::step_with(self, estimator, x1, reference, model, dt)
    }

    /// The continuous-time law for an ODE solver: the outputs and the rates (u', int(s)' = s,
    /// chi^') of the states `states`, `elapsed` seconds after the present state (the terminal
    /// function is evaluated at tau + `elapsed`, tau its clock now), which is what
    /// [`crate::simulate`] integrates by RK4 in continuous mode. `states` are first projected into
    /// their admissible set (u clamped to the output limit, chi^ onto its bound), as continuous
    /// simulate projects them after each step; the output limit's anti-windup holds u', s and chi^'
    /// at 0 while u pushes past it. The terminal function must be fitted first
    /// ([`ControlLaw::begin`] or a step). Errors: not fitted ([`Error::NotStarted`]), `elapsed`
    /// negative or not finite, a non-finite state, or an error of [`evaluate`].
    /// Cost: one [`evaluate`].
    pub fn continuous_rates(
        &self,
        states: &State<R>,
        elapsed: R,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<(Output<R>, States<R>), Error> {
        crate::error::non_negative(elapsed, "elapsed")?;
        crate::error::finite(states.u, "u")?;
        crate::error::finite(states.integral_s, "integral_s")?;
        crate::error::finite(states.chi_hat, "chi_hat")?;
        let projected = self.project(to_array(states));
        ControlLaw::rates(self, &projected, Instant { elapsed, segment_start: elapsed }, m, reference, model)
    }

    /// The fit and the state a step at `m` starts from `state`: the present fit, or a new one with
    /// int(s) restarting at 0 when the next step is to fit. Inlined into the step on a host, where that
    /// takes the copies of the fit and the state out of the sampled loop (about 30 instructions
    /// a sample on x86-64); left to the compiler on bare metal, where inlining it made the
    /// Cortex-M4F step 53 instructions longer when first tried, and is a wash since the step
    /// calls no `fminf` (step 604 -> 605, `step_u` 532 -> 541, with `applied` 663 -> 658:
    /// `examples/cortex-m`).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn fitted(
        &self,
        state: State<R>,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<(Fit<R>, State<R>), Error> {
        if let Some(fit) = self.fit {
            return Ok((fit, state));
        }
        let [e0, e1, e2] = initial_errors(state.u, m, reference, model)?;
        let terminal = TerminalFunction::new(e0, e1, e2, self.config.terminal_time);
        Ok((Fit { terminal, clock: Clock::zero() }, State { integral_s: R::zero(), ..state }))
    }
}

/// Checks a saved fit: every terminal function of its terminal time (`terminal_times`, one per
/// channel), and the clock, held at the largest, not past it.
pub(crate) fn check_fit<R: Real>(
    terminal: &[TerminalFunction<R>],
    clock: Clock<R>,
    terminal_times: impl Iterator<Item = R>,
) -> Result<(), Error> {
    let mut longest = R::zero();
    for (l, t) in terminal.iter().zip(terminal_times) {
        if l.terminal_time() != t {
            return Err(Error::OutOfRange {
                name: "fit",
                range: "terminal functions of the configuration's T",
            });
        }
        longest = longest.max(t);
    }
    if clock.tau() > longest {
        return Err(Error::OutOfRange { name: "fit", range: "a clock at most the terminal time" });
    }
    Ok(())
}

/// [`State`] as the simulator's state array (u, int(s), chi^) and back.
fn to_array<R: Real>(s: &State<R>) -> States<R> {
    [s.u, s.integral_s, s.chi_hat]
}

fn from_array<R: Real>(s: &States<R>) -> State<R> {
    State { u: s[0], integral_s: s[1], chi_hat: s[2] }
}

impl<R: Real> ControlLaw<R> for Controller<R> {
    fn held(&self) -> R {
        self.state.u
    }

    fn step(
        &mut self,
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
        dt: R,
    ) -> Result<Output<R>, Error> {
        Controller::step(self, m, r, model, dt)
    }

    /// Inlined into the simulator's sampled loop on a host. Left to LLVM (`#[inline]` too), it is
    /// inlined where one loop is its only caller (the standalone study) and called where many
    /// share the instantiation (the Python extension), the call handing the 20-field `Output`
    /// back through memory: 117 instructions a sample of the extension's sampled study on x86-64
    /// (1,684 -> 1,567); the standalone loop, inlined either way, gets 12 more (1,490 -> 1,502).
    /// Bare metal keeps the compiler's choice (see [`evaluate`]).
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn step_actuated(
        &mut self,
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
        dt: R,
        actuation: Actuation<R>,
    ) -> Result<Output<R>, Error> {
        Controller::step_actuated(self, m, r, model, dt, actuation)
    }

    fn begin(&mut self, m: &Measurement<R>, r: &ReferenceValues<R>, model: &Model<R>) -> Result<(), Error> {
        let (fit, state) = self.fitted(self.state, m, r, model)?;
        (self.fit, self.state) = (Some(fit), state);
        Ok(())
    }

    fn states(&self) -> States<R> {
        to_array(&self.state)
    }

    fn control(
        &self,
        states: &States<R>,
        _: &Measurement<R>,
        _: &ReferenceValues<R>,
        _: &Model<R>,
    ) -> Result<R, Error> {
        Ok(self.config.clamp(states[0]))
    }

    fn rates(
        &self,
        states: &States<R>,
        at: Instant<R>,
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<(Output<R>, States<R>), Error> {
        let fit = self.fit.ok_or(Error::NotStarted)?;
        let tau = fit.clock.tau();
        let l = fit.terminal.eval_in(tau + at.elapsed, tau + at.segment_start);
        let out = evaluate(&self.config, l, &from_array(states), m, r, model, None)?;
        Ok((out, out.state_rates()))
    }

    /// T - tau, the end of the terminal function, while it lies after `after`.
    fn breakpoint(&self, after: R) -> Option<R> {
        let fit = self.fit?;
        let end = fit.terminal.terminal_time() - fit.clock.tau();
        (end > after).then_some(end)
    }

    fn project(&self, states: States<R>) -> States<R> {
        [self.config.clamp(states[0]), states[1], self.config.project_chi_hat(states[2])]
    }

    fn finish(&mut self, states: States<R>, elapsed: R) {
        self.state = from_array(&states);
        if let Some(fit) = &mut self.fit {
            fit.clock = fit.clock.advanced(elapsed, self.config.terminal_time);
        }
    }
}
