//! Where the algorithms differ: the choice of the magnitudes alpha, beta and gamma_i from the
//! situation. Everything else (geometry, force assembly, commands) is shared.

use crate::forces::{Magnitudes, PlaneMagnitude};
use crate::mvff::Mvff;
use crate::situation::Situation;
use crate::MAX_OBSTACLES;
use crate::{Algorithm, PlannerConfigError, VffConfig};

/// An [`Algorithm`] ready to run: validated and, for the MVFF, compiled (term sets, rule
/// tables), so that choosing the magnitudes allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub enum Guide {
    /// Constant magnitudes.
    Vff(VffConfig),
    /// The fuzzy MVFF.
    Mvff(Box<Mvff>),
}

impl Guide {
    /// Validates and compiles `algorithm`.
    pub fn new(algorithm: &Algorithm) -> Result<Guide, PlannerConfigError> {
        match algorithm {
            Algorithm::Vff(vff) => {
                vff.validate()?;
                Ok(Guide::Vff(*vff))
            }
            Algorithm::Mvff(mvff) => Ok(Guide::Mvff(Box::new(Mvff::new(mvff)?))),
        }
    }

    /// The magnitudes for `situation`; `gamma[i]` belongs to `situation.obstacles[i]`.
    pub fn magnitudes(&self, situation: &Situation<'_>) -> Magnitudes {
        match self {
            Guide::Vff(vff) => vff_magnitudes(vff, situation),
            Guide::Mvff(mvff) => mvff.magnitudes(situation),
        }
    }
}

/// The VFF's constant magnitudes, the same in both planes: alpha = `attract_magnitude`, beta =
/// `track_magnitude`, gamma_i = `repulse_magnitude` for every considered obstacle.
pub fn vff_magnitudes(vff: &VffConfig, situation: &Situation<'_>) -> Magnitudes {
    let mut gamma = [PlaneMagnitude::ZERO; MAX_OBSTACLES];
    for slot in gamma.iter_mut().take(situation.obstacles.len()) {
        *slot = PlaneMagnitude::uniform(vff.repulse_magnitude);
    }
    Magnitudes {
        alpha: PlaneMagnitude::uniform(vff.attract_magnitude),
        beta: PlaneMagnitude::uniform(vff.track_magnitude),
        gamma,
    }
}
