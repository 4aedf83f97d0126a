//! The standard atmosphere: air density, temperature and pressure against geometric altitude.
//!
//! Density below 32 km follows the paper's piecewise form of the US Standard Atmosphere 1976
//! (§3.1, the formula after Eq. 14; docs/model.md §2). That form is what the paper's designs were
//! computed with, so it is kept as printed, including its ≈0.9 % step at 11 km. Temperature and
//! pressure follow the full US-1976 model (geopotential layers up to 84.852 km); they are needed
//! for helium density when the gas is not at ambient temperature, and above 32 km density is
//! taken from them as p/(R·T). A wind profile that carries its own temperature and pressure may
//! replace this model (see [`crate::physics::environment`]).

/// Standard gravity, m/s² (docs/model.md §1).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;
/// Specific gas constant of dry air, J/(kg·K) (docs/model.md §2).
pub const DRY_AIR_GAS_CONSTANT_J_KG_K: f64 = 287.05;
/// Ratio of the molar masses of helium and air, dimensionless (4.002602 / 28.9644).
pub const HELIUM_TO_AIR_MOLAR_MASS_RATIO: f64 = 4.002602 / 28.9644;

/// Top of the paper's density form, m.
pub const PAPER_DENSITY_TOP_M: f64 = 32_000.0;
/// Altitudes where the paper's density form changes formula, m (the integrator stops there).
pub const DENSITY_BREAKPOINTS_M: [f64; 3] = [11_000.0, 20_000.0, PAPER_DENSITY_TOP_M];

/// Earth radius used by US-1976 for geopotential altitude, m.
const US1976_EARTH_RADIUS_M: f64 = 6_356_766.0;
/// g0·M/R* of US-1976, K/m.
const US1976_HYDROSTATIC_K_PER_M: f64 = 9.80665 * 0.028_964_4 / 8.314_459_8;

/// US-1976 layers: base geopotential altitude (m), base temperature (K), lapse rate (K/m),
/// base pressure (Pa).
const US1976_LAYERS: [(f64, f64, f64, f64); 7] = [
    (0.0, 288.15, -0.0065, 101_325.0),
    (11_000.0, 216.65, 0.0, 22_632.06),
    (20_000.0, 216.65, 0.001, 5_474.889),
    (32_000.0, 228.65, 0.0028, 868.0187),
    (47_000.0, 270.65, 0.0, 110.9063),
    (51_000.0, 270.65, -0.0028, 66.93887),
    (71_000.0, 214.65, -0.002, 3.956_420),
];

/// The state of the air at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirState {
    /// Air density, kg/m³.
    pub density_kg_m3: f64,
    /// Air temperature, K.
    pub temperature_k: f64,
    /// Air pressure, Pa.
    pub pressure_pa: f64,
}

/// Air density of the paper's form (docs/model.md §2), kg/m³, at geometric altitude `altitude_m`.
///
/// Above 32 km, where the paper's form ends, the US-1976 value p/(R·T) is returned.
pub fn paper_density_kg_m3(altitude_m: f64) -> f64 {
    paper_density_in_layer_kg_m3(paper_density_layer(altitude_m), altitude_m)
}

/// The layer of the paper's density form holding `altitude_m`: 0 up to 11 km, 1 up to 20 km,
/// 2 up to 32 km, 3 above.
pub fn paper_density_layer(altitude_m: f64) -> usize {
    DENSITY_BREAKPOINTS_M.partition_point(|&b| b < altitude_m)
}

/// The formula of density layer `layer` evaluated at `altitude_m`, even outside the layer: the
/// smooth extension an integrator step that overshoots a seam must see.
#[inline]
pub fn paper_density_in_layer_kg_m3(layer: usize, altitude_m: f64) -> f64 {
    let h = altitude_m;
    match layer {
        0 => 1.225 * (1.0 - 0.0065 * h / 288.15).powf(4.256),
        1 => 0.3672 * (-(h - 11_000.0) / 6341.62).exp(),
        2 => 0.0889 * (1.0 + 0.0010 * (h - 20_000.0) / 216.65).powf(-35.163),
        _ => us1976_pressure_pa(h) / (DRY_AIR_GAS_CONSTANT_J_KG_K * us1976_temperature_k(h)),
    }
}

/// Coefficients worked out of the local series of one density layer (degree up to
/// `LOCAL_SERIES_TERMS` − 1, the last one bounding the truncation).
const LOCAL_SERIES_TERMS: usize = 21;
/// Highest degree used (odd, so that the even and the odd chain have the same length).
const LOCAL_SERIES_DEGREE: usize = LOCAL_SERIES_TERMS - 2;
/// Largest |x| the local series is used for, whatever its truncation bound says.
const LOCAL_SERIES_MAX_X: f64 = 0.25;

/// One layer of the paper's density form expanded about a reference altitude h_r, for the
/// integrator's right-hand side: the same function as [`paper_density_in_layer_kg_m3`] (to within
/// a few units in the last place), without a `powf` or `exp` per evaluation.
///
/// Layers 0 and 2 have the form c·(1 + β·(h − h₀))^k, so ρ(h) = ρ(h_r)·(1 + x)^k with
/// x = β·(h − h_r)/(1 + β·(h_r − h₀)); layer 1 is c·exp(−(h − 11 km)/H), so ρ(h) = ρ(h_r)·eˣ with
/// x = −(h − h_r)/H. The factor is the binomial (or exponential) series in x to an odd degree
/// of at most 19, the lowest that is exact to 2⁻⁵³ over the piece ([`LayerDensity::within`]),
/// evaluated in two interleaved Horner chains (even and odd powers). Where |x| exceeds the
/// radius in which the first omitted term is below 2⁻⁵³ of the sum, or above 32 km, the layer's
/// formula itself is evaluated. A tether integrator step spans one wind-profile piece (usually
/// ≲ 5 km, |x| ≲ 0.03), so the formula is evaluated about once per piece.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerDensity {
    layer: usize,
    reference_m: f64,
    reference_kg_m3: f64,
    /// dx/dh, 1/m.
    x_per_m: f64,
    /// |x| up to which the series is used.
    x_max: f64,
    /// Degree of the series, odd.
    degree: usize,
}

/// (base altitude h₀ m, β 1/m, exponent k) of c·(1 + β·(h − h₀))^k for layers 0 and 2; for the
/// exponential layer 1, k = 0 marks the form c·exp(β·(h − h₀)).
const LAYER_FORMS: [(f64, f64, f64); 3] =
    [(0.0, -0.0065 / 288.15, 4.256), (11_000.0, -1.0 / 6341.62, 0.0), (20_000.0, 0.0010 / 216.65, -35.163)];

/// Coefficient `n` of the local series of layer form `(_, _, k)`: the binomial C(k, n), or 1/n!.
const fn series_coefficients(exponent: f64) -> [f64; LOCAL_SERIES_TERMS + 1] {
    let mut c = [0.0; LOCAL_SERIES_TERMS + 1];
    c[0] = 1.0;
    let mut n = 1;
    while n <= LOCAL_SERIES_TERMS {
        c[n] = if exponent == 0.0 { c[n - 1] / n as f64 } else { c[n - 1] * (exponent - (n - 1) as f64) / n as f64 };
        n += 1;
    }
    c
}

const LOCAL_SERIES_ALL: [[f64; LOCAL_SERIES_TERMS + 1]; 3] = [
    series_coefficients(LAYER_FORMS[0].2),
    series_coefficients(LAYER_FORMS[1].2),
    series_coefficients(LAYER_FORMS[2].2),
];

impl LayerDensity {
    /// Layer `layer` of the paper's form expanded about `reference_m`, m, to the highest degree.
    pub fn new(layer: usize, reference_m: f64) -> Self {
        Self::within(layer, reference_m, f64::INFINITY)
    }

    /// Layer `layer` expanded about `reference_m` for use within `span_m` of it: the lowest odd
    /// degree whose truncation is below 2⁻⁵³ over that span (fewer terms for a short piece), or
    /// the highest degree and its radius. Beyond the radius the formula itself is evaluated, so
    /// the span only decides the speed, never the value.
    pub fn within(layer: usize, reference_m: f64, span_m: f64) -> Self {
        let reference_kg_m3 = paper_density_in_layer_kg_m3(layer, reference_m);
        let unused = Self { layer, reference_m, reference_kg_m3, x_per_m: 0.0, x_max: -1.0, degree: 1 };
        let Some(&(base_m, beta_per_m, exponent)) = LAYER_FORMS.get(layer) else {
            return unused;
        };
        let x_per_m =
            if exponent == 0.0 { beta_per_m } else { beta_per_m / (1.0 + beta_per_m * (reference_m - base_m)) };
        // Where 1 + β·(h_r − h₀) is not positive (far outside the layer) use the formula.
        if !(x_per_m.is_finite() && reference_kg_m3.is_finite() && reference_kg_m3 > 0.0) {
            return unused;
        }
        let c = &LOCAL_SERIES_ALL[layer];
        // The first omitted term c_{d+1}·(x/0.8)^{d+1} below 2⁻⁵³ (the 0.8 covers the tail).
        let bound = f64::EPSILON / 2.0;
        let x_span = (span_m * x_per_m).abs();
        let ratio2 = (x_span / 0.8).powi(2);
        let mut power = ratio2;
        let mut degree = 1;
        while degree < LOCAL_SERIES_DEGREE && c[degree + 1].abs() * power > bound {
            degree += 2;
            power *= ratio2;
        }
        let x_max = if c[degree + 1].abs() * power <= bound {
            x_span
        } else {
            0.8 * (bound / c[degree + 1].abs()).powf(1.0 / (degree + 1) as f64)
        };
        Self { x_per_m, x_max: x_max.min(LOCAL_SERIES_MAX_X), degree, ..unused }
    }

    /// The layer expanded.
    pub fn layer(&self) -> usize {
        self.layer
    }

    /// Air density of the layer's formula at `altitude_m`, kg/m³.
    #[inline(always)]
    pub fn density_kg_m3(&self, altitude_m: f64) -> f64 {
        let x = (altitude_m - self.reference_m) * self.x_per_m;
        if x.is_nan() || x.abs() > self.x_max {
            return paper_density_in_layer_kg_m3(self.layer, altitude_m);
        }
        let c = &LOCAL_SERIES_ALL[self.layer];
        let x2 = x * x;
        // One straight-line chain per degree (a jump on the degree instead of a loop over it).
        macro_rules! by_degree {
            ($($degree:literal)*) => {
                match self.degree {
                    $($degree => horner_pairs::<{ usize::div_ceil($degree, 2) }>(c, x2),)*
                    _ => horner_pairs::<{ LOCAL_SERIES_DEGREE.div_ceil(2) }>(c, x2),
                }
            };
        }
        let (even, odd) = by_degree!(1 3 5 7 9 11 13 15 17);
        self.reference_kg_m3 * (even + x * odd)
    }
}

/// The even powers c_{2P−2} … c₀ and the odd powers c_{2P−1} … c₁ of a series in x², as two
/// independent Horner chains over the first `P` pairs of coefficients, unrolled.
#[inline(always)]
fn horner_pairs<const P: usize>(c: &[f64; LOCAL_SERIES_TERMS + 1], x2: f64) -> (f64, f64) {
    let (mut even, mut odd) = (0.0, 0.0);
    for pair in (0..P).rev() {
        even = even * x2 + c[2 * pair];
        odd = odd * x2 + c[2 * pair + 1];
    }
    (even, odd)
}

/// Geopotential altitude of US-1976, m, for geometric altitude `altitude_m`.
fn geopotential_altitude_m(altitude_m: f64) -> f64 {
    US1976_EARTH_RADIUS_M * altitude_m / (US1976_EARTH_RADIUS_M + altitude_m)
}

/// The US-1976 layer containing geopotential altitude `h_geo_m` (the lowest layer below 0).
fn us1976_layer(h_geo_m: f64) -> (f64, f64, f64, f64) {
    let mut layer = US1976_LAYERS[0];
    for candidate in US1976_LAYERS {
        if h_geo_m >= candidate.0 {
            layer = candidate;
        }
    }
    layer
}

/// US-1976 air temperature, K, at geometric altitude `altitude_m` (valid to 86 km).
pub fn us1976_temperature_k(altitude_m: f64) -> f64 {
    let h = geopotential_altitude_m(altitude_m);
    let (base_m, base_k, lapse_k_per_m, _) = us1976_layer(h);
    base_k + lapse_k_per_m * (h - base_m)
}

/// US-1976 air pressure, Pa, at geometric altitude `altitude_m` (valid to 86 km).
pub fn us1976_pressure_pa(altitude_m: f64) -> f64 {
    let h = geopotential_altitude_m(altitude_m);
    let (base_m, base_k, lapse_k_per_m, base_pa) = us1976_layer(h);
    if lapse_k_per_m == 0.0 {
        base_pa * (-US1976_HYDROSTATIC_K_PER_M * (h - base_m) / base_k).exp()
    } else {
        let temperature_k = base_k + lapse_k_per_m * (h - base_m);
        base_pa * (base_k / temperature_k).powf(US1976_HYDROSTATIC_K_PER_M / lapse_k_per_m)
    }
}

/// Geometric altitude, m, at which the US-1976 pressure is `pressure_pa` (between −1 and 86 km).
pub fn us1976_altitude_of_pressure_m(pressure_pa: f64) -> f64 {
    crate::numerics::roots::brent(|h| us1976_pressure_pa(h) - pressure_pa, -1_000.0, 86_000.0, 1e-6).unwrap_or(f64::NAN)
}

/// The standard air state (paper density, US-1976 temperature and pressure) at `altitude_m`.
pub fn standard_air(altitude_m: f64) -> AirState {
    AirState {
        density_kg_m3: paper_density_kg_m3(altitude_m),
        temperature_k: us1976_temperature_k(altitude_m),
        pressure_pa: us1976_pressure_pa(altitude_m),
    }
}

/// Helium density, kg/m³, in air of state `air` with gas superpressure `superpressure_pa` and gas
/// temperature `gas_temperature_k` (docs/model.md §2): ρ_he = (M_he/M_air)·ρ_air·(1 + Δp/p)·(T_air/T_gas).
pub fn helium_density_kg_m3(air: &AirState, superpressure_pa: f64, gas_temperature_k: f64) -> f64 {
    HELIUM_TO_AIR_MOLAR_MASS_RATIO
        * air.density_kg_m3
        * (1.0 + superpressure_pa / air.pressure_pa)
        * (air.temperature_k / gas_temperature_k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// (altitude m, paper density kg/m³ evaluated by hand from docs/model.md §2).
    const PAPER_DENSITY: [(f64, f64); 5] =
        [(0.0, 1.225), (11_000.0, 0.363_905), (11_000.000_001, 0.3672), (20_000.0, 0.088_829), (30_000.0, 0.018_189)];

    /// (geometric altitude m, temperature K, pressure Pa) from the published US-1976 tables.
    const US1976: [(f64, f64, f64); 4] = [
        (0.0, 288.150, 101_325.0),
        (11_000.0, 216.774, 22_699.9),
        (20_000.0, 216.650, 5_529.3),
        (30_000.0, 226.509, 1_197.0),
    ];

    #[test]
    fn paper_density_matches_hand_values() {
        for (h, rho) in PAPER_DENSITY {
            assert_relative_eq!(paper_density_kg_m3(h), rho, max_relative = 2e-5);
        }
    }

    #[test]
    fn layers_split_at_the_seams() {
        assert_eq!(paper_density_layer(11_000.0), 0);
        assert_eq!(paper_density_layer(11_000.001), 1);
        assert_eq!(paper_density_layer(20_000.0), 1);
        assert_eq!(paper_density_layer(32_000.0), 2);
        assert_eq!(paper_density_layer(32_000.1), 3);
        assert_eq!(paper_density_layer(-100.0), 0);
    }

    #[test]
    fn local_series_equals_the_layer_formula() {
        // Every layer, references across it, points up to several km away and beyond its seams.
        for (layer, low_m, high_m) in [(0, 0.0, 11_000.0), (1, 11_000.0, 20_000.0), (2, 20_000.0, 32_000.0)] {
            for reference_m in [low_m, 0.5 * (low_m + high_m), high_m] {
                let local = LayerDensity::new(layer, reference_m);
                let mut worst: f64 = 0.0;
                for k in -120..=120 {
                    let h = reference_m + 50.0 * k as f64;
                    let exact = paper_density_in_layer_kg_m3(layer, h);
                    worst = worst.max((local.density_kg_m3(h) - exact).abs() / exact);
                }
                // The formula's own rounding: (1 + β·Δh)^−35.163 multiplies the base's 1e-16 by 35.
                assert!(worst < 1e-14, "layer {layer} about {reference_m} m: {worst:e} relative");
            }
        }
        // Expanded for a short piece: a lower degree, the same values over the piece and (by the
        // formula) beyond it.
        for (layer, reference_m) in [(0, 5_000.0), (1, 19_000.0), (2, 30_000.0)] {
            let full = LayerDensity::new(layer, reference_m);
            for span_m in [300.0, 1_500.0, 5_000.0] {
                let local = LayerDensity::within(layer, reference_m, span_m);
                assert!(local.degree <= full.degree && local.degree % 2 == 1);
                for k in -40..=40 {
                    let h = reference_m + 0.05 * span_m * k as f64;
                    let exact = paper_density_in_layer_kg_m3(layer, h);
                    let error = (local.density_kg_m3(h) - exact).abs() / exact;
                    assert!(error < 1e-14, "layer {layer}, span {span_m} m, {h} m: {error:e}");
                }
            }
            assert!(LayerDensity::within(layer, reference_m, 300.0).degree < full.degree, "layer {layer}");
        }
        // Above 32 km the US-1976 value itself.
        let top = LayerDensity::new(3, 35_000.0);
        assert_eq!(top.density_kg_m3(36_000.0), paper_density_in_layer_kg_m3(3, 36_000.0));
    }

    #[test]
    fn us1976_temperature_and_pressure_match_tables() {
        for (h, t, p) in US1976 {
            assert_relative_eq!(us1976_temperature_k(h), t, max_relative = 1e-5);
            assert_relative_eq!(us1976_pressure_pa(h), p, max_relative = 1e-4);
        }
    }

    #[test]
    fn pressure_altitude_inverts_pressure() {
        for h in [0.0, 1440.0, 20_000.0, 31_000.0] {
            assert_relative_eq!(us1976_altitude_of_pressure_m(us1976_pressure_pa(h)), h, epsilon = 1e-4);
        }
    }

    #[test]
    fn paper_density_is_close_to_ideal_gas_us1976() {
        // The paper's fit differs from p/(R·T) by less than 2 % up to 32 km.
        for h in [0.0, 5_000.0, 11_000.0, 15_000.0, 20_000.0, 25_000.0, 30_000.0] {
            let ideal = us1976_pressure_pa(h) / (DRY_AIR_GAS_CONSTANT_J_KG_K * us1976_temperature_k(h));
            assert_relative_eq!(paper_density_kg_m3(h), ideal, max_relative = 0.02);
        }
    }

    #[test]
    fn helium_ratio_and_density() {
        assert_relative_eq!(HELIUM_TO_AIR_MOLAR_MASS_RATIO, 0.138_190, max_relative = 1e-5);
        let air = standard_air(30_000.0);
        let plain = helium_density_kg_m3(&air, 0.0, air.temperature_k);
        assert_relative_eq!(plain, 0.138_190 * air.density_kg_m3, max_relative = 1e-5);
        // 10 % superpressure and a gas 10 % warmer than the air cancel.
        let both = helium_density_kg_m3(&air, 0.1 * air.pressure_pa, 1.1 * air.temperature_k);
        assert_relative_eq!(both, plain, max_relative = 1e-12);
    }
}
