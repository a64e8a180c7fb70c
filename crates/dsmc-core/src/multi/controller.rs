//! The N-channel controller a firmware loop calls once per sample.

use super::law::{MultiMeasurement, check_inputs, evaluate};
use crate::clock::Clock;
use crate::error::{Error, positive};
use crate::plant::MultiModel;
use crate::real::all_finite;
use crate::{Config, Output, Real, ReferenceValues, State, TerminalFunction, TerminalValues};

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

/// The terminal functions fitted at the first step (or the first after a bumpless change), and the
/// time elapsed since.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiFit<R, const N: usize> {
    /// l_i(t), fitted to channel i's e, e', e'' at that step.
    pub terminal: [TerminalFunction<R>; N],
    /// Time since that step, from the dt of each step, held at the largest T.
    pub clock: Clock<R>,
}

impl<R: Real, const N: usize> MultiFit<R, N> {
    /// Each channel's terminal values `elapsed` after the clock, seen from a segment that starts
    /// `segment_start` after it (see [`TerminalFunction::eval_in`]).
    pub(crate) fn values(&self, elapsed: R, segment_start: R) -> [TerminalValues<R>; N] {
        let tau = self.clock.tau();
        self.terminal.map(|l| l.eval_in(tau + elapsed, tau + segment_start))
    }

    /// The first end T_i - tau of a terminal function after `after`.
    pub(crate) fn breakpoint(&self, after: R) -> Option<R> {
        let tau = self.clock.tau();
        self.terminal
            .iter()
            .map(|l| l.terminal_time() - tau)
            .filter(|&end| end > after)
            .reduce(|a, b| a.min(b))
    }
}

/// The adaptive PID dynamic sliding mode controller for N coupled channels.
///
/// Size: N [`Config`]s and N times the scalar controller's state and terminal function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiController<R, const N: usize> {
    config: MultiConfig<R, N>,
    states: [State<R>; N],
    fit: Option<MultiFit<R, N>>,
}

impl<R: Real, const N: usize> MultiController<R, N> {
    /// A controller with validated parameters, in its initial state.
    pub fn new(config: MultiConfig<R, N>) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self { config, states: config.channels.map(|c| c.initial_state()), fit: None })
    }

    /// A controller in a given state, such as one saved from [`MultiController::config`],
    /// [`MultiController::states`] and [`MultiController::fit`] (across a reboot, or a process
    /// boundary). Errors: as [`crate::Controller::from_parts`] for each channel, the clock checked
    /// against the largest T (where it stops). Cost: N [`Config::validate`] and a few comparisons each.
    pub fn from_parts(
        config: MultiConfig<R, N>,
        states: [State<R>; N],
        fit: Option<MultiFit<R, N>>,
    ) -> Result<Self, Error> {
        config.validate()?;
        let mut checked = states;
        for (state, channel) in checked.iter_mut().zip(&config.channels) {
            *state = channel.checked_state(*state)?;
        }
        if let Some(fit) = fit {
            crate::controller::check_fit(
                &fit.terminal,
                fit.clock,
                config.channels.iter().map(|c| c.terminal_time),
            )?;
        }
        Ok(Self { config, states: checked, fit })
    }

    /// The parameters.
    pub fn config(&self) -> &MultiConfig<R, N> {
        &self.config
    }

    /// Each channel's integrated states u, int(s), chi^.
    pub fn states(&self) -> [State<R>; N] {
        self.states
    }

    /// The terminal functions and the time since they were fitted; `None` until the next step.
    pub fn fit(&self) -> Option<MultiFit<R, N>> {
        self.fit
    }

    /// Back to the initial state; the next step fits new terminal functions.
    pub fn reset(&mut self) {
        self.states = self.config.channels.map(|c| c.initial_state());
        self.fit = None;
    }

    /// A bumpless start from the actuators' present outputs `u`, as [`crate::Controller::start_from`].
    pub fn start_from(&mut self, u: [R; N]) -> Result<(), Error> {
        let mut states = self.states;
        for i in 0..N {
            states[i] = self.config.channels[i].started_from(u[i])?;
        }
        self.states = states;
        self.fit = None;
        Ok(())
    }

    /// A bumpless change of reference: the next step fits new terminal functions to every channel,
    /// as [`crate::Controller::retarget`].
    pub fn retarget(&mut self) {
        self.fit = None;
    }

    /// A bumpless change of every channel's parameters while running, as
    /// [`crate::Controller::set_config`]. An invalid `config` is an error and changes nothing.
    pub fn set_config(&mut self, config: MultiConfig<R, N>) -> Result<(), Error> {
        config.validate()?;
        self.states = core::array::from_fn(|i| config.channels[i].carried_over(&self.states[i]));
        self.config = config;
        self.fit = None;
        Ok(())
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
        let (fit, states) = self.fitted(m, reference, model)?;
        let l = fit.values(R::zero(), R::zero());
        let mut outputs = evaluate(&self.config, &l, &states, m, reference, model, Some(dt))?;
        let mut next = states;
        for i in 0..N {
            next[i] = self.config.channels[i].advance(&states[i], &outputs[i], dt)?;
            outputs[i].u = next[i].u;
        }
        self.states = next;
        self.fit = Some(MultiFit { clock: fit.clock.advanced(dt, self.longest_terminal_time()), ..fit });
        Ok(outputs)
    }

    /// The largest T of the channels, where the clock stops.
    fn longest_terminal_time(&self) -> R {
        self.config.channels.iter().fold(R::zero(), |acc, c| acc.max(c.terminal_time))
    }

    /// The fit and states a step at `m` starts from: the present ones, or new terminal functions
    /// with every int(s) restarting at 0 when the next step is to fit.
    pub(crate) fn fitted(
        &self,
        m: &MultiMeasurement<R, N>,
        reference: &[ReferenceValues<R>; N],
        model: &MultiModel<R, N>,
    ) -> Result<(MultiFit<R, N>, [State<R>; N]), Error> {
        if let Some(fit) = self.fit {
            return Ok((fit, self.states));
        }
        check_inputs(m, reference, model)?;
        // e'' at the fit needs the acceleration: measured, or nominal f + B u.
        let u = nalgebra::SVector::<R, N>::from_fn(|i, _| self.states[i].u);
        let acceleration = m.acceleration.unwrap_or(model.f + model.b * u);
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
        let states = self.states.map(|s| State { integral_s: R::zero(), ..s });
        Ok((MultiFit { terminal, clock: Clock::zero() }, states))
    }

    /// Stores integrated states and the fit advanced by `elapsed` (after a continuous simulation).
    pub(crate) fn commit(&mut self, states: [State<R>; N], fit: MultiFit<R, N>, elapsed: R) {
        self.states = states;
        self.fit = Some(MultiFit { clock: fit.clock.advanced(elapsed, self.longest_terminal_time()), ..fit });
    }
}
