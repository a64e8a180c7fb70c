//! What [`crate::simulate`] needs of a controller, so that the paper's controller and the baselines
//! run through the same sampled and continuous paths.

use crate::{Error, Measurement, Model, Output, Real, ReferenceValues};

/// Controller states integrated together with the plant in continuous mode (unused ones stay 0).
pub type States<R> = [R; 3];

/// A controller for x2' = f + b u + d that [`crate::simulate`] can run.
///
/// Sampled mode calls [`ControlLaw::held`], [`ControlLaw::sense`] and [`ControlLaw::step`] once per
/// sample. Continuous mode
/// calls [`ControlLaw::begin`] once, then integrates [`ControlLaw::states`] by RK4 along
/// [`ControlLaw::rates`], applying [`ControlLaw::control`] to the plant.
pub trait ControlLaw<R: Real>: Clone {
    /// What the controller's sensors report when the plant is at `m` (sampled mode): `m` itself, or
    /// `m` with noise for [`crate::noise::Noisy`]. The simulator evaluates the model at the result.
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

    /// The outputs and the states' rates at `states`, with the acceleration as the source chose.
    fn rates(
        &self,
        states: &States<R>,
        m: &Measurement<R>,
        reference: &ReferenceValues<R>,
        model: &Model<R>,
    ) -> Result<(Output<R>, States<R>), Error>;

    /// `states` projected back into their admissible set after an RK4 step (e.g. |u| <= u_max).
    fn project(&self, states: States<R>) -> States<R> {
        states
    }

    /// Stores the integrated states at the end of a continuous simulation.
    fn set_states(&mut self, states: States<R>);
}
