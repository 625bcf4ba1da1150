//! Trajectories: sequences of constant-control segments, with their family.

use crate::model::{Pose, Segment, SegmentKind};

/// The classes of time-optimal trajectories (Balkcom, Kavathekar and Mason).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Family {
    /// A single spin in place (`λ0 > 6`).
    Spin,
    /// Rolls: `C P C P …`, heading monotonic (`2√3 < λ0 < 6`).
    Roll,
    /// Shuffles: `C C C P …`, heading not monotonic (`3 < λ0 < 2√3`).
    Shuffle,
    /// Tangent trajectories on the separatrix `λ0 = 2√3`, with translations `S`.
    Tangent,
}

impl Family {
    /// All families, in label order (the order used by table files).
    pub const ALL: [Family; 4] = [Family::Spin, Family::Roll, Family::Shuffle, Family::Tangent];

    /// Lower-case name, as printed by the CLI.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Family::Spin => "spin",
            Family::Roll => "roll",
            Family::Shuffle => "shuffle",
            Family::Tangent => "tangent",
        }
    }

    /// The numeric label stored in tables (0..4).
    #[must_use]
    pub fn label(&self) -> u8 {
        *self as u8
    }

    /// Inverse of [`Family::label`].
    #[must_use]
    pub fn from_label(l: u8) -> Option<Family> {
        Family::ALL.get(l as usize).copied()
    }
}

impl std::fmt::Display for Family {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The switching line of an extremal, seen from the trajectory's start:
/// the start sits at signed distance `y0` from the line, with heading `theta0`
/// measured from the line's direction (docs/MATH.md §4).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SwitchingLine {
    /// Heading of the start relative to the line's direction.
    pub theta0: f64,
    /// Signed distance of the start's centre from the line (left positive).
    pub y0: f64,
}

/// A trajectory from a start pose: constant-control segments run one after another.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trajectory {
    /// The start pose (world frame).
    pub(crate) start: Pose,
    /// The segments, in order.
    pub(crate) segments: Vec<Segment>,
    /// The optimal family this trajectory belongs to.
    pub(crate) family: Family,
    /// The switching line of the extremal, when known (not for spins).
    pub(crate) line: Option<SwitchingLine>,
}

impl Trajectory {
    /// A trajectory from its parts, as given (segments are not merged or
    /// checked; the solver's own trajectories come from [`crate::solve`]).
    #[must_use]
    pub fn new(
        start: Pose,
        segments: Vec<Segment>,
        family: Family,
        line: Option<SwitchingLine>,
    ) -> Trajectory {
        Trajectory { start, segments, family, line }
    }

    /// Total duration (`+0` for a trajectory without segments).
    #[must_use]
    pub fn time(&self) -> f64 {
        // A float sum starts at −0; `+ 0.0` makes "no motion" print as 0.
        self.segments.iter().map(|s| s.duration).sum::<f64>() + 0.0
    }

    /// The family label.
    #[must_use]
    pub fn family(&self) -> Family {
        self.family
    }

    /// The start pose (world frame).
    #[must_use]
    pub fn start(&self) -> Pose {
        self.start
    }

    /// The segments, in order.
    #[must_use]
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The switching line of the extremal, when known (not for spins).
    #[must_use]
    pub fn line(&self) -> Option<SwitchingLine> {
        self.line
    }

    /// The segment structure as letters, e.g. `"CPCSC"`.
    #[must_use]
    pub fn structure(&self) -> String {
        self.segments.iter().map(|s| s.kind().symbol()).collect()
    }

    /// Number of control switches (segments minus one).
    #[must_use]
    pub fn switches(&self) -> usize {
        self.segments.len().saturating_sub(1)
    }

    /// The pose reached at the end of the last segment (world frame).
    #[must_use]
    pub fn end_pose(&self) -> Pose {
        self.sample(self.time())
    }

    /// The pose at time `t` (clamped to `[0, time()]`), integrated in closed form.
    #[must_use]
    pub fn sample(&self, t: f64) -> Pose {
        let mut pose = self.start;
        let mut left = t.max(0.0);
        for seg in &self.segments {
            if left <= seg.duration {
                return pose.compose(&seg.displacement(left));
            }
            pose = pose.compose(&seg.displacement(seg.duration));
            left -= seg.duration;
        }
        pose
    }

    /// Poses every `step` from 0 to `time()` (both ends included). A non-positive
    /// or non-finite step gives just the two ends.
    #[must_use]
    pub fn sample_many(&self, step: f64) -> Vec<Pose> {
        let total = self.time();
        let mut out = vec![self.start];
        if step.is_finite() && step > 0.0 {
            let n = (total / step).floor() as usize;
            for k in 1..=n.min(10_000_000) {
                let t = k as f64 * step;
                if t < total {
                    out.push(self.sample(t));
                }
            }
        }
        out.push(self.end_pose());
        out
    }

    /// The end pose when the trajectory is started at the identity.
    #[must_use]
    pub fn end_pose_from_identity(&self) -> Pose {
        self.segments.iter().fold(Pose::IDENTITY, |p, s| p.compose(&s.displacement(s.duration)))
    }

    /// The kind of each segment.
    #[must_use]
    pub fn kinds(&self) -> Vec<SegmentKind> {
        self.segments.iter().map(|s| s.kind()).collect()
    }

    /// Merge consecutive segments with identical controls and drop empty ones.
    pub(crate) fn normalize(&mut self) {
        // In place: `kept` segments so far, each merged with its repeats.
        let segs = &mut self.segments;
        let mut kept = 0;
        for r in 0..segs.len() {
            let s = segs[r];
            if s.duration <= 0.0 {
                continue;
            }
            if kept > 0 && segs[kept - 1].controls == s.controls && segs[kept - 1].twist == s.twist
            {
                segs[kept - 1].duration += s.duration;
                continue;
            }
            segs[kept] = s;
            kept += 1;
        }
        segs.truncate(kept);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_and_end_agree() {
        let t = Trajectory {
            start: Pose::new(1.0, 2.0, 0.3),
            segments: vec![
                Segment::new([1.0, 1.0, -1.0], 1.5),
                Segment::new([0.0, 1.0, -1.0], 2.0),
            ],
            family: Family::Tangent,
            line: None,
        };
        assert!((t.time() - 3.5).abs() < 1e-15);
        assert!(t.sample(10.0).distance(&t.end_pose()) < 1e-15);
        let many = t.sample_many(0.5);
        assert_eq!(many.len(), 8);
        assert!(many[0].distance(&t.start) < 1e-15);
        assert_eq!(t.structure(), "CS");
    }

    #[test]
    fn labels_roundtrip() {
        for f in Family::ALL {
            assert_eq!(Family::from_label(f.label()), Some(f));
        }
        assert_eq!(Family::from_label(9), None);
    }
}
