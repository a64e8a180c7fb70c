//! The controller a firmware loop calls once per sample.

use crate::control_law::{ControlLaw, States};
use crate::error::{Error, positive};
use crate::law::{Measurement, Output, evaluate, initial_errors};
use crate::{Config, Model, Real, ReferenceValues, TerminalFunction};

/// The controller's integrated states.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State<R> {
    /// The control u, the integral of u'.
    pub u: R,
    /// The integral of s in sigma (eq. 11).
    pub integral_s: R,
    /// The switching gain chi^ (eq. 22), or the fixed chi.
    pub chi_hat: R,
}

/// The terminal function and the time it was fixed at (the first step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start<R> {
    /// Time of the first step: l is evaluated at t - t0.
    pub t0: R,
    /// l(t) fixed from e(t0), e'(t0), e''(t0).
    pub terminal: TerminalFunction<R>,
}

/// The adaptive PID dynamic sliding mode controller (Theorem 2; Theorem 1 with a fixed chi).
///
/// Size: 33 `R`s and a few tags (132 bytes in f32): the [`Config`], three states, the start time and
/// the terminal function's seven coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller<R> {
    config: Config<R>,
    state: State<R>,
    start: Option<Start<R>>,
}

impl<R: Real> Controller<R> {
    /// A controller with validated parameters, in its initial state.
    pub fn new(config: Config<R>) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self { config, state: config.initial_state(), start: None })
    }

    /// The parameters.
    pub fn config(&self) -> &Config<R> {
        &self.config
    }

    /// The integrated states u, int(s), chi^.
    pub fn state(&self) -> State<R> {
        self.state
    }

    /// The terminal function and its start time, once the first step has fixed them.
    pub fn start(&self) -> Option<Start<R>> {
        self.start
    }

    /// Back to the initial state; the next step fixes a new terminal function.
    pub fn reset(&mut self) {
        self.state = self.config.initial_state();
        self.start = None;
    }

    /// One sample: evaluates the law at the current state, then integrates u, int(s) and chi^ over
    /// `dt` (explicit Euler, clamping u to the output limit) and returns the law's outputs with
    /// `u` = u(t + dt), the control to hold until the next call.
    ///
    /// The first call fixes the terminal function from e, e', e'' at `m.t` (Assumption 1), so that
    /// s = s' = sigma = 0 there. On any error the controller is left exactly as it was.
    /// Cost: one [`evaluate`] and a few flops (plus one terminal-function fit on the first call).
    pub fn step(
        &mut self,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
        dt: R,
    ) -> Result<Output<R>, Error> {
        positive(dt, "dt")?;
        let start = match self.start {
            Some(start) => start,
            None => self.start_at(m, reference, model)?,
        };
        let mut out = self.evaluate(&start, &self.state, m, reference, model)?;
        let next = self.config.advance(&self.state, &out, dt)?;
        self.state = next;
        self.start = Some(start);
        out.u = next.u;
        Ok(out)
    }

    /// The terminal function the first step at `m` would fix.
    fn start_at(
        &self,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<Start<R>, Error> {
        let [e0, e1, e2] = initial_errors(self.state.u, m, reference, model)?;
        Ok(Start { t0: m.t, terminal: TerminalFunction::new(e0, e1, e2, self.config.terminal_time) })
    }

    /// The law at an arbitrary state, once started.
    fn evaluate(
        &self,
        start: &Start<R>,
        state: &State<R>,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<Output<R>, Error> {
        let tau = m.t - start.t0;
        if tau < R::zero() {
            return Err(Error::TimeBeforeStart);
        }
        evaluate(&self.config, &start.terminal, tau, state, m, reference, model)
    }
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

    fn begin(&mut self, m: &Measurement<R>, r: &ReferenceValues<R>, model: &Model<R>) -> Result<(), Error> {
        if self.start.is_none() {
            self.start = Some(self.start_at(m, r, model)?);
        }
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
        m: &Measurement<R>,
        r: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<(Output<R>, States<R>), Error> {
        let start = self.start.ok_or(Error::NotStarted)?;
        let out = self.evaluate(&start, &from_array(states), m, r, model)?;
        Ok((out, out.state_rates()))
    }

    fn project(&self, states: States<R>) -> States<R> {
        [self.config.clamp(states[0]), states[1], self.config.project_chi_hat(states[2])]
    }

    fn set_states(&mut self, states: States<R>) {
        self.state = from_array(&states);
    }
}
