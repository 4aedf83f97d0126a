//! The standard atmosphere: air density, temperature and pressure against geometric altitude.
//!
//! Density below 32 km follows the paper's piecewise form of the US Standard Atmosphere 1976
//! (§3.1, the formula after Eq. 14; docs/model.md §2). That form is what the paper's designs were
//! computed with, so it is kept as printed, including its ≈0.9 % step at 11 km. Temperature and
//! pressure follow the full US-1976 model (geopotential layers up to 84.852 km); they are needed
//! for helium density when the gas is not at ambient temperature, and above 32 km density is
//! taken from them as p/(R·T). A wind profile that carries its own temperature and pressure may
//! replace this model (see [`crate::physics::environment`]).

use crate::numerics::mul_add;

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

/// Coefficients of the layer series worked out (degrees 0 … `LOCAL_SERIES_TERMS`).
const LOCAL_SERIES_TERMS: usize = 21;
/// Most coefficient pairs of a piece's polynomial: degree up to 2·8 − 1 = 15 (a wider piece is
/// shortened from below until it fits). Eight: the evaluation's Estrin scheme is written out for
/// it.
const PIECE_MAX_PAIRS: usize = 8;
/// Largest |x| over a piece (the binomial series converges for |x| < 1).
const LOCAL_SERIES_MAX_X: f64 = 0.5;
/// Widest altitude range one polynomial is built for, m (an unbounded piece is cut to it).
const PIECE_MAX_SPAN_M: f64 = 8_000.0;
/// Halvings of the range tried before the formula is used throughout.
const PIECE_SHRINKS: usize = 12;

/// One layer of the paper's density form as a polynomial in altitude over one piece of the
/// tether integration, for the integrator's right-hand side: the same function as
/// [`paper_density_in_layer_kg_m3`] over the piece (to within a few units in the last place:
/// ≤ 1e-15 relative in layers 0 and 1, ≤ 6e-15 in layer 2, where the formula's own rounding is
/// amplified by its exponent −35), without a `powf` or `exp` per evaluation.
///
/// Layers 0 and 2 have the form c·(1 + β·(h − h₀))^k, so ρ(h) = ρ(h_c)·(1 + x)^k with
/// x = β·(h − h_c)/(1 + β·(h_c − h₀)); layer 1 is c·exp(−(h − 11 km)/H), so ρ(h) = ρ(h_c)·eˣ with
/// x = −(h − h_c)/H. The expansion point h_c is the middle of the altitude range [h_c − r, h_c + r]
/// the polynomial is built for ([`LayerDensity::over`]), so |x| ≤ s = |dx/dh|·r. The factor is
/// the binomial (or exponential) series in x to the lowest odd degree 2P − 1 ≤ 15 whose
/// remainder is below 2⁻⁵³ of the smallest value over the range; its terms, times ρ(h_c), are
/// stored as the coefficients of a polynomial in t = h − h_c, m, in P aligned pairs
/// (c₂ⱼ, c₂ⱼ₊₁), zero above the degree, and evaluated in t² by Estrin's scheme over all eight
/// pairs (the even and the odd powers side by side, a two-lane multiply and add per pair), then
/// even + t·odd. Outside the range, or above 32 km, the layer's formula itself is evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerDensity {
    /// (c₂ⱼ, c₂ⱼ₊₁), coefficients of t²ʲ and t²ʲ⁺¹, kg/m³/mⁿ (zero above the degree).
    pairs: [CoefficientPair; PIECE_MAX_PAIRS],
    /// h_c, m.
    center_m: f64,
    /// r², m²: the polynomial is used where (h − h_c)² ≤ r² (negative: never).
    radius_squared_m2: f64,
    /// Number of pairs used less one, P − 1.
    top_pair: usize,
    layer: usize,
}

/// Two coefficients side by side, aligned for a packed load.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(16))]
struct CoefficientPair([f64; 2]);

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

/// Entry `m` bounds the ratio |c_{j+1}/c_j| of consecutive series coefficients for every j ≥ m:
/// |k − j|/(j + 1) is largest at j = m or tends to 1 (binomial), and 1/(j + 1) ≤ 1/(m + 1)
/// (exponential). The remainder after degree n is then at most
/// |c_{n+1}|·s^{n+1}/(1 − s·g_{n+1}).
const fn tail_ratios(exponent: f64) -> [f64; LOCAL_SERIES_TERMS + 1] {
    let mut g = [0.0; LOCAL_SERIES_TERMS + 1];
    let mut m = 0;
    while m <= LOCAL_SERIES_TERMS {
        let first = (exponent - m as f64).abs() / (m + 1) as f64;
        let limit = if exponent == 0.0 { 0.0 } else { 1.0 };
        g[m] = if first > limit { first } else { limit };
        m += 1;
    }
    g
}

const LOCAL_SERIES_ALL: [[f64; LOCAL_SERIES_TERMS + 1]; 3] = [
    series_coefficients(LAYER_FORMS[0].2),
    series_coefficients(LAYER_FORMS[1].2),
    series_coefficients(LAYER_FORMS[2].2),
];

/// |c_n|.
const fn magnitudes(series: [f64; LOCAL_SERIES_TERMS + 1]) -> [f64; LOCAL_SERIES_TERMS + 1] {
    let mut magnitudes = series;
    let mut n = 0;
    while n <= LOCAL_SERIES_TERMS {
        magnitudes[n] = magnitudes[n].abs();
        n += 1;
    }
    magnitudes
}

const SERIES_MAGNITUDES_ALL: [[f64; LOCAL_SERIES_TERMS + 1]; 3] =
    [magnitudes(LOCAL_SERIES_ALL[0]), magnitudes(LOCAL_SERIES_ALL[1]), magnitudes(LOCAL_SERIES_ALL[2])];

const TAIL_RATIOS_ALL: [[f64; LOCAL_SERIES_TERMS + 1]; 3] =
    [tail_ratios(LAYER_FORMS[0].2), tail_ratios(LAYER_FORMS[1].2), tail_ratios(LAYER_FORMS[2].2)];

impl LayerDensity {
    /// Layer `layer` as a polynomial over the altitudes `low_m` … `high_m`, m (the range a piece's
    /// steps evaluate), expanded about its middle to the lowest odd degree exact to 2⁻⁵³ there.
    /// A range too wide for degree 15 (or unbounded below) is shortened from below, so that the
    /// polynomial covers its top, where the integration enters. Outside the range covered the
    /// formula itself is evaluated, so the range only decides the speed, never the value; for an
    /// empty or NaN range, or above 32 km, the formula is used throughout.
    pub fn over(layer: usize, low_m: f64, high_m: f64) -> Self {
        let mut density = Self {
            pairs: [CoefficientPair([0.0; 2]); PIECE_MAX_PAIRS],
            center_m: high_m,
            radius_squared_m2: -1.0,
            top_pair: 0,
            layer,
        };
        let Some(&(base_m, beta_per_m, exponent)) = LAYER_FORMS.get(layer) else {
            return density;
        };
        let (series, magnitudes, tail) =
            (&LOCAL_SERIES_ALL[layer], &SERIES_MAGNITUDES_ALL[layer], &TAIL_RATIOS_ALL[layer]);
        // The factor stays above 1 − κ·s/(1 − s) over the range (κ = |k|, or 1 for eˣ).
        let kappa = if exponent == 0.0 { 1.0 } else { exponent.abs() };
        let mut low_m = low_m.max(high_m - PIECE_MAX_SPAN_M);
        for _ in 0..PIECE_SHRINKS {
            let center_m = 0.5 * (low_m + high_m);
            let radius_m = 0.5 * (high_m - low_m);
            if radius_m.is_nan() || radius_m < 0.0 {
                return density;
            }
            let x_per_m =
                if exponent == 0.0 { beta_per_m } else { beta_per_m / (1.0 + beta_per_m * (center_m - base_m)) };
            let s = (x_per_m * radius_m).abs();
            let least = 1.0 - kappa * s / (1.0 - s);
            // Else (or if no degree up to 15 suffices) the range is halved, keeping its top.
            if s <= LOCAL_SERIES_MAX_X && least >= 0.25 {
                // The fewest pairs P whose remainder after degree 2P − 1,
                // |c_2P|·s^2P/(1 − s·g_2P), is below 2⁻⁵³ of the least value.
                let bound = least * (f64::EPSILON / 2.0);
                let (bound_s, s2) = (bound * s, s * s);
                let mut power = s2;
                let mut pair_count = 0;
                for pairs in 1..=PIECE_MAX_PAIRS {
                    if magnitudes[2 * pairs] * power + bound_s * tail[2 * pairs] <= bound {
                        pair_count = pairs;
                        break;
                    }
                    power *= s2;
                }
                if pair_count > 0 {
                    let center_kg_m3 = paper_density_in_layer_kg_m3(layer, center_m);
                    if !(center_kg_m3.is_finite() && center_kg_m3 > 0.0) {
                        return density;
                    }
                    let (mut scale, x2_per_m2) = (center_kg_m3, x_per_m * x_per_m);
                    for (j, pair) in density.pairs.iter_mut().enumerate().take(pair_count) {
                        *pair = CoefficientPair([series[2 * j] * scale, series[2 * j + 1] * scale * x_per_m]);
                        scale *= x2_per_m2;
                    }
                    density.center_m = center_m;
                    density.radius_squared_m2 = radius_m * radius_m;
                    density.top_pair = pair_count - 1;
                    return density;
                }
            }
            low_m = high_m - radius_m;
        }
        density
    }

    /// The layer expanded.
    pub fn layer(&self) -> usize {
        self.layer
    }

    /// Degree of the polynomial, odd (0 when the formula is used throughout).
    pub fn degree(&self) -> usize {
        if self.range_m().is_some() {
            2 * self.top_pair + 1
        } else {
            0
        }
    }

    /// The altitudes where the polynomial is used, m (`None` where the formula is used throughout).
    pub fn range_m(&self) -> Option<(f64, f64)> {
        let radius_m = self.radius_squared_m2.sqrt();
        (radius_m >= 0.0).then_some((self.center_m - radius_m, self.center_m + radius_m))
    }

    /// Air density of the layer's formula at `altitude_m`, kg/m³.
    #[inline(always)]
    pub fn density_kg_m3(&self, altitude_m: f64) -> f64 {
        self.density_with::<false>(altitude_m)
    }

    /// [`density_kg_m3`](Self::density_kg_m3); `FUSED`: with fused multiply-adds (only in code
    /// compiled for a CPU with FMA, [`mul_add`]).
    #[inline(always)]
    pub(crate) fn density_with<const FUSED: bool>(&self, altitude_m: f64) -> f64 {
        let t = altitude_m - self.center_m;
        let t2 = t * t;
        // One comparison, false for a NaN altitude too (`is_nan() ||` would be a second).
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(t2 <= self.radius_squared_m2) {
            return self.formula_kg_m3(altitude_m);
        }
        let [even, odd] = pairs_estrin::<FUSED>(&self.pairs, t2);
        mul_add::<FUSED>(t, odd, even)
    }

    /// The layer's formula, outside the polynomial's range: out of line and cold, so that the
    /// stages that inline [`density_with`](Self::density_with) stay small.
    #[cold]
    #[inline(never)]
    fn formula_kg_m3(&self, altitude_m: f64) -> f64 {
        paper_density_in_layer_kg_m3(self.layer, altitude_m)
    }
}

/// The even and the odd coefficients as two polynomials in u = t², side by side (a packed
/// multiply and add per pair), by Estrin's scheme over all eight pairs (those above the degree
/// are zero): three levels of independent products instead of a chain of seven, so the
/// density is ready early in the right-hand side, and no jump on the degree.
#[inline(always)]
fn pairs_estrin<const FUSED: bool>(c: &[CoefficientPair; PIECE_MAX_PAIRS], u: f64) -> [f64; 2] {
    const _: () = assert!(PIECE_MAX_PAIRS == 8, "the scheme below is written out for eight pairs");
    let fold = |[low_even, low_odd]: [f64; 2], [high_even, high_odd]: [f64; 2], x: f64| {
        [mul_add::<FUSED>(x, high_even, low_even), mul_add::<FUSED>(x, high_odd, low_odd)]
    };
    let (u2, c) = (u * u, c.map(|pair| pair.0));
    let u4 = u2 * u2;
    let (q0, q1, q2, q3) = (fold(c[0], c[1], u), fold(c[2], c[3], u), fold(c[4], c[5], u), fold(c[6], c[7], u));
    fold(fold(q0, q1, u2), fold(q2, q3, u2), u4)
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

    /// Largest relative difference between `local` and the layer's formula at `count` + 1 points
    /// evenly spread over `low_m` … `high_m`.
    fn worst_relative_error(local: &LayerDensity, low_m: f64, high_m: f64, count: usize) -> f64 {
        let mut worst: f64 = 0.0;
        for i in 0..=count {
            let h = low_m + (high_m - low_m) * i as f64 / count as f64;
            let exact = paper_density_in_layer_kg_m3(local.layer(), h);
            worst = worst.max((local.density_kg_m3(h) - exact).abs() / exact);
        }
        worst
    }

    #[test]
    fn piece_polynomial_equals_the_layer_formula() {
        // Every layer, ranges from 1 m to the widest across it and beyond its seams, points over
        // the range and (by the formula) several km beyond it.
        for (layer, low_m, high_m) in [(0, -500.0, 11_000.0), (1, 11_000.0, 20_000.0), (2, 20_000.0, 32_000.0)] {
            for top_m in [low_m, 0.3 * low_m + 0.7 * high_m, high_m] {
                for depth_m in [1.0, 250.0, 1_000.0, 2_500.0, 4_400.0, 8_000.0, 20_000.0] {
                    let local = LayerDensity::over(layer, top_m - depth_m, top_m);
                    let (from_m, to_m) = local.range_m().expect("a polynomial");
                    assert!(local.degree() < 2 * PIECE_MAX_PAIRS, "layer {layer}: degree {}", local.degree());
                    // The top is covered; the bottom unless the range was too wide for the degree.
                    assert!(from_m <= to_m && (to_m - top_m).abs() <= 1e-9 && from_m >= top_m - depth_m - 1e-9);
                    let over = worst_relative_error(&local, from_m, to_m, 400);
                    let around = worst_relative_error(&local, top_m - depth_m - 6_000.0, top_m + 6_000.0, 400);
                    // The formula's own rounding: (1 + β·Δh)^−35.163 multiplies the base's 1e-16 by 35.
                    assert!(
                        over.max(around) < 1e-14,
                        "layer {layer}, {depth_m} m below {top_m} m: {over:e} {around:e}"
                    );
                }
            }
        }
        // A short range needs a lower degree than a long one; the T1 pieces (≤ 4.4 km with the
        // overshoot margin) all fit without shortening.
        for (layer, top_m) in [(0, 5_000.0), (1, 19_000.0), (2, 30_000.0)] {
            let short = LayerDensity::over(layer, top_m - 300.0, top_m);
            let long = LayerDensity::over(layer, top_m - 4_400.0, top_m);
            assert!(short.degree() < long.degree(), "layer {layer}: {} vs {}", short.degree(), long.degree());
            let (from_m, to_m) = long.range_m().expect("a polynomial");
            assert!((from_m - (top_m - 4_400.0)).abs() <= 1e-9 && (to_m - top_m).abs() <= 1e-9, "layer {layer}");
        }
    }

    #[test]
    fn piece_polynomial_falls_back_to_the_formula() {
        // Above 32 km, an empty, reversed, NaN or infinite range: the formula itself.
        let top = LayerDensity::over(3, 33_000.0, 36_000.0);
        assert_eq!(top.range_m(), None);
        assert_eq!(top.density_kg_m3(34_000.0), paper_density_in_layer_kg_m3(3, 34_000.0));
        // Unbounded (or NaN) below: cut to the widest range the degree allows, below the top.
        for low_m in [f64::NEG_INFINITY, f64::NAN] {
            let unbounded = LayerDensity::over(1, low_m, 15_000.0);
            let (from_m, to_m) = unbounded.range_m().expect("a polynomial");
            assert!(to_m == 15_000.0 && from_m < 12_000.0, "{low_m}: {from_m}..{to_m}");
            assert!(worst_relative_error(&unbounded, from_m, to_m, 400) < 1e-14);
        }
        for (low_m, high_m) in [(5_000.0, 4_000.0), (4_000.0, f64::NAN), (0.0, f64::INFINITY), (f64::NAN, f64::NAN)] {
            let local = LayerDensity::over(0, low_m, high_m);
            assert_eq!(local.range_m(), None, "{low_m}..{high_m}");
            for h in [-1_000.0, 0.0, 3_000.0, 4_500.0, 10_000.0] {
                assert_eq!(local.density_kg_m3(h), paper_density_in_layer_kg_m3(0, h));
            }
        }
        // A NaN altitude gives NaN, never a panic; an infinite one the formula's limit.
        let local = LayerDensity::over(2, 26_000.0, 30_000.0);
        assert!(local.density_kg_m3(f64::NAN).is_nan());
        assert_eq!(local.density_kg_m3(f64::INFINITY), paper_density_in_layer_kg_m3(2, f64::INFINITY));
        assert_eq!(LayerDensity::over(7, 0.0, 1.0).density_kg_m3(0.5), paper_density_in_layer_kg_m3(7, 0.5));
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
