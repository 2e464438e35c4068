//! Jacobi elliptic functions by the arithmetic–geometric mean (descending Landen
//! transformation), Abramowitz & Stegun 16.4 / DLMF 22.20.
//!
//! `ellip` provides the elliptic integrals but not their inverses, so the few lines needed
//! for $\operatorname{sn}, \operatorname{cn}, \operatorname{dn}$ live here.

/// Most AGM steps taken; for parameter $m \le 1 - 10^{-12}$ six suffice, so this is only a
/// guard against pathological input.
const MAX_AGM_STEPS: usize = 32;

/// $(\operatorname{sn}, \operatorname{cn}, \operatorname{dn})(u \mid m)$ for parameter
/// $m = k^2 \in [0, 1)$ and finite $u$.
///
/// AGM: $a_0 = 1$, $b_0 = \sqrt{1-m}$, $c_0 = \sqrt m$; $a_{n+1} = (a_n+b_n)/2$,
/// $b_{n+1} = \sqrt{a_n b_n}$, $c_{n+1} = (a_n - b_n)/2$ until $c_N$ is negligible. Then
/// $\varphi_N = 2^N a_N u$ and $\varphi_{n-1} = \tfrac12\left(\varphi_n +
/// \arcsin(c_n \sin\varphi_n / a_n)\right)$; $\operatorname{sn} = \sin\varphi_0$,
/// $\operatorname{cn} = \cos\varphi_0$, $\operatorname{dn} = \sqrt{1 - m\operatorname{sn}^2}$.
///
/// The error grows with $|u|$ (through $\varphi_N$); callers reduce $u$ to a quarter period
/// first.
pub(crate) fn sn_cn_dn(u: f64, m: f64) -> (f64, f64, f64) {
    let mut a = [0.0_f64; MAX_AGM_STEPS + 1];
    let mut c = [0.0_f64; MAX_AGM_STEPS + 1];
    a[0] = 1.0;
    c[0] = m.sqrt();
    let mut b = (1.0 - m).sqrt();
    let mut n = 0;
    while n < MAX_AGM_STEPS && c[n].abs() > f64::EPSILON * a[n] {
        let (an, bn) = (a[n], b);
        a[n + 1] = 0.5 * (an + bn);
        c[n + 1] = 0.5 * (an - bn);
        b = (an * bn).sqrt();
        n += 1;
    }
    if n == 0 {
        // m = 0: the circular functions.
        return (u.sin(), u.cos(), 1.0);
    }
    let mut phi = u * a[n] * 2.0_f64.powi(n as i32);
    for i in (1..=n).rev() {
        phi = 0.5 * (phi + (c[i] / a[i] * phi.sin()).asin());
    }
    let (s, cn) = phi.sin_cos();
    // dn = cn / cos(φ₁ − φ₀) is 0/0 near u = K; the identity dn² = 1 − m sn² is not
    // (relative error ≲ ε/(1 − m)).
    (s, cn, (1.0 - m * s * s).sqrt())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on failure
mod tests {
    use super::*;

    #[test]
    fn circular_limit() {
        let (s, c, d) = sn_cn_dn(0.7, 0.0);
        assert!((s - 0.7_f64.sin()).abs() < 1e-16);
        assert!((c - 0.7_f64.cos()).abs() < 1e-16);
        assert!((d - 1.0).abs() < 1e-16);
    }

    #[test]
    fn quarter_period_and_identities() {
        for &m in &[1e-6, 0.1, 0.25, 0.5, 0.9, 0.999] {
            let kk = ellip::ellipk(m).unwrap();
            let (s, c, d) = sn_cn_dn(kk, m);
            assert!((s - 1.0).abs() < 1e-14, "sn(K) at m={m}: {s}");
            assert!(c.abs() < 1e-14, "cn(K) at m={m}: {c}");
            assert!((d - (1.0 - m).sqrt()).abs() < 1e-13, "dn(K) at m={m}: {d}");
            for i in 0..=20 {
                let u = kk * f64::from(i) / 10.0 - 0.3;
                let (s, c, d) = sn_cn_dn(u, m);
                assert!((s * s + c * c - 1.0).abs() < 1e-15);
                assert!((d * d + m * s * s - 1.0).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn matches_reference_values() {
        // sn(0.5 | 0.3), cn, dn: DLMF / mpmath `ellipfun(…, 0.5, m=0.3)`.
        let (s, c, d) = sn_cn_dn(0.5, 0.3);
        assert!((s - 0.474_215_622_711_820_6).abs() < 1e-15, "{s}");
        assert!((c - 0.880_408_736_426_462_4).abs() < 1e-15, "{c}");
        assert!((d - 0.965_678_964_745_951_2).abs() < 1e-15, "{d}");
    }

    #[test]
    fn derivative_of_sn_is_cn_dn() {
        let m = 0.4;
        let h = 1e-5;
        for i in 0..10 {
            let u = 0.2 * f64::from(i);
            let (sp, _, _) = sn_cn_dn(u + h, m);
            let (sm, _, _) = sn_cn_dn(u - h, m);
            let (_, c, d) = sn_cn_dn(u, m);
            assert!(((sp - sm) / (2.0 * h) - c * d).abs() < 1e-9);
        }
    }
}
