//! Physical constants and units shared by the engines, each with its source.

/// Standard acceleration of gravity g₀, m/s² (exact by definition: 3rd CGPM, 1901; ISO
/// 80000-3:2019, item 3-9.4). Accelerations "in g" divide by it; the quad-trap lab's frame
/// hangs in it.
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;

#[cfg(test)]
mod tests {
    #[test]
    fn standard_gravity_is_the_cgpm_value() {
        // 980.665 cm/s² (CGPM 1901): the constant is that value, not a rounding of it.
        assert_eq!(super::STANDARD_GRAVITY_M_S2 * 100.0, 980.665);
    }
}
