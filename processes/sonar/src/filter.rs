//! One track's constant-velocity Kalman filter, [`CvFilter`]: state (x, y, z, vx, vy, vz) in
//! NED, white-acceleration process noise of spectral density `q` per axis (the continuous
//! model discretised exactly), and a position measurement with covariance `R`.

use nalgebra::{Matrix3, Matrix3x6, Matrix6, Vector3, Vector6};

/// Why an update was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FilterError {
    #[error("the innovation covariance is not positive definite")]
    SingularInnovation,
    #[error("the state or covariance is no longer finite and positive definite")]
    Diverged,
}

/// The innovation of a measurement against the predicted state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Innovation {
    /// z - H x, m.
    pub residual_m: Vector3<f64>,
    /// S = H P H^T + R, m^2.
    pub covariance_m2: Matrix3<f64>,
    /// The normalised innovation squared nu^T S^-1 nu (chi-square, 3 dof).
    pub distance2: f64,
    /// ln det S.
    pub ln_det: f64,
}

/// State estimate and covariance of one constant-velocity target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CvFilter {
    /// (x, y, z, vx, vy, vz), m and m/s, NED.
    pub state: Vector6<f64>,
    /// Covariance of `state`, m^2, m^2/s, m^2/s^2.
    pub covariance: Matrix6<f64>,
}

/// The state transition over `dt_s`.
pub fn transition(dt_s: f64) -> Matrix6<f64> {
    let mut f = Matrix6::identity();
    for i in 0..3 {
        f[(i, i + 3)] = dt_s;
    }
    f
}

/// The process noise over `dt_s` for white acceleration of spectral density `q` per axis:
/// q [[dt^3/3, dt^2/2], [dt^2/2, dt]] for each axis's (position, velocity).
pub fn process_noise(dt_s: f64, q: f64) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    let (d1, d2, d3) = (dt_s, dt_s * dt_s / 2.0, dt_s * dt_s * dt_s / 3.0);
    for i in 0..3 {
        m[(i, i)] = q * d3;
        m[(i, i + 3)] = q * d2;
        m[(i + 3, i)] = q * d2;
        m[(i + 3, i + 3)] = q * d1;
    }
    m
}

fn measurement_matrix() -> Matrix3x6<f64> {
    Matrix3x6::new(
        1.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
        0.0, 1.0, 0.0, 0.0, 0.0, 0.0, //
        0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
    )
}

impl CvFilter {
    /// A filter started from one position measurement `z` with covariance `r`: the velocity is
    /// unknown, zero with `velocity_std_mps` per axis, uncorrelated with the position.
    pub fn from_measurement(z: &Vector3<f64>, r: &Matrix3<f64>, velocity_std_mps: f64) -> Self {
        let mut covariance = Matrix6::zeros();
        covariance.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
        for i in 3..6 {
            covariance[(i, i)] = velocity_std_mps * velocity_std_mps;
        }
        CvFilter {
            state: Vector6::new(z.x, z.y, z.z, 0.0, 0.0, 0.0),
            covariance,
        }
    }

    pub fn position_m(&self) -> Vector3<f64> {
        self.state.fixed_rows::<3>(0).into_owned()
    }

    pub fn velocity_mps(&self) -> Vector3<f64> {
        self.state.fixed_rows::<3>(3).into_owned()
    }

    /// This filter advanced by `dt_s` (>= 0) under process noise density `q`.
    pub fn predicted(&self, dt_s: f64, q: f64) -> CvFilter {
        let f = transition(dt_s);
        let p = f * self.covariance * f.transpose() + process_noise(dt_s, q);
        CvFilter {
            state: f * self.state,
            covariance: (p + p.transpose()) * 0.5,
        }
    }

    /// The innovation of measurement `z` with covariance `r`; `None` when S is not positive
    /// definite.
    pub fn innovation(&self, z: &Vector3<f64>, r: &Matrix3<f64>) -> Option<Innovation> {
        let s = self.covariance.fixed_view::<3, 3>(0, 0).into_owned() + r;
        let s = (s + s.transpose()) * 0.5;
        let chol = s.cholesky()?;
        let residual_m = z - self.position_m();
        let distance2 = residual_m.dot(&chol.solve(&residual_m));
        let ln_det = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
        (distance2.is_finite() && ln_det.is_finite()).then_some(Innovation {
            residual_m,
            covariance_m2: s,
            distance2,
            ln_det,
        })
    }

    /// The Kalman update with measurement `z` of covariance `r` (Joseph form, symmetrised).
    /// On an error the filter is unchanged.
    pub fn update(&mut self, z: &Vector3<f64>, r: &Matrix3<f64>) -> Result<(), FilterError> {
        let innovation = self
            .innovation(z, r)
            .ok_or(FilterError::SingularInnovation)?;
        let chol = innovation
            .covariance_m2
            .cholesky()
            .ok_or(FilterError::SingularInnovation)?;
        let h = measurement_matrix();
        // K = P H^T S^-1, from S K^T = H P.
        let pht = self.covariance * h.transpose();
        let gain = chol.solve(&pht.transpose()).transpose();
        let state = self.state + gain * innovation.residual_m;
        let i_kh = Matrix6::identity() - gain * h;
        let p = i_kh * self.covariance * i_kh.transpose() + gain * r * gain.transpose();
        let updated = CvFilter {
            state,
            covariance: (p + p.transpose()) * 0.5,
        };
        if !updated.is_healthy() {
            return Err(FilterError::Diverged);
        }
        *self = updated;
        Ok(())
    }

    /// Every number finite and the covariance positive definite.
    pub fn is_healthy(&self) -> bool {
        self.state.iter().all(|v| v.is_finite())
            && self.covariance.iter().all(|v| v.is_finite())
            && self.covariance.cholesky().is_some()
    }

    /// The normalised estimation error squared against the true state `truth`:
    /// e^T P^-1 e, chi-square with 6 dof for a consistent filter; `None` when P is singular.
    pub fn nees(&self, truth: &Vector6<f64>) -> Option<f64> {
        let e = truth - self.state;
        let chol = self.covariance.cholesky()?;
        Some(e.dot(&chol.solve(&e)))
    }
}
