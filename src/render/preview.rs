//! When a progressive render shows itself: preview frames at render times that grow
//! geometrically (first, first x factor, ...: 0.1, 0.2, 0.4 ... s by default), so a
//! long render costs a bounded number of frames (log2 of its length) and a short one
//! still shows early.
//!
//! Frames are taken between passes only, where every pixel has the same number of
//! whole samples, so a preview never shows (or leaves behind) a partial pass. To land
//! near the scheduled times the schedule also sizes the passes: it estimates the
//! seconds a sample per pixel takes from the last pass and asks for about enough
//! samples to reach the next frame's time, but never fewer than the render has so far
//! (small passes pay a pass's fixed cost again and again). Pass sizes do not change
//! the image: each sample depends only on (pixel, sample index, seed), and the film
//! sums samples in index order whatever the batches.

use super::RenderError;

/// Due times of preview frames and the size of the pass before the next.
#[derive(Clone, Debug)]
pub struct PreviewSchedule {
    factor: f64,
    /// Render time (s) at which the next frame is due.
    next: f64,
    frames: u32,
    /// Seconds per sample per pixel, from the passes so far.
    seconds_per_sample: Option<f64>,
}

impl PreviewSchedule {
    /// Frames due at `first`, `first * factor`, `first * factor^2`, ... seconds.
    pub fn new(first: f64, factor: f64) -> Result<Self, RenderError> {
        if !(first > 0.0 && first.is_finite()) {
            return Err(RenderError::Settings(format!(
                "the first preview time {first} s must be positive"
            )));
        }
        if !(factor > 1.0 && factor.is_finite()) {
            return Err(RenderError::Settings(format!(
                "the preview interval factor {factor} must be more than 1"
            )));
        }
        Ok(Self {
            factor,
            next: first,
            frames: 0,
            seconds_per_sample: None,
        })
    }

    /// 0.1, 0.2, 0.4, ... s.
    pub fn doubling() -> Self {
        Self {
            factor: 2.0,
            next: 0.1,
            frames: 0,
            seconds_per_sample: None,
        }
    }

    /// Whether a frame is due at render time `t` (s).
    pub fn due(&self, t: f64) -> bool {
        t >= self.next
    }

    /// Render time at which the next frame is due.
    pub fn next_due(&self) -> f64 {
        self.next
    }

    /// Frames taken so far.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Records a frame taken at render time `t` and returns its number (from 1). The
    /// next is due at the first scheduled time after `t`: a pass longer than an
    /// interval skips the times it overran rather than taking frames back to back.
    pub fn taken(&mut self, t: f64) -> u32 {
        self.frames += 1;
        while self.next <= t {
            self.next *= self.factor;
        }
        self.frames
    }

    /// Records a pass of `samples` samples per pixel that took `seconds`.
    pub fn pass_done(&mut self, seconds: f64, samples: u32) {
        if samples > 0 && seconds.is_finite() && seconds >= 0.0 {
            let s = seconds / samples as f64;
            // The latest pass speaks for the next one (the first passes also pay for
            // warming caches, so no long average).
            self.seconds_per_sample = Some(s);
        }
    }

    /// Samples per pixel for the pass starting at render time `t` after `done`
    /// samples: 1 before any pass was timed, then the time to the next frame over the
    /// time a sample took, rounded up, but never fewer than `done`. A pass has a fixed
    /// cost (its closing phase, submissions) that small passes pay again and again:
    /// on lavapipe a 1-spp pass of 256x256 takes about twice the time per sample of a
    /// 14-spp one. At least doubling the samples each pass bounds what this costs to
    /// a few passes; frames then come at least as far apart as the passes.
    pub fn samples_for_next_pass(&self, t: f64, done: u32) -> u32 {
        let to_next = match self.seconds_per_sample {
            None => 1,
            Some(s) if s > 0.0 => {
                let n = ((self.next - t) / s).ceil();
                if n >= u32::MAX as f64 {
                    u32::MAX
                } else {
                    (n as u32).max(1)
                }
            }
            Some(_) => u32::MAX,
        };
        to_next.max(done).max(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_due_at_doubling_times() {
        let mut s = PreviewSchedule::doubling();
        assert!(!s.due(0.05));
        assert!(s.due(0.1));
        assert_eq!(s.taken(0.12), 1);
        assert!((s.next_due() - 0.2).abs() < 1e-12);
        assert!(!s.due(0.19));
        assert_eq!(s.taken(0.21), 2);
        assert!((s.next_due() - 0.4).abs() < 1e-12);
    }

    #[test]
    fn a_long_pass_skips_the_times_it_overran() {
        let mut s = PreviewSchedule::doubling();
        assert_eq!(s.taken(1.0), 1);
        assert!((s.next_due() - 1.6).abs() < 1e-9, "{}", s.next_due());
    }

    #[test]
    fn passes_are_sized_to_reach_the_next_frame() {
        let mut s = PreviewSchedule::doubling();
        assert_eq!(s.samples_for_next_pass(0.0, 0), 1);
        s.pass_done(0.02, 1);
        // 0.08 s to go at 0.02 s a sample: 4 samples.
        assert_eq!(s.samples_for_next_pass(0.02, 1), 4);
        // Already past due: one sample, the least a pass can add...
        assert_eq!(s.samples_for_next_pass(0.5, 1), 1);
        // ... but never fewer than the samples so far.
        assert_eq!(s.samples_for_next_pass(0.5, 6), 6);
        s.pass_done(0.0, 3);
        assert_eq!(s.samples_for_next_pass(0.0, 3), u32::MAX);
    }

    #[test]
    fn bad_schedules_are_rejected() {
        assert!(PreviewSchedule::new(0.0, 2.0).is_err());
        assert!(PreviewSchedule::new(0.1, 1.0).is_err());
        assert!(PreviewSchedule::new(f64::NAN, 2.0).is_err());
        assert!(PreviewSchedule::new(0.1, 2.0).is_ok());
    }
}
