//! Fresnel amplitude coefficients at a planar interface (MODEL.md, Eq. 1-3).
//!
//! Angles travel through the stack as cosines. Where Snell's law has no real solution the cosine
//! is imaginary (evanescent wave) and the coefficients become complex, which is how total internal
//! reflection falls out of the same formulas.

use num_complex::Complex64;

/// Cosine of the propagation angle in a medium of index `eta_j`, for a ray that has cosine
/// `cos_theta_1` in the medium of index `eta_1` (Snell's invariant eta sin(theta), Eq. 1).
/// The evanescent branch takes a positive imaginary part, so that e^{i delta} decays with depth.
pub fn cos_theta_in(eta_1: f64, cos_theta_1: f64, eta_j: f64) -> Complex64 {
    if eta_j == eta_1 {
        // Exactly: no refraction, so equal indices give exactly no interface.
        return Complex64::new(cos_theta_1, 0.0);
    }
    let sin2_theta_1 = (1.0 - cos_theta_1 * cos_theta_1).max(0.0);
    let cos2_theta_j = 1.0 - (eta_1 / eta_j).powi(2) * sin2_theta_1;
    if cos2_theta_j >= 0.0 {
        Complex64::new(cos2_theta_j.sqrt(), 0.0)
    } else {
        Complex64::new(0.0, (-cos2_theta_j).sqrt())
    }
}

/// Amplitude reflection coefficients (r_s, r_p) from medium i into medium t (Eq. 2, 3).
/// The sign convention makes r_ti = -r_it for both polarisations, which the Airy sum relies on.
pub fn fresnel_r(
    eta_i: f64,
    cos_theta_i: Complex64,
    eta_t: f64,
    cos_theta_t: Complex64,
) -> (Complex64, Complex64) {
    let r_s = ratio(eta_i * cos_theta_i - eta_t * cos_theta_t, eta_i * cos_theta_i + eta_t * cos_theta_t);
    let r_p = ratio(eta_t * cos_theta_i - eta_i * cos_theta_t, eta_t * cos_theta_i + eta_i * cos_theta_t);
    (r_s, r_p)
}

/// num/den, with 0/0 (grazing incidence on an interface between equal indices) read as "no
/// interface": the limit of the coefficient as the indices approach each other.
fn ratio(num: Complex64, den: Complex64) -> Complex64 {
    if den.norm_sqr() == 0.0 {
        Complex64::new(0.0, 0.0)
    } else {
        num / den
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_glass_reflects_four_percent() {
        // Hecht, Optics, 5th ed., Sec. 4.6.2: R = ((n - 1) / (n + 1))^2 = 0.04 for n = 1.5.
        let one = Complex64::new(1.0, 0.0);
        let (r_s, r_p) = fresnel_r(1.0, one, 1.5, one);
        assert!((r_s.norm_sqr() - 0.04).abs() < 1e-15);
        assert!((r_p.norm_sqr() - 0.04).abs() < 1e-15);
    }

    #[test]
    fn brewster_angle_extinguishes_p() {
        // tan(theta_B) = n2 / n1 (Hecht, Sec. 8.6.1).
        let theta_b = 1.5f64.atan();
        let cos_i = theta_b.cos();
        let cos_t = cos_theta_in(1.0, cos_i, 1.5);
        let (r_s, r_p) = fresnel_r(1.0, Complex64::new(cos_i, 0.0), 1.5, cos_t);
        assert!(r_p.norm() < 1e-15, "r_p = {r_p}");
        assert!(r_s.norm() > 0.1);
    }

    #[test]
    fn beyond_the_critical_angle_reflection_is_total() {
        let cos_i = 0.3; // well past the critical angle of glass to air
        let cos_t = cos_theta_in(1.5, cos_i, 1.0);
        assert!(cos_t.re == 0.0 && cos_t.im > 0.0);
        let (r_s, r_p) = fresnel_r(1.5, Complex64::new(cos_i, 0.0), 1.0, cos_t);
        assert!((r_s.norm() - 1.0).abs() < 1e-14);
        assert!((r_p.norm() - 1.0).abs() < 1e-14);
    }
}
