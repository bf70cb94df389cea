//! Design parameters (Table 1, Table 2) and the device built from them (model.md §1-3).
//!
//! | symbol | field  | meaning (SI, metres)                                       |
//! |--------|--------|------------------------------------------------------------|
//! | l1     | `l1`   | first link of the upper chain, driven by θ1                |
//! | l2     | `l2()` | lever from the universal joint E to the plate contact C    |
//! | l3, l4 | `l3`, `l4` | the two arms of the lower chain (shoulder θ5, elbow θ6) |
//! | l5     | `l5`   | lever extension from E to the lower contact point D        |
//! | R_t    | `r_t`  | radius of the plate contact circle                         |
//! | R_B1   | `r_b1` | radius of the upper-motor (θ1) circle on the base plane    |
//! | R_B2   | `r_b2` | radius of the lower-motor (θ4) circle                      |
//! | H_B    | `h_b`  | depth of the lower motors below the base plane             |
//! | l1+l2  | `l12`  | constant total length of the upper chain                   |

use crate::error::Error;
use crate::error::Result;
use nalgebra::Vector3;

/// Design parameters in metres. Construct with [`Design::new`], which validates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    pub l1: f64,
    pub l3: f64,
    pub l4: f64,
    pub l5: f64,
    pub r_t: f64,
    pub r_b2: f64,
    pub h_b: f64,
    pub r_b1: f64,
    pub l12: f64,
}

/// Shortest length a design may have, m (0.1 mm).
pub const MIN_LENGTH: f64 = 1e-4;
/// Longest length a design may have, m.
pub const MAX_LENGTH: f64 = 10.0;

/// Closed interval `(min, max)` in metres.
pub type Bound = (f64, f64);

/// Bounds of the seven design variables (Table 1), in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignBounds {
    pub l1: Bound,
    pub l3: Bound,
    pub l4: Bound,
    pub l5: Bound,
    pub r_t: Bound,
    pub r_b2: Bound,
    pub h_b: Bound,
}

impl DesignBounds {
    /// The variables in the paper's order (l1, l3, l4, l5, R_t, R_B2, H_B) with their names.
    pub fn named(&self) -> [(&'static str, Bound); 7] {
        [
            ("l1", self.l1),
            ("l3", self.l3),
            ("l4", self.l4),
            ("l5", self.l5),
            ("r_t", self.r_t),
            ("r_b2", self.r_b2),
            ("h_b", self.h_b),
        ]
    }
}

impl Design {
    /// A validated design: every length finite and positive, and l2 = l12 - l1 > 0.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        l1: f64,
        l3: f64,
        l4: f64,
        l5: f64,
        r_t: f64,
        r_b2: f64,
        h_b: f64,
        r_b1: f64,
        l12: f64,
    ) -> Result<Self> {
        let d = Design {
            l1,
            l3,
            l4,
            l5,
            r_t,
            r_b2,
            h_b,
            r_b1,
            l12,
        };
        d.validate()?;
        Ok(d)
    }

    /// Table 2: the paper's optimum design.
    pub fn paper() -> Self {
        Design {
            l1: 0.0893,
            l3: 0.1335,
            l4: 0.0551,
            l5: 0.0980,
            r_t: 0.0377,
            r_b2: 0.0500,
            h_b: 0.0500,
            r_b1: 0.050,
            l12: 0.250,
        }
    }

    /// Table 1: bounds of the design variables.
    pub fn bounds() -> DesignBounds {
        DesignBounds {
            l1: (0.030, 0.220),
            l3: (0.030, 0.150),
            l4: (0.030, 0.130),
            l5: (0.030, 0.130),
            r_t: (0.030, 0.130),
            r_b2: (0.030, 0.070),
            h_b: (0.040, 0.100),
        }
    }

    /// l2 = l12 - l1 (Table 1: l1 + l2 = 250 mm).
    #[inline]
    pub fn l2(&self) -> f64 {
        self.l12 - self.l1
    }

    /// The parameters with their names, in constructor order.
    pub fn named(&self) -> [(&'static str, f64); 9] {
        [
            ("l1", self.l1),
            ("l3", self.l3),
            ("l4", self.l4),
            ("l5", self.l5),
            ("r_t", self.r_t),
            ("r_b2", self.r_b2),
            ("h_b", self.h_b),
            ("r_b1", self.r_b1),
            ("l12", self.l12),
        ]
    }

    /// Check the design (model.md §2); the error names the first offending parameter.
    ///
    /// Besides finite and positive, every length (and l2 = l12 - l1) must lie in
    /// [[`MIN_LENGTH`], [`MAX_LENGTH`]]: a desk-top device, so that no length is meaningless
    /// for the floating-point model (l5 = 1e-164 m or r_t = 1e154 m gave NaN poses reported
    /// valid). A value over 10 m is most likely millimetres: the message says so.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in self.named().into_iter().chain([("l2", self.l2())]) {
            if !value.is_finite() || value <= 0.0 {
                return Err(Error::InvalidDesign {
                    name,
                    value,
                    expected: if name == "l2" {
                        "l2 = l12 - l1 > 0"
                    } else {
                        "a finite, positive length"
                    },
                });
            }
            if value < MIN_LENGTH {
                return Err(Error::InvalidDesign {
                    name,
                    value,
                    expected: "a length of at least 0.1 mm (1e-4 m); lengths are in metres",
                });
            }
            if value > MAX_LENGTH {
                return Err(Error::InvalidDesign {
                    name,
                    value,
                    expected: "a length of at most 10 m; lengths are in metres (was it given in millimetres?)",
                });
            }
        }
        Ok(())
    }
}

/// Orientation of the lower motor M2 (model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LowerMotor {
    /// The paper's device: M2's axis is vertical, θ4 is the azimuth of the lower arm plane.
    #[default]
    Vertical,
    /// Gosselin-type variant (Fig 3): M2's axis is horizontal, parallel to M1's.
    Horizontal,
}

impl std::str::FromStr for LowerMotor {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "vertical" => Ok(LowerMotor::Vertical),
            "horizontal" => Ok(LowerMotor::Horizontal),
            other => Err(Error::InvalidOption {
                name: "lower_motor",
                value: other.to_string(),
                expected: "\"vertical\" or \"horizontal\"",
            }),
        }
    }
}

/// Unit vectors of leg m (model.md §1): radial `r`, tangential `t`; z is the base normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegFrame {
    /// Azimuth φ_m = (m - 1)·120°.
    pub phi: f64,
    pub r: Vector3<f64>,
    pub t: Vector3<f64>,
}

impl LegFrame {
    /// Frame of leg index `i` = m - 1 in 0..3.
    pub fn new(i: usize) -> Self {
        let phi = i as f64 * 2.0 * std::f64::consts::FRAC_PI_3;
        let (s, c) = phi.sin_cos();
        LegFrame {
            phi,
            r: Vector3::new(c, s, 0.0),
            t: Vector3::new(-s, c, 0.0),
        }
    }
}
