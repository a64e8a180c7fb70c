//! What [`crate::simulate`] needs of a controller, so that the paper's controller and the baselines
//! run through the same sampled and continuous paths.

use crate::{Actuation, Error, Measurement, Model, Output, Real, ReferenceValues};

/// Controller states integrated together with the plant in continuous mode (unused ones stay 0).
pub type States<R> = [R; 3];

/// Where a continuous-time evaluation lies, as times since the controller's present state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Instant<R> {
    /// The time of the evaluation.
    pub elapsed: R,
    /// The start of the integration segment it belongs to. The simulator splits its steps at the
    /// law's [`ControlLaw::breakpoint`]s, so a segment lies wholly on one side of each: a law picks
    /// its pieces by where the segment starts, and a segment that ends at a breakpoint sees the left
    /// limit there.
    pub segment_start: R,
}

/// A controller for x2' = f + b u + d that [`crate::simulate`] can run.
///
/// Sampled mode calls [`ControlLaw::held`], [`ControlLaw::sense`] and [`ControlLaw::step`] once per
/// sample. Continuous mode
/// calls [`ControlLaw::begin`] once, then integrates [`ControlLaw::states`] by RK4 along
/// [`ControlLaw::rates`], applying [`ControlLaw::control`] to the plant and splitting steps at
/// [`ControlLaw::breakpoint`], and hands the result back with [`ControlLaw::finish`].
pub trait ControlLaw<R: Real>: Clone {
    /// What the controller's sensors report when the plant is at `m` (sampled mode): `m` itself, or
    /// `m` with noise for [`crate::noise::Noisy`]. The simulator evaluates the model at the result.
    /// Cost of the default: a copy of `m`.
    fn sense(&mut self, m: &Measurement<R>) -> Measurement<R> {
        *m
    }

    /// The control currently held by the actuator (sampled mode, before the next step).
    fn held(&self) -> R;

    /// One sample: outputs at `m` and the control to hold until the next sample. Leaves the
    /// controller unchanged on error.
    fn step(
        &mut self,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
        dt: R,
    ) -> Result<Output<R>, Error>;

    /// [`ControlLaw::step`] told what the actuator did with the previous u (see
    /// [`crate::Controller::step_actuated`]). The default takes [`Actuation::Commanded`] only and
    /// refuses the others with [`Error::Unsupported`]: a law that does not implement the conditioning
    /// must not pretend to. Cost of the default: one [`ControlLaw::step`], or a comparison.
    /// The default is inlined into its caller on a host, so that a law whose step is inlined
    /// there too (the baselines') runs inside the simulator's loop.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn step_actuated(
        &mut self,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
        dt: R,
        actuation: Actuation<R>,
    ) -> Result<Output<R>, Error> {
        match actuation {
            Actuation::Commanded => self.step(m, reference, model, dt),
            _ => Err(Error::Unsupported("an applied or saturated actuator report for this controller")),
        }
    }

    /// Fixes what the first instant decides (e.g. the terminal function); a no-op once running.
    fn begin(
        &mut self,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<(), Error>;

    /// The integrated states now.
    fn states(&self) -> States<R>;

    /// The control applied at `states` and (t, x): a state for a derivative law, a function of the
    /// measurement for a static one. `m.acceleration` is `None` here: the plant's acceleration depends on it.
    fn control(
        &self,
        states: &States<R>,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<R, Error>;

    /// The outputs and the states' rates at `states` and instant `at`, with the acceleration as the
    /// source chose.
    fn rates(
        &self,
        states: &States<R>,
        at: Instant<R>,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<(Output<R>, States<R>), Error>;

    /// The first time after `after` (both since the present state) where the law jumps in time,
    /// such as the end T of the terminal function, where l''' jumps; `None` for none. Cost of the
    /// default: none.
    fn breakpoint(&self, _after: R) -> Option<R> {
        None
    }

    /// `states` projected back into their admissible set after an RK4 step (e.g. |u| <= u_max).
    /// Cost of the default (every state admissible): a copy.
    fn project(&self, states: States<R>) -> States<R> {
        states
    }

    /// Stores the integrated states at the end of a continuous simulation, `elapsed` after the start.
    fn finish(&mut self, states: States<R>, elapsed: R);
}
