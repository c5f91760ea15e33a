//! Unilateral contact decisions (docs/MODEL.md, "The time domain"): the size-1 LCP at a switch and the Newton
//! impact law. Pure functions of accelerations and velocities; no solver here.
//!
//! Two bodies a (membrane side, mass m_a) and b (housing, mass m_b) with gap g = y_a - y_b >= 0;
//! the contact force lambda >= 0 pushes a forward and b back.

/// The size-1 LCP: with the contact-free relative acceleration a_free = a_a - a_b and the Delassus
/// number W = 1/m_a + 1/m_b, g'' = a_free + W lambda; complementarity 0 <= lambda, 0 <= g'',
/// lambda g'' = 0 gives lambda = max(0, -a_free / W) \[N\].
pub fn lcp_force_n(a_free_m_per_s2: f64, delassus_per_kg: f64) -> f64 {
    (-a_free_m_per_s2 / delassus_per_kg).max(0.0)
}

/// Velocities after an impact by Newton's law with restitution e in \[0, 1\]: momentum of the two
/// bodies conserved, relative approach velocity reversed and scaled by e:
/// v_a+ - v_b+ = -e (v_a- - v_b-). Returns (v_a+, v_b+) \[m/s\].
pub fn impact_velocities(m_a: f64, v_a: f64, m_b: f64, v_b: f64, restitution: f64) -> (f64, f64) {
    let p = m_a * v_a + m_b * v_b;
    let rel = v_a - v_b;
    let m = m_a + m_b;
    let va = (p - m_b * restitution * rel) / m;
    let vb = (p + m_a * restitution * rel) / m;
    (va, vb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lcp_is_complementary() {
        let w = 1.0 / 2.0 + 1.0 / 3.0;
        for a in [-5.0, -0.1, 0.0, 0.1, 7.0] {
            let lam = lcp_force_n(a, w);
            let gdd = a + w * lam;
            assert!(
                lam >= 0.0 && gdd >= -1e-15 && (lam * gdd).abs() < 1e-12,
                "{a}: {lam} {gdd}"
            );
        }
    }

    #[test]
    fn impacts_conserve_momentum_and_scale_the_relative_velocity() {
        let (ma, mb) = (66e-6, 16e-6);
        for e in [0.0, 0.3, 1.0] {
            let (va, vb) = impact_velocities(ma, -0.2, mb, 0.5, e);
            assert!((ma * va + mb * vb - (ma * -0.2 + mb * 0.5)).abs() < 1e-18);
            assert!(((va - vb) + e * (-0.2 - 0.5)).abs() < 1e-14);
        }
        // Plastic: a common velocity; elastic: kinetic energy kept.
        let (va, vb) = impact_velocities(2.0, 1.0, 1.0, -1.0, 0.0);
        assert!((va - vb).abs() < 1e-15 && (va - 1.0 / 3.0).abs() < 1e-15);
        let (va, vb) = impact_velocities(2.0, 1.0, 1.0, -1.0, 1.0);
        assert!((0.5 * 2.0 * va * va + 0.5 * vb * vb - 1.5).abs() < 1e-12);
    }
}
