//! Helpers shared by the integration tests, on top of the workspace's
//! testkit (seeded generator, independent integrator, reference goals).

pub use omnisynth_testkit::{angle_diff, oracle_rows, Rng};

/// The end of `segs` from the identity by the testkit's independent
/// integrator (not the library's).
pub fn integrate_independent(segs: &[omnisynth::Segment]) -> (f64, f64, f64) {
    omnisynth_testkit::integrate(segs.iter().map(|s| (s.controls(), s.duration())))
}
