//! The Sun's direction from a date: shared by the workbenches that need it (the joint's sun
//! tracking today; the environment's eclipses next), so that no engine imports another for
//! it.

/// Julian date at 0h UTC of a Gregorian calendar date (Fliegel & Van Flandern 1968,
/// Communications of the ACM 11(10) 657, integer arithmetic).
pub fn julian_date(year: i32, month: u32, day: u32) -> f64 {
    let (y, m, day) = (year as i64, month as i64, day as i64);
    let a = (14 - m) / 12;
    let yy = y + 4800 - a;
    let mm = m + 12 * a - 3;
    let jdn = day + (153 * mm + 2) / 5 + 365 * yy + yy / 4 - yy / 100 + yy / 400 - 32045;
    jdn as f64 - 0.5
}

/// Sun right ascension and declination (rad) by the Astronomical Almanac's low-precision
/// formulas (section C, "Sun"; good to ≈0.01° over 1950-2050).
pub fn sun_ra_dec(jd: f64) -> (f64, f64) {
    let n = jd - 2_451_545.0;
    let l = (280.460 + 0.985_647_4 * n).to_radians();
    let g = (357.528 + 0.985_600_3 * n).to_radians();
    let lambda = l + (1.915 * g.sin() + 0.020 * (2.0 * g).sin()).to_radians();
    let eps = (23.439 - 0.000_000_4 * n).to_radians();
    let ra = (eps.cos() * lambda.sin()).atan2(lambda.cos());
    let dec = (eps.sin() * lambda.sin()).asin();
    (ra, dec)
}

/// β angle (rad), the Sun's elevation above an orbit plane, from the orbit's inclination and
/// RAAN and the Sun's RA/Dec (rad): sin β = cos δ sin i sin(Ω − α) + sin δ cos i.
pub fn beta_angle(incl: f64, raan: f64, ra: f64, dec: f64) -> f64 {
    (dec.cos() * incl.sin() * (raan - ra).sin() + dec.sin() * incl.cos()).asin()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn julian_date_of_the_j2000_day() {
        // J2000.0 is JD 2451545.0 at 12h TT on 2000-01-01, so 0h UTC is 2451544.5.
        assert_eq!(julian_date(2000, 1, 1), 2_451_544.5);
        // Meeus, Astronomical Algorithms, example 7.a: 1957 October 4.81 is JD 2436116.31.
        assert_eq!(julian_date(1957, 10, 4), 2_436_115.5);
    }

    #[test]
    fn sun_at_the_equinox_and_solstice() {
        // 2000-03-20 07:35 UTC equinox: declination ≈ 0 within the day's 0.4°.
        let (_, dec) = sun_ra_dec(julian_date(2000, 3, 20) + 0.316);
        assert!(dec.to_degrees().abs() < 0.02, "{}", dec.to_degrees());
        // June solstice: declination = obliquity 23.44° within 0.01°.
        let (_, dec) = sun_ra_dec(julian_date(2000, 6, 21) + 0.07);
        assert!(
            (dec.to_degrees() - 23.439).abs() < 0.01,
            "{}",
            dec.to_degrees()
        );
    }
}
