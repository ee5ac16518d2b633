//! The base the arm is mounted on, as `launcher init` is told it: one rigid body (mass,
//! principal inertia, centre of mass) or a URDF of its own, or nothing when the robot's URDF
//! already has its floating root. Checked here so that a bad value is refused naming its
//! argument before any model is built.

use crate::InitError;
use std::path::PathBuf;

/// What the command line says about the base.
#[derive(Clone, Debug, PartialEq)]
pub enum BaseInput {
    /// The robot's URDF has the floating base as its root link (as the paper's
    /// `satellite_lwr.urdf`): no composition.
    InUrdf,
    /// One rigid body: `--base-mass KG --base-inertia IXX,IYY,IZZ [--base-com X,Y,Z]`; the
    /// inertia about the centre of mass, in the base frame's axes (taken as principal axes).
    Body {
        mass_kg: f64,
        inertia_kgm2: [f64; 3],
        com_m: [f64; 3],
    },
    /// `--base-urdf FILE [--base-link LINK]`: a URDF whose root link floats, the arm on `link`
    /// (default the root).
    Urdf { path: PathBuf, link: Option<String> },
}

impl BaseInput {
    /// Refuses a mass that is not positive and finite and an inertia that no rigid body has
    /// (a principal moment not positive, or larger than the sum of the other two).
    pub fn check(&self) -> Result<(), InitError> {
        let BaseInput::Body {
            mass_kg,
            inertia_kgm2,
            com_m,
        } = self
        else {
            return Ok(());
        };
        if !(mass_kg.is_finite() && *mass_kg > 0.0) {
            return Err(InitError::argument(
                format!("--base-mass {mass_kg}"),
                "the base's mass must be positive and finite (kg)",
            ));
        }
        let [a, b, c] = *inertia_kgm2;
        let arg = || format!("--base-inertia {a},{b},{c}");
        if let Some(i) = inertia_kgm2
            .iter()
            .position(|x| !(x.is_finite() && *x > 0.0))
        {
            return Err(InitError::argument(
                arg(),
                format!(
                    "{} = {} must be positive and finite (kg m^2)",
                    ["IXX", "IYY", "IZZ"][i],
                    inertia_kgm2[i]
                ),
            ));
        }
        for (i, (x, y, z)) in [(a, b, c), (b, c, a), (c, a, b)].into_iter().enumerate() {
            if x > y + z {
                return Err(InitError::argument(
                    arg(),
                    format!(
                        "no rigid body has these principal moments: {} = {x} exceeds the sum \
                         of the other two ({}); the triangle inequality must hold",
                        ["IXX", "IYY", "IZZ"][i],
                        y + z
                    ),
                ));
            }
        }
        if let Some(i) = com_m.iter().position(|x| !x.is_finite()) {
            return Err(InitError::argument(
                format!("--base-com {},{},{}", com_m[0], com_m[1], com_m[2]),
                format!("component {} must be finite (m)", i + 1),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(mass_kg: f64, inertia_kgm2: [f64; 3]) -> BaseInput {
        BaseInput::Body {
            mass_kg,
            inertia_kgm2,
            com_m: [0.0; 3],
        }
    }

    #[test]
    fn the_paper_satellite_passes() {
        body(150.0, [38.0, 20.0, 23.0]).check().unwrap();
    }

    #[test]
    fn a_mass_that_is_not_positive_names_the_argument() {
        for m in [0.0, -3.0, f64::NAN] {
            let e = body(m, [1.0, 1.0, 1.0]).check().unwrap_err().to_string();
            assert!(e.starts_with("--base-mass"), "{e}");
            assert!(e.contains("positive"), "{e}");
        }
    }

    #[test]
    fn an_inertia_against_the_triangle_inequality_is_refused() {
        let e = body(1.0, [1.0, 2.0, 4.0]).check().unwrap_err().to_string();
        assert!(e.starts_with("--base-inertia 1,2,4"), "{e}");
        assert!(e.contains("IZZ = 4 exceeds"), "{e}");
        // The limit itself (a flat plate) is a rigid body.
        body(1.0, [1.0, 2.0, 3.0]).check().unwrap();
        let e = body(1.0, [1.0, 0.0, 1.0]).check().unwrap_err().to_string();
        assert!(e.contains("IYY = 0 must be positive"), "{e}");
    }
}
