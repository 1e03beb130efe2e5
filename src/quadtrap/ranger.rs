//! The autonomous capture control system's proximity sensor (report A 5.7.3): a Sharp
//! GP2Y0A02YK infrared ranger on the launch pad, read by the HC12 MCU, which fires the
//! solenoids when the payload's aft end is read at a preset range.
//!
//! Sensor model (estimates where the report is silent; the datasheet is not in the text):
//! - Output voltage against distance d (cm): the widely used fit `d = 60.374 V^-1.16`, i.e.
//!   `V = (d / 60.374)^(-1/1.16)`, over the rated 20-150 cm. It gives 0.456 V at 150 cm and a
//!   20-150 cm swing of 2.13 V (the datasheet's typicals are about 0.4 V and 2.05 V).
//! - Below 20 cm the output is not rated: it peaks (2.8 V at 15 cm, estimate) and folds back
//!   towards 0.3 V at contact, so a payload sitting on the pad reads as *far*.
//! - One measurement every `period_s` (datasheet 38.3 ± 9.6 ms); the output holds the last
//!   measurement, taken at the middle of its period; the first measurement's phase is random.
//! - White output noise `noise_v` (estimate 0.02 V rms) and the MCU's ADC quantisation (the
//!   HC12's 8-bit ATD on a 5 V reference: 19.5 mV per count).
//! - The MCU converts a reading to range with the inverse fit, treating readings outside
//!   20-150 cm as out of range, and fires on the first reading at or beyond the preset range
//!   that follows a reading below it (a rising crossing): a rule that does not fire on the
//!   fold-back of a payload still on the pad.

use serde::{Deserialize, Serialize};

use super::contact::nonneg;
use crate::validate::{Checker, Validate};

/// Rated range of the GP2Y0A02YK, m.
pub const RANGE_MIN_M: f64 = 0.20;
pub const RANGE_MAX_M: f64 = 1.50;

/// The IR ranger and the MCU's firing rule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ranger {
    /// Preset range at which the MCU fires, m (within the sensor's 0.20-1.50 m).
    pub threshold_m: f64,
    /// Measurement period, s. Default 0.0383 (datasheet typical).
    #[serde(default = "default_period")]
    pub period_s: f64,
    /// Output noise, V rms. Default 0.02 (estimate).
    #[serde(default = "default_noise")]
    pub noise_v: f64,
    /// ADC resolution, bits. Default 8 (HC12 ATD).
    #[serde(default = "default_bits")]
    pub adc_bits: u32,
    /// ADC reference, V. Default 5.
    #[serde(default = "default_vref")]
    pub adc_ref_v: f64,
}

fn default_period() -> f64 {
    0.0383
}
fn default_noise() -> f64 {
    0.02
}
fn default_bits() -> u32 {
    8
}
fn default_vref() -> f64 {
    5.0
}

impl Validate for Ranger {
    fn validate(&self, c: &mut Checker) {
        if !(self.threshold_m.is_finite()
            && (RANGE_MIN_M..=RANGE_MAX_M).contains(&self.threshold_m))
        {
            c.fail(
                "threshold_m",
                format!("is {} m", self.threshold_m),
                format!("a range within the GP2Y0A02YK's rated {RANGE_MIN_M}-{RANGE_MAX_M} m"),
                "outside 20-150 cm the sensor's reading is not defined (below 20 cm it folds \
                 back and reads as far)",
            );
        }
        c.finite_in("period_s", self.period_s, 1e-3, 1.0, "s");
        nonneg(c, "noise_v", self.noise_v, "V");
        if !(4..=16).contains(&self.adc_bits) {
            c.fail(
                "adc_bits",
                format!("is {}", self.adc_bits),
                "an integer in 4..=16",
                "the HC12's ATD is 8-bit",
            );
        }
        c.finite_in("adc_ref_v", self.adc_ref_v, 1.0, 10.0, "V");
    }
}

/// Output voltage for a target at `d_m` metres (noise-free).
pub fn voltage(d_m: f64) -> f64 {
    let d = (d_m * 100.0).max(0.0);
    const PEAK_CM: f64 = 15.0;
    const PEAK_V: f64 = 2.8;
    const CONTACT_V: f64 = 0.3;
    if d >= 20.0 {
        (d / 60.374).powf(-1.0 / 1.16)
    } else if d >= PEAK_CM {
        let v20 = (20.0f64 / 60.374).powf(-1.0 / 1.16);
        PEAK_V + (v20 - PEAK_V) * (d - PEAK_CM) / (20.0 - PEAK_CM)
    } else {
        CONTACT_V + (PEAK_V - CONTACT_V) * d / PEAK_CM
    }
}

/// The MCU's range for a reading `v` volts: `Some(m)` within 20-150 cm, `None` outside.
pub fn range_of(v: f64) -> Option<f64> {
    if v <= 0.0 {
        return None;
    }
    let d_cm = 60.374 * v.powf(-1.16);
    let d = d_cm / 100.0;
    // A small tolerance so that exact band edges count as in range.
    if (RANGE_MIN_M - 1e-9..=RANGE_MAX_M + 1e-9).contains(&d) {
        Some(d)
    } else {
        None
    }
}

impl Ranger {
    /// The ADC reading of voltage `v` (quantised to the converter's counts, clipped to its
    /// reference).
    pub fn quantise(&self, v: f64) -> f64 {
        let counts = (1u64 << self.adc_bits) as f64;
        let lsb = self.adc_ref_v / counts;
        (v / lsb).round().clamp(0.0, counts - 1.0) * lsb
    }
}

/// The MCU's firing rule over successive readings (a rising crossing of the preset range).
#[derive(Clone, Debug, Default)]
pub struct FiringRule {
    seen_below: bool,
}

impl FiringRule {
    /// Feed one reading; true when the MCU fires on it.
    pub fn feed(&mut self, range: Option<f64>, threshold: f64) -> bool {
        match range {
            Some(d) if d < threshold => {
                self.seen_below = true;
                false
            }
            Some(_) => self.seen_below,
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curve_inverts_in_band_and_folds_back_below_it() {
        for d in [0.2, 0.35, 0.6, 1.0, 1.5] {
            let r = range_of(voltage(d)).unwrap();
            assert!((r - d).abs() < 1e-9 * d.max(1.0), "{d} -> {r}");
        }
        // Datasheet typicals (estimates of the fit's accuracy): 0.4 V at 150 cm, 2.05 V swing.
        assert!((voltage(1.5) - 0.456).abs() < 2e-3);
        assert!((voltage(0.2) - voltage(1.5) - 2.13).abs() < 1e-2);
        // The fold-back: a covered sensor reads far (out of band), 10 cm reads like ~23 cm.
        assert!(range_of(voltage(0.0)).is_none());
        let near = range_of(voltage(0.10));
        assert!(near.is_some_and(|r| r > 0.2 && r < 0.3), "{near:?}");
    }

    #[test]
    fn rule_needs_a_rising_crossing() {
        let mut f = FiringRule::default();
        // Covered sensor (out of range), then readings while the payload rises.
        assert!(!f.feed(None, 1.0));
        assert!(!f.feed(Some(1.3), 1.0)); // far before any near reading: no fire
        assert!(!f.feed(Some(0.4), 1.0));
        assert!(!f.feed(Some(0.8), 1.0));
        assert!(f.feed(Some(1.05), 1.0));
    }

    #[test]
    fn quantisation_is_8_bit_on_5_v() {
        let r = Ranger {
            threshold_m: 1.0,
            period_s: default_period(),
            noise_v: 0.0,
            adc_bits: 8,
            adc_ref_v: 5.0,
        };
        let lsb: f64 = 5.0 / 256.0;
        assert!((r.quantise(1.0) - (1.0 / lsb).round() * lsb).abs() < 1e-15);
        assert_eq!(r.quantise(-1.0), 0.0);
        assert!((r.quantise(9.0) - 255.0 * lsb).abs() < 1e-12);
    }
}
