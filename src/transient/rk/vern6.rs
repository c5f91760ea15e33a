//! Verner's "most efficient" 6(5) pair (J. H. Verner, "Numerically optimal Runge-Kutta pairs
//! with interpolants", Numerical Algorithms 53 (2010) 383-396; the coefficients are the doubles
//! nearest the exact rationals from Verner's website that OrdinaryDiffEq's `Vern6` carries,
//! `lib/OrdinaryDiffEqVerner/src/verner_tableaus.jl`, whose own printed doubles are an ulp off
//! in six entries): 9 stages a step, the last first same as last, order 6 with an
//! embedded order 5, and a continuous extension of order 5 over one more stage (c = 1/2, the
//! first of the three stages of Verner's order-6 extension), computed only for a step that is
//! interpolated.
//!
//! The extension's weights b_i(theta) = sum_k Q_ik theta^k (k = 1..5; b_2 = b_3 = 0) are
//! derived here, as OrdinaryDiffEq gives only the order-6 extension (11 evaluations a step,
//! against 9 with this one: the integration of the default run 22 % faster): the solution of
//! the order-5 conditions of a continuous extension (sum_i b_i(theta) Phi_i(t) =
//! theta^|t| / gamma(t) for the 17 rooted trees t of up to 5 nodes, at every theta) with
//! b(1) = b, which leaves a 4-parameter family; of it, the one that minimizes the order-6
//! error (the 20 trees of 6 nodes, over theta = 0, 0.05, .., 1). Solved in rational arithmetic
//! from the tableau's exact rationals (`docs/derivations/vern6_dense5.py`): the conditions
//! hold exactly before the rounding to doubles; the order-6 error's RMS is 5.3e-5 (9.5 times
//! below the family's particular solution).

use super::pair::Pair;

/// Verner's 6(5) pair with its continuous extension of order 5.
pub struct Vern6Pair;

/// The step's nodes c_1..c_9.
const C: [f64; 9] = [
    0.0,
    0.06,
    0.095_933_333_333_333_33,
    0.1439,
    0.4973,
    0.9725,
    0.9995,
    1.0,
    1.0,
];

/// b (the ninth stage's row; b_2 = b_3 = 0).
const B: [f64; 9] = [
    0.034_389_578_683_570_36,
    0.0,
    0.0,
    0.258_262_455_563_350_3,
    0.420_937_118_967_353_7,
    4.405_396_469_669_31,
    -176.483_119_024_298_65,
    172.364_133_401_415_07,
    0.0,
];

const A: [[f64; 9]; 9] = {
    let mut a = [[0.0; 9]; 9];
    a[1][0] = 0.06;
    a[2][0] = 0.019_239_962_962_962_962;
    a[2][1] = 0.076_693_370_370_370_37;
    a[3][0] = 0.035_975;
    a[3][2] = 0.107_925;
    a[4][0] = 1.318_683_415_233_148_4;
    a[4][2] = -5.042_058_063_628_562;
    a[4][3] = 4.220_674_648_395_414;
    a[5][0] = -41.872_591_664_327_516;
    a[5][2] = 159.432_562_163_137_5;
    a[5][3] = -122.119_213_565_010_03;
    a[5][4] = 5.531_743_066_200_054;
    a[6][0] = -54.430_156_935_316_504;
    a[6][2] = 207.067_251_365_018_48;
    a[6][3] = -158.610_813_784_59;
    a[6][4] = 6.991_816_585_950_242;
    a[6][5] = -0.018_597_231_062_203_234;
    a[7][0] = -54.663_741_787_281_98;
    a[7][2] = 207.952_806_255_389_36;
    a[7][3] = -159.288_957_474_499_5;
    a[7][4] = 7.018_743_740_796_944;
    a[7][5] = -0.018_338_785_905_045_722;
    a[7][6] = -0.000_511_948_499_788_209_9;
    a[8] = B;
    a
};

/// d = b - b_hat, b_hat the order-5 weights (the commented-out "b" of OrdinaryDiffEq's tableau,
/// which weights the ninth stage by 1/30; its btilde is b_hat - b).
const D: [f64; 9] = [
    -0.008_623_404_282_200_852,
    0.0,
    0.0,
    0.019_434_029_953_152_708,
    -0.028_450_072_588_037_983,
    2.109_711_061_065_291,
    -103.458_542_899_963_99,
    101.399_804_619_149_11,
    -0.033_333_333_333_333_33,
];

/// The extra stage's node.
const CE: [f64; 1] = [0.5];

/// The extra stage's row on k_1..k_9.
const AE: [([f64; 9], [f64; 1]); 1] = [(
    [
        0.016_524_159_013_572_806,
        0.0,
        0.0,
        0.305_312_818_751_417_9,
        0.207_120_093_820_197_9,
        -1.293_879_140_655_123,
        57.119_884_115_881_49,
        -55.879_792_075_109_32,
        0.024_830_028_297_766_014,
    ],
    [0.0],
)];

/// Q_ik, k = 1..5, of the stages 1, 4..9 and the extra stage (b_i(theta) = sum_k Q_ik theta^k).
const Q: [[f64; 5]; 8] = [
    [
        0.9921941877342654,
        -5.422059925797264,
        11.171939902454591,
        -9.882334697302333,
        3.1746501115943113,
    ],
    [
        0.01759147367056507,
        6.5287177817703,
        -18.257867622148737,
        18.16811975579163,
        -6.198298933520408,
    ],
    [
        -0.025752697925472964,
        6.500748234504212,
        -21.368733452504554,
        25.417165890109658,
        -10.10249085521649,
    ],
    [
        1.9096876290040539,
        -7.681248591123288,
        -76.56480746914774,
        192.4712801729997,
        -105.72951527206344,
    ],
    [
        -93.64955378822462,
        552.265663188665,
        2612.430161685092,
        -7483.124246692999,
        4235.594856583168,
    ],
    [
        91.78600616846478,
        -543.8706082147003,
        -2543.11346393583,
        7304.301401017443,
        -4136.739201633962,
    ],
    [
        -0.030172972723569138,
        -0.32121247331871366,
        3.7027708920845654,
        -7.351385446042283,
        4.0,
    ],
    [0.0, -8.0, 32.0, -40.0, 16.0],
];

/// sum_k r_k theta^k by Horner's rule.
fn horner(r: &[f64], th: f64) -> f64 {
    r.iter().rev().fold(0.0, |acc, &c| acc * th + c)
}

impl Pair<9, 1> for Vern6Pair {
    const ERROR_ORDER: i32 = 5;
    const C: [f64; 9] = C;
    const A: [[f64; 9]; 9] = A;
    const D: [f64; 9] = D;
    const CE: [f64; 1] = CE;
    const AE: [([f64; 9], [f64; 1]); 1] = AE;

    fn dense(th: f64) -> ([f64; 9], [f64; 1]) {
        let w = |q: &[f64; 5]| th * horner(q, th);
        let mut b = [0.0; 9];
        b[0] = w(&Q[0]);
        for i in 3..9 {
            b[i] = w(&Q[i - 2]);
        }
        (b, [w(&Q[7])])
    }
}

#[cfg(test)]
mod tests {
    use super::super::pair::checks;
    use super::*;

    #[test]
    fn the_tableau_meets_its_conditions() {
        // The printed coefficients carry 16-17 digits; the large ones (|a| ~ 200, |Q| ~ 7e3)
        // leave sums a few 1e-12 off.
        checks::row_sums_are_the_nodes::<Vern6Pair, 9, 1>(1e-11);
        checks::weights_meet_the_quadrature_conditions::<Vern6Pair, 9, 1>(6, 1e-10);
        checks::dense_output_meets_the_quadrature_conditions::<Vern6Pair, 9, 1>(5, 1e-11);
    }
}
