// Film colour by Belcour & Barla's analytic spectral integration, in f32: bake/MODEL.md Eq. 14-18
// for a film with air on both sides (r23 = -r12, so r123 = R12 and the round trip shifts no
// phase). L. Belcour and P. Barla, "A Practical Extension to Microfacet Theory for the Modeling of
// Varying Iridescence", ACM Transactions on Graphics 36(4), 2017. The f64 twin is `belcour_rgb` in
// bake/src/belcour.rs; the test `shader_twins::belcour_wgsl_constants_equal_the_rust_table`
// keeps the constants below equal to its `SENSITIVITY_FIT`, `HARMONICS` and XYZ-to-Rec.709
// matrix, and `shader_twins::belcour_shader_matches_the_f64_core` holds the two together.

// The paper's Gaussian fits of the colour matching functions' Fourier transforms (`evalSensitivity`
// in its supplemental code), in SI units: (val, pos, var) for X, Y, Z and X's second lobe, and the
// integral of y_bar in metres that normalises them (Eq. 17).
const BELCOUR_X_VAL: f32 = 5.4856e-13;
const BELCOUR_X_POS: f32 = 1.6810e6;
const BELCOUR_X_VAR: f32 = 4.3278e9;
const BELCOUR_Y_VAL: f32 = 4.4201e-13;
const BELCOUR_Y_POS: f32 = 1.7953e6;
const BELCOUR_Y_VAR: f32 = 9.3046e9;
const BELCOUR_Z_VAL: f32 = 5.2481e-13;
const BELCOUR_Z_POS: f32 = 2.2084e6;
const BELCOUR_Z_VAR: f32 = 6.6121e9;
const BELCOUR_X2_VAL: f32 = 9.7470e-14;
const BELCOUR_X2_POS: f32 = 2.2399e6;
const BELCOUR_X2_VAR: f32 = 4.5282e9;
const BELCOUR_Y_INTEGRAL_M: f32 = 1.0685e-7;
// Harmonics summed after the constant term, as the paper's code does.
const BELCOUR_HARMONICS: u32 = 3u;
// XYZ to linear Rec.709 with the white scaled to the equal-energy white of the CIE tables, by
// columns (the method integrates against the bare colour matching functions: illuminant E).
const BELCOUR_XYZ_TO_RGB: mat3x3<f32> = mat3x3<f32>(
    2.689444210, -1.022176980, 0.06120064878,
    -1.275761997, 1.978419794, -0.2244023789,
    -0.4137606478, 0.04382450551, 1.162812327,
);

// Eq. 16-17 with no phase shift: the fitted sensitivity S(D, 0) as XYZ, D in nm. The cosines take
// whole turns off first, so that their arguments stay within one period.
fn belcour_sensitivity(opd_nm: f32) -> vec3<f32> {
    let tau = 6.28318530717959;
    let opd_m = 1e-9 * opd_nm;
    let phase_sq = (tau * opd_m) * (tau * opd_m);
    let val = vec3<f32>(BELCOUR_X_VAL, BELCOUR_Y_VAL, BELCOUR_Z_VAL);
    let pos = vec3<f32>(BELCOUR_X_POS, BELCOUR_Y_POS, BELCOUR_Z_POS);
    let variance = vec3<f32>(BELCOUR_X_VAR, BELCOUR_Y_VAR, BELCOUR_Z_VAR);
    var xyz = val * sqrt(tau * variance) * cos(tau * fract(pos * opd_m)) * exp(-variance * phase_sq);
    xyz.x += BELCOUR_X2_VAL * sqrt(tau * BELCOUR_X2_VAR) * cos(tau * fract(BELCOUR_X2_POS * opd_m))
        * exp(-BELCOUR_X2_VAR * phase_sq);
    return xyz / BELCOUR_Y_INTEGRAL_M;
}

fn film_belcour(d_nm: f32, cos_theta: f32, eta_film: f32) -> vec3<f32> {
    let degenerate = film_degenerate(d_nm, cos_theta, eta_film);
    if degenerate.w == 1.0 {
        return degenerate.rgb;
    }
    let eta = eta_film;
    let c1 = cos_theta;
    let cos2_sq = film_cos2_sq(eta, c1);
    if cos2_sq < 0.0 {
        return vec3<f32>(1.0); // total internal reflection into the film, taken as total (R12 = 1)
    }
    let c2 = sqrt(cos2_sq);
    let r12 = film_r12(eta, c1, c2);
    // Eq. 14 for s (x) and p (y) with R23 = R12: C0 = 2 R12 / (1 + R12), C_m = -T121 R12^m / (1 + R12).
    let r = r12 * r12;
    let c0 = 2.0 * r / (1.0 + r);
    var c_m = -(1.0 - r) * r / (1.0 + r);
    // Eq. 15.
    let opd_nm = 2.0 * eta * d_nm * c2;
    var xyz = vec3<f32>(0.0);
    for (var m = 1u; m <= BELCOUR_HARMONICS; m++) {
        // Eq. 18: 2 C_m S(m D) for each polarisation, averaged; S is the same for both (phi = 0).
        xyz += (c_m.x + c_m.y) * belcour_sensitivity(f32(m) * opd_nm);
        c_m *= r;
    }
    return vec3<f32>(0.5 * (c0.x + c0.y)) + BELCOUR_XYZ_TO_RGB * xyz;
}
