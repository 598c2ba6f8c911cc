//! CIE colorimetric data: the 1931 2-degree observer and the standard illuminants, read from the
//! 1 nm tables in `data/` (their sources are named in `data/README.md` and in each file).

use std::str::FromStr;
use std::sync::OnceLock;

/// First and last wavelength of the CIE 1 nm tables used here.
pub const LAMBDA_MIN_NM: f64 = 360.0;
pub const LAMBDA_MAX_NM: f64 = 830.0;

/// The one observer this crate integrates against; named in LUT headers.
pub const OBSERVER: &str = "cie1931-2deg";

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Illuminant {
    D65,
    E,
    A,
}

impl Illuminant {
    pub const ALL: [Illuminant; 3] = [Illuminant::D65, Illuminant::E, Illuminant::A];

    pub fn name(self) -> &'static str {
        match self {
            Illuminant::D65 => "d65",
            Illuminant::E => "e",
            Illuminant::A => "a",
        }
    }

    /// Relative spectral power at `lambda_nm` (linear between the 1 nm rows).
    pub fn spd(self, lambda_nm: f64) -> f64 {
        match self {
            Illuminant::E => 1.0,
            Illuminant::D65 => tables().d65.at(lambda_nm)[0],
            Illuminant::A => tables().a.at(lambda_nm)[0],
        }
    }
}

impl FromStr for Illuminant {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Illuminant::ALL
            .into_iter()
            .find(|i| i.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown illuminant '{s}' (expected d65, e or a)"))
    }
}

impl std::fmt::Display for Illuminant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// CIE 1931 2-degree colour matching functions (x_bar, y_bar, z_bar) at `lambda_nm`.
pub fn cmf_xyz(lambda_nm: f64) -> [f64; 3] {
    tables().cmf.at(lambda_nm)
}

struct Tables {
    cmf: Table<3>,
    d65: Table<1>,
    a: Table<1>,
}

fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(|| Tables {
        cmf: Table::parse(include_str!("../data/cie_1931_2deg_xyz_1nm.csv")),
        d65: Table::parse(include_str!("../data/cie_d65_1nm.csv")),
        a: Table::parse(include_str!("../data/cie_a_1nm.csv")),
    })
}

/// Rows at every nanometre from LAMBDA_MIN_NM to LAMBDA_MAX_NM.
struct Table<const N: usize> {
    rows: Vec<[f64; N]>,
}

impl<const N: usize> Table<N> {
    /// The tables are compiled in, so a malformed one is a build defect: the unit tests below
    /// parse each, and a panic here names the row.
    fn parse(text: &str) -> Self {
        let mut rows = Vec::new();
        for line in text.lines().filter(|l| l.starts_with(|c: char| c.is_ascii_digit())) {
            let mut fields = line.split(',').map(|f| f.trim().parse::<f64>());
            let lambda = fields.next().and_then(Result::ok).expect("wavelength column");
            assert_eq!(
                lambda,
                LAMBDA_MIN_NM + rows.len() as f64,
                "CIE table rows must be 1 nm apart: {line}"
            );
            let mut row = [0.0; N];
            for v in row.iter_mut() {
                *v =
                    fields.next().and_then(Result::ok).unwrap_or_else(|| panic!("bad CIE table row: {line}"));
            }
            rows.push(row);
        }
        assert_eq!(rows.len(), (LAMBDA_MAX_NM - LAMBDA_MIN_NM) as usize + 1, "CIE table length");
        Table { rows }
    }

    /// Linear interpolation between rows; zero outside the table, as the CIE functions are.
    fn at(&self, lambda_nm: f64) -> [f64; N] {
        let x = lambda_nm - LAMBDA_MIN_NM;
        if !(0.0..=LAMBDA_MAX_NM - LAMBDA_MIN_NM).contains(&x) {
            return [0.0; N];
        }
        let i = (x.floor() as usize).min(self.rows.len() - 2);
        let t = x - i as f64;
        std::array::from_fn(|c| self.rows[i][c] * (1.0 - t) + self.rows[i + 1][c] * t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_parse_and_hit_reference_values() {
        // CIE 15:2004 Table T.4: y_bar(555) = 1.0, x_bar(600) = 1.0622; D65 and A are 100 at 560 nm.
        assert_eq!(cmf_xyz(555.0)[1], 1.0);
        assert!((cmf_xyz(600.0)[0] - 1.0622).abs() < 1e-12);
        assert_eq!(Illuminant::D65.spd(560.0), 100.0);
        assert_eq!(Illuminant::A.spd(560.0), 100.0);
        assert_eq!(cmf_xyz(300.0), [0.0; 3]);
    }

    #[test]
    fn illuminant_a_follows_its_planck_definition() {
        // CIE 15:2004 Eq. 3.1: S_A = 100 (560/l)^5 (e^{c2/(2848*560)} - 1) / (e^{c2/(2848 l)} - 1).
        let c2: f64 = 1.435e7;
        for l in (360..=830).step_by(7) {
            let l = l as f64;
            let planck = 100.0
                * (560.0 / l).powi(5)
                * ((c2 / (2848.0 * 560.0)).exp_m1() / (c2 / (2848.0 * l)).exp_m1());
            assert!((Illuminant::A.spd(l) - planck).abs() < 1e-3, "{l}");
        }
    }
}
