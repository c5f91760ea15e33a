//! The Tsitouras 5(4) pair (Ch. Tsitouras, "Runge-Kutta pairs of order 5(4) satisfying only
//! the first column simplifying assumption", Computers & Mathematics with Applications 62
//! (2011) 770-775), the coefficients as diffsol 0.19 and OrdinaryDiffEq's Tsit5 print them:
//! the nodes c_i, the stage weights a_ij, the weights b_i of order 5, the error weights
//! d_i = b_i - b_hat_i (b_hat of order 4) and the continuous extension's quartic
//! b_i(theta) = sum_k P\[i\]\[k\] theta^(k+1), which takes no extra stage.

use super::pair::Pair;

/// The Tsitouras 5(4) pair: 7 stages a step, the last first same as last, order 5 with an
/// embedded order 4; its dense output of order 4 from the step's own stages.
pub struct Tsit5Pair;

impl Pair<7, 0> for Tsit5Pair {
    const ERROR_ORDER: i32 = 4;
    const C: [f64; 7] = C;
    const A: [[f64; 7]; 7] = A;
    const D: [f64; 7] = D;
    const CE: [f64; 0] = [];
    const AE: [([f64; 7], [f64; 0]); 0] = [];

    fn dense(th: f64) -> ([f64; 7], [f64; 0]) {
        let mut b = [0.0; 7];
        for (bi, p) in b.iter_mut().zip(&P) {
            *bi = th * (p[0] + th * (p[1] + th * (p[2] + th * p[3])));
        }
        (b, [])
    }
}

/// c_i.
const C: [f64; 7] = [0.0, 0.161, 0.327, 0.9, 0.980_025_540_904_509_7, 1.0, 1.0];
/// a_ij below the diagonal (row i, the columns 0..i), the first column a_i0 = c_i - sum_j>0 a_ij.
const A: [[f64; 7]; 7] = {
    let mut a = [[0.0; 7]; 7];
    a[2][1] = 0.335_480_655_492_357;
    a[3][1] = -6.359_448_489_975_075;
    a[4][1] = -11.748_883_564_062_83;
    a[5][1] = -12.920_969_317_847_11;
    a[3][2] = 4.362_295_432_869_581;
    a[4][2] = 7.495_539_342_889_836;
    a[5][2] = 8.159_367_898_576_159;
    a[4][3] = -0.092_495_066_361_755_25;
    a[5][3] = -0.071_584_973_281_401;
    a[5][4] = -0.028_269_050_394_068_38;
    let mut i = 1;
    while i < 7 {
        let mut sum = 0.0;
        let mut j = 1;
        while j < i {
            sum += a[i][j];
            j += 1;
        }
        a[i][0] = C[i] - sum;
        i += 1;
    }
    // The seventh stage is taken at y_new: its row is b.
    let mut j = 0;
    while j < 7 {
        a[6][j] = B[j];
        j += 1;
    }
    a
};
/// b_i (order 5).
const B: [f64; 7] = [
    0.096_460_766_818_065_23,
    0.01,
    0.479_889_650_414_499_6,
    1.379_008_574_103_742,
    -3.290_069_515_436_081,
    2.324_710_524_099_774,
    0.0,
];
/// d_i = b_i - b_hat_i (the error estimate's weights).
const D: [f64; 7] = [
    -0.001_780_011_052_225_777,
    -0.000_816_434_459_656_746_9,
    0.007_880_878_010_261_995,
    -0.144_711_007_173_262_9,
    0.582_357_165_452_555_2,
    -0.458_082_105_929_186_97,
    0.015_151_515_151_515_152,
];
/// The dense output: b_i(theta) = sum_k P\[i\]\[k\] theta^(k+1).
const P: [[f64; 4]; 7] = [
    [
        1.0,
        -2.763_706_197_274_83,
        2.913_255_461_821_91,
        -1.053_088_497_729_02,
    ],
    [0.0, 0.1317, -0.2234, 0.1017],
    [
        0.0,
        3.930_296_236_894_75,
        -5.941_033_872_131_5,
        2.490_627_285_651_25,
    ],
    [
        0.0,
        -12.411_077_166_933_7,
        30.338_188_630_282_3,
        -16.548_102_889_244_9,
    ],
    [
        0.0,
        37.509_313_416_511,
        -88.178_904_894_766_4,
        47.379_521_962_819_3,
    ],
    [
        0.0,
        -27.896_526_289_197_3,
        65.091_894_674_793_7,
        -34.870_657_861_496_6,
    ],
    [0.0, 1.5, -4.0, 2.5],
];

#[cfg(test)]
mod tests {
    use super::super::pair::checks;
    use super::*;

    #[test]
    fn the_tableau_meets_its_conditions() {
        checks::row_sums_are_the_nodes::<Tsit5Pair, 7, 0>(1e-14);
        // The dense output's coefficients are printed to 15 digits.
        checks::weights_meet_the_quadrature_conditions::<Tsit5Pair, 7, 0>(5, 1e-12);
    }
}
