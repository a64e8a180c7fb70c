//! The N-channel controller a firmware loop calls once per sample.

use super::law::{MultiMeasurement, check_inputs, evaluate};
use crate::error::{Error, positive};
use crate::plant::MultiModel;
use crate::real::all_finite;
use crate::{Config, Output, Real, ReferenceValues, State, TerminalFunction};

/// Per-channel parameters: gains, switching, adaptation, T, u0 and output limit of each channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiConfig<R, const N: usize> {
    /// Channel i's parameters; its `min_input_gain` bounds the pivots of B (the largest one applies).
    pub channels: [Config<R>; N],
}

impl<R: Real, const N: usize> MultiConfig<R, N> {
    /// The same parameters for every channel.
    pub fn shared(config: Config<R>) -> Self {
        Self { channels: [config; N] }
    }

    /// Checks every channel's bounds (see [`Config::validate`]).
    pub fn validate(&self) -> Result<(), Error> {
        self.channels.iter().try_for_each(Config::validate)
    }
}

/// The terminal functions and the time they were fixed at (the first step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiStart<R, const N: usize> {
    /// Time of the first step.
    pub t0: R,
    /// l_i(t), fixed from channel i's e, e', e'' at t0.
    pub terminal: [TerminalFunction<R>; N],
}

/// The adaptive PID dynamic sliding mode controller for N coupled channels.
///
/// Size: N [`Config`]s and N times the scalar controller's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiController<R, const N: usize> {
    config: MultiConfig<R, N>,
    states: [State<R>; N],
    start: Option<MultiStart<R, N>>,
}

impl<R: Real, const N: usize> MultiController<R, N> {
    /// A controller with validated parameters, in its initial state.
    pub fn new(config: MultiConfig<R, N>) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self { config, states: config.channels.map(|c| c.initial_state()), start: None })
    }

    /// The parameters.
    pub fn config(&self) -> &MultiConfig<R, N> {
        &self.config
    }

    /// Each channel's integrated states u, int(s), chi^.
    pub fn states(&self) -> [State<R>; N] {
        self.states
    }

    /// The terminal functions and their start time, once the first step has fixed them.
    pub fn start(&self) -> Option<MultiStart<R, N>> {
        self.start
    }

    /// Back to the initial state; the next step fixes new terminal functions.
    pub fn reset(&mut self) {
        self.states = self.config.channels.map(|c| c.initial_state());
        self.start = None;
    }

    /// One sample, as [`crate::Controller::step`] for each channel, with one solve with B: returns
    /// each channel's outputs, `u` being u_i(t + dt). On any error nothing changes.
    pub fn step(
        &mut self,
        m: &MultiMeasurement<R, N>,
        reference: &[ReferenceValues<R>; N],
        model: &MultiModel<R, N>,
        dt: R,
    ) -> Result<[Output<R>; N], Error> {
        positive(dt, "dt")?;
        let start = match self.start {
            Some(start) => start,
            None => self.start_at(m, reference, model)?,
        };
        let mut outputs = self.evaluate(&start, &self.states, m, reference, model)?;
        let mut next = self.states;
        for i in 0..N {
            next[i] = self.config.channels[i].advance(&self.states[i], &outputs[i], dt)?;
            outputs[i].u = next[i].u;
        }
        self.states = next;
        self.start = Some(start);
        Ok(outputs)
    }

    /// The terminal functions the first step at `m` would fix.
    pub(crate) fn start_at(
        &self,
        m: &MultiMeasurement<R, N>,
        reference: &[ReferenceValues<R>; N],
        model: &MultiModel<R, N>,
    ) -> Result<MultiStart<R, N>, Error> {
        check_inputs(m, reference, model)?;
        // e'' at t0 needs the acceleration: measured, or nominal f + B u0.
        let u0 = nalgebra::SVector::<R, N>::from_fn(|i, _| self.states[i].u);
        let acceleration = m.acceleration.unwrap_or(model.f + model.b * u0);
        let errors: [[R; 3]; N] = core::array::from_fn(|i| {
            let r = &reference[i];
            [m.x1[i] - r.r, m.x2[i] - r.r1, acceleration[i] - r.r2]
        });
        if !errors.iter().all(|e| all_finite(*e)) {
            return Err(Error::Overflow("initial error"));
        }
        let terminal = core::array::from_fn(|i| {
            let [e0, e1, e2] = errors[i];
            TerminalFunction::new(e0, e1, e2, self.config.channels[i].terminal_time)
        });
        Ok(MultiStart { t0: m.t, terminal })
    }

    /// The law at arbitrary states, once started.
    pub(crate) fn evaluate(
        &self,
        start: &MultiStart<R, N>,
        states: &[State<R>; N],
        m: &MultiMeasurement<R, N>,
        reference: &[ReferenceValues<R>; N],
        model: &MultiModel<R, N>,
    ) -> Result<[Output<R>; N], Error> {
        let tau = m.t - start.t0;
        if tau < R::zero() {
            return Err(Error::TimeBeforeStart);
        }
        evaluate(&self.config, &start.terminal, tau, states, m, reference, model)
    }

    /// Stores integrated states and the start (after a continuous simulation).
    pub(crate) fn commit(&mut self, states: [State<R>; N], start: MultiStart<R, N>) {
        self.states = states;
        self.start = Some(start);
    }
}
