//! The planar two-link (elbow) manipulator M(q) q'' + C(q, q') q' + g(q) = tau + tau_d, as a
//! [`MultiPlant`] with N = 2: x1 = q, x2 = q', u = tau, so f = -M^-1 (C q' + g) and B = M^-1.
//!
//! The model is the one of Spong, Hutchinson and Vidyasagar, *Robot Modeling and Control* (Wiley,
//! 2006), ch. 7, "two-link planar elbow manipulator", with its angle conventions.

use nalgebra::{Matrix2, Vector2};

use super::{MultiModel, MultiPlant};
use crate::Real;
use crate::error::{Error, finite, non_negative, positive};
use crate::real::{lit, sgn};

/// One rigid link of the arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link<R> {
    /// Mass m_i > 0, kg.
    pub mass: R,
    /// Length l_i > 0, joint to joint, m. Only l1 enters the dynamics (l2 places the tool tip).
    pub length: R,
    /// Distance lc_i from the link's own joint to its centre of mass along the link, m (usually
    /// 0 <= lc_i <= l_i; negative for a counterweighted link).
    pub com: R,
    /// Moment of inertia I_i >= 0 about the centre of mass, perpendicular to the plane, kg m^2.
    pub inertia: R,
}

impl<R: Real> Link<R> {
    /// A uniform slender rod: lc = l / 2, I = m l^2 / 12.
    pub fn uniform_rod(mass: R, length: R) -> Self {
        Self { mass, length, com: length * lit::<R>(0.5), inertia: mass * length * length / lit::<R>(12.0) }
    }
}

/// The disturbance torque tau_d(t, q') added at the joints of the true plant (not of the model):
/// joint i gets
///
/// tau_d,i = amplitude_i sin(frequency_i t) - viscous_i q'_i - coulomb_i tanh(q'_i / coulomb_width),
///
/// where the Coulomb term becomes the ideal -coulomb_i sgn(q'_i) (sgn(0) = 0) when
/// `coulomb_width` is 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmDisturbance<R> {
    /// Amplitudes of the time-varying torques, N m ([`ArmDisturbance::standard`]: 1 and 0.5).
    pub amplitude: Vector2<R>,
    /// Angular frequencies of the time-varying torques, rad/s (standard: pi and 1.5).
    pub frequency: Vector2<R>,
    /// Viscous friction coefficients >= 0, N m s/rad (standard: 0, friction off).
    pub viscous: Vector2<R>,
    /// Coulomb friction torques >= 0, N m (standard: 0, friction off).
    pub coulomb: Vector2<R>,
    /// Joint rate >= 0 over which the Coulomb torque rises smoothly through zero, rad/s
    /// (standard: 0.01); 0 gives the discontinuous sgn(q'_i).
    pub coulomb_width: R,
}

impl<R: Real> ArmDisturbance<R> {
    /// A smooth time-varying torque, friction off: tau_d = (sin(pi t), 0.5 sin(1.5 t)) N m.
    ///
    /// Chosen here, not taken from a source: about 5 % and 10 % of the gravity torques of
    /// [`TwoLinkArm::standard`] held horizontal, at the pendulum's frequencies (Section 4 of the paper).
    pub fn standard() -> Self {
        Self {
            amplitude: Vector2::new(R::one(), lit(0.5)),
            frequency: Vector2::new(R::pi(), lit(1.5)),
            ..Self::none()
        }
    }

    /// No disturbance torque and no friction.
    pub fn none() -> Self {
        Self {
            amplitude: Vector2::zeros(),
            frequency: Vector2::zeros(),
            viscous: Vector2::zeros(),
            coulomb: Vector2::zeros(),
            coulomb_width: lit(0.01),
        }
    }

    /// tau_d(t, q'). Cost: up to two `sin` and two `tanh` (each skipped when its coefficient is 0).
    #[inline]
    pub fn torque(&self, t: R, qd: &Vector2<R>) -> Vector2<R> {
        let joint = |amplitude: R, frequency: R, viscous: R, coulomb: R, rate: R| {
            let mut torque = -viscous * rate;
            if amplitude != R::zero() {
                torque += amplitude * (frequency * t).sin();
            }
            if coulomb != R::zero() {
                let direction = if self.coulomb_width > R::zero() {
                    (rate / self.coulomb_width).tanh()
                } else {
                    sgn(rate)
                };
                torque -= coulomb * direction;
            }
            torque
        };
        let (a, w, v, c) = (&self.amplitude, &self.frequency, &self.viscous, &self.coulomb);
        Vector2::new(joint(a.x, w.x, v.x, c.x, qd.x), joint(a.y, w.y, v.y, c.y, qd.y))
    }

    /// `Ok` when every field is finite and friction and width are non-negative.
    fn validate(&self) -> Result<(), Error> {
        for (v, name) in
            [(self.amplitude, "disturbance.amplitude"), (self.frequency, "disturbance.frequency")]
        {
            finite(v.x, name)?;
            finite(v.y, name)?;
        }
        for (v, name) in [(self.viscous, "disturbance.viscous"), (self.coulomb, "disturbance.coulomb")] {
            non_negative(v.x, name)?;
            non_negative(v.y, name)?;
        }
        non_negative(self.coulomb_width, "disturbance.coulomb_width")?;
        Ok(())
    }
}

/// The planar two-link arm M(q) q'' + C(q, q') q' + g(q) = tau + tau_d, in a vertical plane.
///
/// Conventions (Spong, Hutchinson and Vidyasagar, ch. 7): q1 is the angle of link 1 from the
/// horizontal x axis, q2 the angle of link 2 relative to link 1, both counter-clockwise, gravity
/// along -y. q = (0, 0) is the arm stretched out horizontally; (-pi/2, 0) hangs straight down (the
/// stable rest). tau1 acts at the shoulder, tau2 at the elbow. With c_i = cos q_i,
/// c12 = cos(q1 + q2) and s likewise,
///
/// - M = [[p1 + 2 p2 c2, p3 + p2 c2], [p3 + p2 c2, p3]] with p1 = m1 lc1^2 + m2 (l1^2 + lc2^2) + I1 + I2,
///   p2 = m2 l1 lc2, p3 = m2 lc2^2 + I2;
/// - C q' = p2 s2 (-(2 q1' q2' + q2'^2), q1'^2) (C = [[-p2 s2 q2', -p2 s2 (q1' + q2')], [p2 s2 q1', 0]],
///   the Christoffel form, so M' - 2 C is skew-symmetric);
/// - g = ((m1 lc1 + m2 l1) g c1 + m2 lc2 g c12, m2 lc2 g c12), the gradient of the potential
///   V = (m1 lc1 + m2 l1) g s1 + m2 lc2 g s12 (zero with the arm horizontal).
///
/// det M = (m1 lc1^2 + I1)(m2 lc2^2 + I2) + m2 l1^2 I2 + (p2 s2)^2: a sum of non-negative terms,
/// computed in that form, so it has full relative accuracy and never falls below
/// [`TwoLinkArm::min_determinant`], which [`TwoLinkArm::new`] requires to be > 0.
///
/// ```
/// use dsmc_core::TwoLinkArm;
/// use dsmc_core::plant::{ArmDisturbance, MultiPlant};
/// use nalgebra::Vector2;
///
/// let mut arm = TwoLinkArm::<f64>::standard();
/// arm.disturbance = ArmDisturbance::none();
/// let q = Vector2::new(0.3, -0.8);
/// // Holding the arm still takes exactly the gravity torque...
/// let hold = arm.gravity_torque(&q);
/// let a = arm.acceleration(0.0, &q, &Vector2::zeros(), &hold);
/// assert!(a.norm() < 1e-12);
/// // ...which, horizontal and at rest, is (m1 lc1 + m2 l1 + m2 lc2) g = 2 * 9.81 N m at the shoulder.
/// let flat = arm.gravity_torque(&Vector2::zeros());
/// assert!((flat.x - 2.0 * 9.81).abs() < 1e-12 && (flat.y - 0.5 * 9.81).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkArm<R> {
    /// Link 1, shoulder to elbow.
    pub link1: Link<R>,
    /// Link 2, elbow to tip.
    pub link2: Link<R>,
    /// Gravity g >= 0, m/s^2 (standard: 9.81); 0 for an arm moving in a horizontal plane.
    pub gravity: R,
    /// The disturbance torque added to the true acceleration (not to the model).
    pub disturbance: ArmDisturbance<R>,
}

/// The constants of M(q) and g(q), from the parameters.
#[derive(Clone, Copy)]
struct Constants<R> {
    p1: R,
    p2: R,
    p3: R,
    /// det M at q2 = 0 or pi, the minimum over q.
    det0: R,
    /// (m1 lc1 + m2 l1) g.
    k1: R,
    /// m2 lc2 g.
    k2: R,
}

/// What both `model` and `acceleration` need at one (q, q').
struct Terms<R: nalgebra::Scalar> {
    k: Constants<R>,
    s1: R,
    c2: R,
    s12: R,
    /// p2 s2.
    ps: R,
    /// M^-1.
    minv: Matrix2<R>,
    /// n = C q' + g.
    bias: Vector2<R>,
}

impl<R: Real> TwoLinkArm<R> {
    /// Two uniform 1 kg, 1 m rods (lc = 0.5 m, I = 1/12 kg m^2), g = 9.81 m/s^2, and
    /// [`ArmDisturbance::standard`].
    ///
    /// Not a measured arm: the elbow manipulator of Spong et al. (ch. 7) built from two uniform
    /// slender rods of unit mass and length, so every parameter follows from m and l and can be
    /// checked by hand. Holding it horizontal takes 19.62 N m at the shoulder and 4.905 N m at the
    /// elbow; det M lies in [7/36, 4/9] kg^2 m^4, and M's condition number stays below 45.
    pub fn standard() -> Self {
        let rod = Link::uniform_rod(R::one(), R::one());
        Self { link1: rod, link2: rod, gravity: lit(9.81), disturbance: ArmDisturbance::standard() }
    }

    /// An arm from its parameters, validated: masses and lengths > 0, inertias and gravity >= 0,
    /// everything finite, friction >= 0, and [`TwoLinkArm::min_determinant`] > 0. The last fails only
    /// when link 2 has no inertia about the elbow (a point mass on the elbow axis), or link 1 none
    /// about the shoulder while I2 = 0: then M is singular with the arm straight.
    pub fn new(
        link1: Link<R>,
        link2: Link<R>,
        gravity: R,
        disturbance: ArmDisturbance<R>,
    ) -> Result<Self, Error> {
        for (link, names) in [
            (&link1, ["link1.mass", "link1.length", "link1.com", "link1.inertia"]),
            (&link2, ["link2.mass", "link2.length", "link2.com", "link2.inertia"]),
        ] {
            positive(link.mass, names[0])?;
            positive(link.length, names[1])?;
            finite(link.com, names[2])?;
            non_negative(link.inertia, names[3])?;
        }
        non_negative(gravity, "gravity")?;
        disturbance.validate()?;
        let arm = Self { link1, link2, gravity, disturbance };
        positive(arm.min_determinant(), "min_determinant (mass-matrix determinant)")?;
        Ok(arm)
    }

    #[inline(always)]
    fn constants(&self) -> Constants<R> {
        let (a, b) = (&self.link1, &self.link2);
        // Inertias of link 1 about the shoulder and of link 2 about the elbow.
        let j1 = a.mass * a.com * a.com + a.inertia;
        let j2 = b.mass * b.com * b.com + b.inertia;
        let reach = b.mass * a.length * a.length;
        Constants {
            p1: j1 + reach + j2,
            p2: b.mass * a.length * b.com,
            p3: j2,
            det0: j1 * j2 + reach * b.inertia,
            k1: (a.mass * a.com + b.mass * a.length) * self.gravity,
            k2: b.mass * b.com * self.gravity,
        }
    }

    /// The minimum of det M(q) over q, (m1 lc1^2 + I1)(m2 lc2^2 + I2) + m2 l1^2 I2, reached with
    /// the arm straight or folded (s2 = 0). kg^2 m^4.
    pub fn min_determinant(&self) -> R {
        self.constants().det0
    }

    /// The mass matrix M(q) (symmetric, positive definite; independent of q1).
    pub fn mass_matrix(&self, q: &Vector2<R>) -> Matrix2<R> {
        let k = self.constants();
        let c2 = q.y.cos();
        let m12 = k.p3 + k.p2 * c2;
        Matrix2::new(k.p1 + lit::<R>(2.0) * k.p2 * c2, m12, m12, k.p3)
    }

    /// The Coriolis and centrifugal matrix C(q, q') in the Christoffel form (M' - 2 C skew-symmetric).
    pub fn coriolis_matrix(&self, q: &Vector2<R>, qd: &Vector2<R>) -> Matrix2<R> {
        let h = self.constants().p2 * q.y.sin();
        Matrix2::new(-h * qd.y, -h * (qd.x + qd.y), h * qd.x, R::zero())
    }

    /// The gravity torque g(q), N m: the torque that holds the arm still at q.
    pub fn gravity_torque(&self, q: &Vector2<R>) -> Vector2<R> {
        let k = self.constants();
        let g12 = k.k2 * (q.x + q.y).cos();
        Vector2::new(k.k1 * q.x.cos() + g12, g12)
    }

    /// The total energy T + V = q'^T M(q) q' / 2 + (m1 lc1 + m2 l1) g sin q1 + m2 lc2 g sin(q1 + q2), J
    /// (V = 0 with the arm horizontal). Conserved when tau = tau_d = 0.
    pub fn energy(&self, q: &Vector2<R>, qd: &Vector2<R>) -> R {
        let k = self.constants();
        let m = self.mass_matrix(q);
        let kinetic =
            (m.m11 * qd.x * qd.x + lit::<R>(2.0) * m.m12 * qd.x * qd.y + m.m22 * qd.y * qd.y) * lit::<R>(0.5);
        kinetic + k.k1 * q.x.sin() + k.k2 * (q.x + q.y).sin()
    }

    /// M^-1 and C q' + g at (q, q'): two `sin_cos`, one division, about 50 flops (20 of them for
    /// the constants of M and g, recomputed since the fields are public).
    #[inline(always)]
    fn terms(&self, q: &Vector2<R>, qd: &Vector2<R>) -> Terms<R> {
        let two = lit::<R>(2.0);
        let k = self.constants();
        let (s1, c1) = q.x.sin_cos();
        let (s2, c2) = q.y.sin_cos();
        let (s12, c12) = (s1 * c2 + c1 * s2, c1 * c2 - s1 * s2);
        let m11 = k.p1 + two * k.p2 * c2;
        let m12 = k.p3 + k.p2 * c2;
        let ps = k.p2 * s2;
        // det M = m11 p3 - m12^2, rewritten without cancellation.
        let det = k.det0 + ps * ps;
        // Only non-physical parameters (see `new`) give det <= 0, NaN or infinity; M^-1 is then NaN,
        // so every output is NaN and the controller refuses it (`Error::NonFinite`).
        let inv = if det > R::zero() && det.is_finite() { R::one() / det } else { lit(f64::NAN) };
        let off = -m12 * inv;
        let g12 = k.k2 * c12;
        Terms {
            k,
            s1,
            c2,
            s12,
            ps,
            minv: Matrix2::new(k.p3 * inv, off, off, m11 * inv),
            bias: Vector2::new(
                -ps * (two * qd.x * qd.y + qd.y * qd.y) + k.k1 * c1 + g12,
                ps * qd.x * qd.x + g12,
            ),
        }
    }
}

impl<R: Real> MultiPlant<R, 2> for TwoLinkArm<R> {
    /// f = -M^-1 (C q' + g), B = M^-1 and their analytic partials, from
    /// d(M^-1)/dq_k = -M^-1 (dM/dq_k) M^-1 with dM/dq1 = 0, dM/dq2 = -p2 s2 [[2, 1], [1, 0]]:
    ///
    /// - df/dq_k = -M^-1 (dM/dq_k f + dn/dq_k), df/dq' = -M^-1 dn/dq' with n = C q' + g;
    /// - dB/dq1 = 0, dB/dq2 = -M^-1 (dM/dq2) M^-1; dB/dq' = 0;
    /// - df/dt = dB/dt = 0 (the model is time-invariant; tau_d is not part of it).
    ///
    /// Cost: two `sin_cos` (q1 + q2 by the addition formulas), one division, about 150 flops; no
    /// allocation. For parameters that [`TwoLinkArm::new`] accepts, every output is finite for
    /// finite (q, q'); where det M is not > 0 (parameters set by hand) f, B and the partials that
    /// involve M^-1 are NaN, which the controller reports as an error.
    #[inline]
    fn model(&self, _t: R, x1: &Vector2<R>, x2: &Vector2<R>) -> MultiModel<R, 2> {
        let two = lit::<R>(2.0);
        let e = self.terms(x1, x2);
        let (k, ps, minv) = (e.k, e.ps, e.minv);
        let f = -mul_vec(&minv, &e.bias);
        let dm_dq2 = Matrix2::new(-two * ps, -ps, -ps, R::zero());
        let g12 = k.k2 * e.s12;
        let pc = k.p2 * e.c2;
        let dn_dq1 = Vector2::new(-(k.k1 * e.s1 + g12), -g12);
        let dn_dq2 = Vector2::new(-pc * (two * x2.x * x2.y + x2.y * x2.y) - g12, pc * x2.x * x2.x - g12);
        let df_dq1 = -mul_vec(&minv, &dn_dq1);
        let dm_f = mul_vec(&dm_dq2, &f);
        let df_dq2 = -mul_vec(&minv, &Vector2::new(dm_f.x + dn_dq2.x, dm_f.y + dn_dq2.y));
        let dn_dqd = Matrix2::new(-two * ps * x2.y, -two * ps * (x2.x + x2.y), two * ps * x2.x, R::zero());
        let zero = Matrix2::zeros();
        MultiModel {
            f,
            b: minv,
            df_dx1: Matrix2::new(df_dq1.x, df_dq2.x, df_dq1.y, df_dq2.y),
            df_dx2: -mul_mat(&minv, &dn_dqd),
            df_dt: Vector2::zeros(),
            db_dx1: [zero, -mul_mat(&minv, &mul_mat(&dm_dq2, &minv))],
            db_dx2: [zero, zero],
            db_dt: zero,
        }
    }

    /// q'' = M^-1 (tau + tau_d(t, q') - C q' - g). Cost: two `sin_cos`, one division, about 65
    /// flops, plus the `sin` and `tanh` of [`ArmDisturbance::torque`].
    #[inline]
    fn acceleration(&self, t: R, x1: &Vector2<R>, x2: &Vector2<R>, u: &Vector2<R>) -> Vector2<R> {
        let e = self.terms(x1, x2);
        let tau_d = self.disturbance.torque(t, x2);
        mul_vec(&e.minv, &Vector2::new(u.x + tau_d.x - e.bias.x, u.y + tau_d.y - e.bias.y))
    }
}

/// a x, written out: nalgebra's generic products and sums keep (unreachable) shape asserts, that is
/// panic paths, in the code built for a microcontroller.
#[inline(always)]
fn mul_vec<R: Real>(a: &Matrix2<R>, x: &Vector2<R>) -> Vector2<R> {
    Vector2::new(a.m11 * x.x + a.m12 * x.y, a.m21 * x.x + a.m22 * x.y)
}

/// a b, written out (see [`mul_vec`]).
#[inline(always)]
fn mul_mat<R: Real>(a: &Matrix2<R>, b: &Matrix2<R>) -> Matrix2<R> {
    Matrix2::new(
        a.m11 * b.m11 + a.m12 * b.m21,
        a.m11 * b.m12 + a.m12 * b.m22,
        a.m21 * b.m11 + a.m22 * b.m21,
        a.m21 * b.m12 + a.m22 * b.m22,
    )
}
