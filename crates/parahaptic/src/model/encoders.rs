//! Counts to angles (issue 23 item 3): the encoder map of the six motor encoders and the three
//! θ5 sensors, and the motors' torque constants (model.md §11).
//!
//! | symbol | field | meaning (SI) |
//! |--------|-------|--------------|
//! | N_j | [`EncoderMap::counts_per_turn`] | counts per turn of the sensor's shaft (after quadrature decoding) |
//! | g_j | [`EncoderMap::gear_ratio`] | sensor-shaft turns per joint turn |
//! | s_j | [`EncoderMap::sign`] | +1 or −1: the sensor counts up with the joint angle, or down |
//! | θ_0,j | [`EncoderMap::zero_offset`] | joint angle at count 0 (the calibrated offset), rad |
//! | k_t | [`EncoderMap::torque_constant`] | motor torque per ampere at the motor shaft, N·m/A |
//!
//! θ_j = s_j · 2π c_j / (N_j g_j) + θ_0,j for the count c_j of channel j (channels 0-5 the
//! motors in q_A order θ1¹, θ4¹, θ1², θ4², θ1³, θ4³; 6-8 the θ5 sensors of legs 1-3), and the
//! current of motor n for a joint torque T_n is I_n = T_n / (g_n k_t,n).
//!
//! The physical data hold what is not already in [`Motors`] ([`Encoders`]: signs, offsets, the
//! θ5 sensors' resolution, torque constants); [`EncoderMap::for_physical`] joins them with the
//! motors' `encoder_counts` and `gear_ratio`.

use super::physical::{num, Motors, Physical, ENCODER_CHANNELS as CHANNELS, MAX_ANGLE};
use crate::error::{Error, Result};
use std::f64::consts::PI;

fn bad(name: &'static str, value: String, expected: &'static str) -> Error {
    Error::InvalidPhysical {
        part: "encoders",
        name,
        value,
        expected,
    }
}

/// The encoder map of the nine channels and the six motors' torque constants, each entry
/// explicit (the C ABI's `PhEncoderMap`). Build it from the physical data with
/// [`EncoderMap::for_physical`]; every conversion checks it first ([`EncoderMap::validate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncoderMap {
    /// N_j, counts per sensor-shaft turn, per channel.
    pub counts_per_turn: [f64; 9],
    /// g_j, sensor-shaft turns per joint turn, per channel.
    pub gear_ratio: [f64; 9],
    /// s_j, +1 or −1, per channel.
    pub sign: [f64; 9],
    /// θ_0,j, joint angle at count 0, rad, per channel.
    pub zero_offset: [f64; 9],
    /// k_t per motor in q_A order, N·m/A at the motor shaft.
    pub torque_constant: [f64; 6],
}

impl EncoderMap {
    /// The map of a device's physical data: the motor channels' counts per turn and gear ratio
    /// from [`Motors::encoder_counts`] and [`Motors::gear_ratio`], the θ5 sensors', the signs,
    /// offsets and torque constants from [`Physical::encoders`].
    pub fn for_physical(p: &Physical) -> Self {
        let e = &p.encoders;
        let counts = Motors::per_motor(p.motors.encoder_counts);
        let gear = Motors::per_motor(p.motors.gear_ratio);
        EncoderMap {
            counts_per_turn: std::array::from_fn(
                |j| {
                    if j < 6 {
                        counts[j]
                    } else {
                        e.theta5_counts
                    }
                },
            ),
            gear_ratio: std::array::from_fn(|j| if j < 6 { gear[j] } else { e.theta5_gear_ratio }),
            sign: e.sign,
            zero_offset: e.zero_offset,
            torque_constant: Motors::per_motor(e.torque_constant),
        }
    }

    /// Every channel complete and valid: counts per turn finite in [1, 1e9] (inf is "not
    /// given": the map is incomplete), gear ratio in [1e-3, 1e4], sign ±1, offset finite
    /// within ±`MAX_ANGLE` (100 rad). The error names the field, the channel and the value.
    pub fn validate(&self) -> Result<()> {
        for (j, ch) in CHANNELS.iter().enumerate() {
            let c = self.counts_per_turn[j];
            if !(1.0..=1e9).contains(&c) {
                return Err(bad(
                    "counts_per_turn",
                    format!("{} ({ch})", num(c)),
                    "finite counts per turn in [1, 1e9] for every channel (the map is incomplete)",
                ));
            }
            let g = self.gear_ratio[j];
            if !(1e-3..=1e4).contains(&g) {
                return Err(bad(
                    "gear_ratio",
                    format!("{} ({ch})", num(g)),
                    "a ratio in [1e-3, 1e4] sensor turns per joint turn",
                ));
            }
            let s = self.sign[j];
            if s != 1.0 && s != -1.0 {
                return Err(bad("sign", format!("{} ({ch})", num(s)), "+1 or -1"));
            }
            let o = self.zero_offset[j];
            if !(o.is_finite() && o.abs() <= MAX_ANGLE) {
                return Err(bad(
                    "zero_offset",
                    format!("{} rad ({ch})", num(o)),
                    "a finite angle in [-100, 100] rad",
                ));
            }
        }
        Ok(())
    }

    /// Radians per count of each channel, s_j · 2π / (N_j g_j).
    fn scale(&self, j: usize) -> f64 {
        self.sign[j] * 2.0 * PI / (self.counts_per_turn[j] * self.gear_ratio[j])
    }

    /// The model's angles of the counts: q_A (θ1¹, θ4¹, θ1², θ4², θ1³, θ4³) and θ5 of legs 1-3,
    /// rad. Whole turns are kept (the servo wraps every closure residual to (−π, π]).
    pub fn counts_to_angles(&self, counts: &[i64; 9]) -> Result<([f64; 6], [f64; 3])> {
        self.validate()?;
        let a: [f64; 9] =
            std::array::from_fn(|j| counts[j] as f64 * self.scale(j) + self.zero_offset[j]);
        Ok(([a[0], a[1], a[2], a[3], a[4], a[5]], [a[6], a[7], a[8]]))
    }

    /// The counts (real-valued: round to read them as a sensor would) of the angles q_A and
    /// θ5, rad; the inverse of [`EncoderMap::counts_to_angles`].
    pub fn angles_to_counts(&self, q_a: &[f64; 6], theta5: &[f64; 3]) -> Result<[f64; 9]> {
        self.validate()?;
        Ok(std::array::from_fn(|j| {
            let a = if j < 6 { q_a[j] } else { theta5[j - 6] };
            (a - self.zero_offset[j]) / self.scale(j)
        }))
    }

    /// Motor currents of the joint torques T_A (q_A order, N·m): I_n = T_n / (g_n k_t,n), A.
    /// Every torque constant must be finite and > 0 (0 is "not given"), every torque finite.
    pub fn torques_to_currents(&self, torques: &[f64; 6]) -> Result<[f64; 6]> {
        for n in 0..6 {
            let kt = self.torque_constant[n];
            if !(kt.is_finite() && kt > 0.0 && kt <= 100.0) {
                return Err(bad(
                    "torque_constant",
                    format!("{} N·m/A ({})", num(kt), CHANNELS[n]),
                    "a torque constant in (0, 100] N·m/A for every motor",
                ));
            }
            let g = self.gear_ratio[n];
            if !(1e-3..=1e4).contains(&g) {
                return Err(bad(
                    "gear_ratio",
                    format!("{} ({})", num(g), CHANNELS[n]),
                    "a ratio in [1e-3, 1e4] motor turns per joint turn",
                ));
            }
            if !torques[n].is_finite() {
                return Err(Error::NonFinite {
                    name: "torques",
                    value: torques[n],
                });
            }
        }
        Ok(std::array::from_fn(|n| {
            torques[n] / (self.gear_ratio[n] * self.torque_constant[n])
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> EncoderMap {
        let mut p = Physical::example();
        p.encoders.theta5_counts = 4096.0;
        p.encoders.sign[1] = -1.0;
        p.encoders.zero_offset[0] = 0.25;
        p.encoders.torque_constant = [0.02, 0.05];
        EncoderMap::for_physical(&p)
    }

    #[test]
    fn counts_to_angles_by_hand_and_back() {
        let m = map();
        let counts = [500, 1000, -2000, 0, 40000, 7, 1024, -2048, 4096];
        let (q, t5) = m.counts_to_angles(&counts).unwrap();
        // By hand: 2000 counts per motor turn, 10:1 upper, 20:1 lower; θ5 4096 direct.
        let tau = 2.0 * PI;
        let want_q = [
            500.0 / 20000.0 * tau + 0.25,
            -1000.0 / 40000.0 * tau,
            -2000.0 / 20000.0 * tau,
            0.0,
            40000.0 / 20000.0 * tau,
            7.0 / 40000.0 * tau,
        ];
        let want_t5 = [tau / 4.0, -tau / 2.0, tau];
        for k in 0..6 {
            assert!(
                (q[k] - want_q[k]).abs() < 1e-15,
                "{k}: {} vs {}",
                q[k],
                want_q[k]
            );
        }
        for k in 0..3 {
            assert!((t5[k] - want_t5[k]).abs() < 1e-15);
        }
        let back = m.angles_to_counts(&q, &t5).unwrap();
        for j in 0..9 {
            assert!((back[j] - counts[j] as f64).abs() < 1e-9, "{j}");
        }
        // Currents: 0.5 N·m at the upper joint through 10:1 at 0.02 N·m/A is 2.5 A.
        let i = m
            .torques_to_currents(&[0.5, 1.0, 0.0, -2.0, 0.0, 0.0])
            .unwrap();
        assert!((i[0] - 2.5).abs() < 1e-15 && (i[1] - 1.0).abs() < 1e-15);
        assert!((i[3] + 2.0).abs() < 1e-15);
    }

    #[test]
    fn bad_maps_are_refused_naming_field_and_channel() {
        let incomplete = EncoderMap::for_physical(&Physical::example()); // θ5 counts inf
        let e = incomplete
            .counts_to_angles(&[0; 9])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("counts_per_turn") && e.contains("theta5_1"),
            "{e}"
        );
        let mut m = map();
        m.sign[4] = 0.5;
        let e = m.counts_to_angles(&[0; 9]).unwrap_err().to_string();
        assert!(
            e.contains("sign") && e.contains("theta1_3") && e.contains("0.5"),
            "{e}"
        );
        let mut m = map();
        m.torque_constant[2] = -0.1;
        let e = m.torques_to_currents(&[0.0; 6]).unwrap_err().to_string();
        assert!(e.contains("torque_constant") && e.contains("-0.1"), "{e}");
        let no_kt = EncoderMap::for_physical(&Physical::example());
        assert!(no_kt.torques_to_currents(&[0.0; 6]).is_err());
        let mut p = Physical::example();
        p.encoders.sign[7] = 0.0;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("encoders.sign"));
        p.encoders.sign[7] = 1.0;
        p.encoders.torque_constant = [-1.0, 0.1];
        assert!(p.validate().is_err());
    }
}
