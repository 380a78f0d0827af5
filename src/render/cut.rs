//! The closing depth lm = log_ρS(c) (§3.3): ρS is the area-weighted mean reflectance,
//! c the fraction of paths one accepts to cut.
//!
//! lm counts a path's segments, the camera ray included. With Russian roulette
//! continuing at each vertex with probability ρ, a fraction ρ^lm <= c of paths is
//! still alive at the cut, and in a furnace of albedo ρ the radiance lost is exactly ρ^lm
//! of the total, so the cut's bias is at most c.

/// Smallest and largest ρS used for lm; outside this the value is clamped (with a note).
pub const RHO_MIN: f64 = 1e-3;
pub const RHO_MAX: f64 = 0.999;
/// lm is kept in [LM_MIN, LM_MAX]: 2 keeps direct lighting (camera ray plus one light
/// sample); LM_MAX bounds the closing dispatch for ρS near 1.
pub const LM_MIN: u32 = 2;
pub const LM_MAX: u32 = 4096;

#[derive(Clone, Debug, PartialEq)]
pub struct CutDepth {
    /// ρS of the scene.
    pub rho_s: f64,
    /// ρS after clamping to [RHO_MIN, RHO_MAX].
    pub rho_used: f64,
    pub c: f64,
    pub lm: u32,
    /// Set when ρS or lm had to be clamped.
    pub note: Option<String>,
}

/// lm = ceil(ln c / ln ρS), clamped as documented above. `c` must lie in (0, 1).
pub fn cut_depth(rho_s: f64, c: f64) -> Result<CutDepth, String> {
    if !(c > 0.0 && c < 1.0) {
        return Err(format!(
            "the cut fraction c = {c} must lie strictly between 0 and 1"
        ));
    }
    let mut notes = Vec::new();
    let rho_used = if rho_s.is_nan() || rho_s < RHO_MIN {
        notes.push(format!("rho_S {rho_s:.3e} is below {RHO_MIN}, clamped"));
        RHO_MIN
    } else if rho_s > RHO_MAX {
        notes.push(format!("rho_S {rho_s:.6} is above {RHO_MAX}, clamped"));
        RHO_MAX
    } else {
        rho_s
    };
    let raw = (c.ln() / rho_used.ln()).ceil();
    let lm = if raw < LM_MIN as f64 {
        if raw < LM_MIN as f64 - 0.5 {
            notes.push(format!(
                "lm {raw} raised to {LM_MIN} so direct light is kept"
            ));
        }
        LM_MIN
    } else if raw > LM_MAX as f64 {
        notes.push(format!("lm {raw} capped at {LM_MAX}"));
        LM_MAX
    } else {
        raw as u32
    };
    Ok(CutDepth {
        rho_s,
        rho_used,
        c,
        lm,
        note: (!notes.is_empty()).then(|| notes.join("; ")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lm_is_log_rho_of_c() {
        let d = cut_depth(0.5, 0.01).unwrap();
        assert_eq!(d.lm, 7); // 0.5^7 = 0.0078 <= 0.01 < 0.5^6
        assert!(d.note.is_none());
        assert!(0.5f64.powi(d.lm as i32) <= 0.01);
    }

    #[test]
    fn extremes_clamp_with_a_note() {
        let dark = cut_depth(0.0, 0.01).unwrap();
        assert_eq!(dark.lm, LM_MIN);
        assert!(dark.note.is_some());
        let bright = cut_depth(1.0, 1e-6).unwrap();
        assert_eq!(bright.lm, LM_MAX);
        assert!(bright.note.is_some());
        for c in [1e-6, 1e-3, 0.01, 0.1, 0.5] {
            for rho in [0.0, 1e-4, 0.1, 0.5, 0.9, 0.999, 1.0, 2.0, f64::NAN] {
                let d = cut_depth(rho, c).unwrap();
                assert!(
                    (LM_MIN..=LM_MAX).contains(&d.lm),
                    "rho {rho} c {c}: lm {}",
                    d.lm
                );
            }
        }
    }

    #[test]
    fn c_outside_the_open_unit_interval_is_an_error() {
        for c in [0.0, 1.0, -0.5, 2.0, f64::NAN] {
            assert!(cut_depth(0.5, c).is_err(), "c = {c}");
        }
    }
}
