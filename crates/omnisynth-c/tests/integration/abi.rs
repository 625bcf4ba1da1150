//! The C ABI called from Rust, as C would call it: results agree with the
//! library's exact solver and table, segments integrate (independently) to the
//! goal, and every bad input gives its status code and a message.

use omnisynth_c::*;
use omnisynth_testkit::{angle_diff, Rng};
use std::ffi::{c_char, CStr, CString};
use std::ptr;

fn pose(x: f64, y: f64, theta: f64) -> omnisynth_pose {
    omnisynth_pose { x, y, theta }
}

fn last() -> String {
    // SAFETY: never NULL; valid until the next failure on this thread.
    unsafe { CStr::from_ptr(omnisynth_last_error()) }.to_string_lossy().into_owned()
}

/// A trajectory through the C ABI, freed on drop.
struct Owned(*mut omnisynth_trajectory);

impl Drop for Owned {
    fn drop(&mut self) {
        // SAFETY: from omnisynth_solve, freed once.
        unsafe { omnisynth_trajectory_free(self.0) };
    }
}

fn solve_c(start: omnisynth_pose, goal: omnisynth_pose) -> Owned {
    let mut t = ptr::null_mut();
    // SAFETY: `t` is writable.
    let rc = unsafe { omnisynth_solve(start, goal, &mut t) };
    assert_eq!(rc, OMNISYNTH_OK, "{}", last());
    assert!(!t.is_null());
    Owned(t)
}

/// The end of `segs` from the identity by the testkit's independent integrator.
fn integrate_independent(segs: &[omnisynth::Segment]) -> (f64, f64, f64) {
    omnisynth_testkit::integrate(segs.iter().map(|s| (s.controls(), s.duration())))
}

fn segments_c(t: &Owned) -> Vec<omnisynth::Segment> {
    // SAFETY: live trajectory; the buffer holds `n` segments.
    unsafe {
        let n = omnisynth_trajectory_segment_count(t.0);
        let mut buf = vec![0.0; OMNISYNTH_SEGMENT_DOUBLES * n];
        assert_eq!(omnisynth_trajectory_segments(t.0, buf.as_mut_ptr(), n), OMNISYNTH_OK);
        buf.chunks_exact(4).map(|c| omnisynth::Segment::new([c[0], c[1], c[2]], c[3])).collect()
    }
}

#[test]
fn solve_matches_the_library_and_reaches_the_goal() {
    let mut rng = Rng(0x0c0a_b1e5);
    for _ in 0..40 {
        let s = pose(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
        let g = pose(rng.range(-6.0, 6.0), rng.range(-6.0, 6.0), rng.range(-3.0, 3.0));
        let lib = omnisynth::solve(&s.into(), &g.into()).unwrap();
        let t = solve_c(s, g);
        // SAFETY: live trajectory.
        let time = unsafe { omnisynth_trajectory_time(t.0) };
        assert_eq!(time, lib.time());
        let segs = segments_c(&t);
        assert_eq!(segs, lib.segments());
        // Independent integration from the identity, then placed at the start.
        let (x, y, th) = integrate_independent(&segs);
        let rel = omnisynth::Pose::from(s).relative(&g.into());
        assert!((x - rel.x).abs() < 1e-6 && (y - rel.y).abs() < 1e-6, "{x} {y} vs {rel:?}");
        assert!(angle_diff(th, rel.theta).abs() < 1e-6);
        let (mut end, mut first) = (pose(0.0, 0.0, 0.0), pose(0.0, 0.0, 0.0));
        // SAFETY: live trajectory, writable outputs.
        unsafe {
            assert_eq!(omnisynth_trajectory_sample(t.0, time, &mut end), OMNISYNTH_OK);
            assert_eq!(omnisynth_trajectory_start(t.0, &mut first), OMNISYNTH_OK);
        }
        assert_eq!(first, s);
        assert!((end.x - g.x).abs() < 1e-6 && (end.y - g.y).abs() < 1e-6);
        assert!(angle_diff(end.theta, g.theta).abs() < 1e-6);
    }
}

#[test]
fn oracle_goals_are_never_beaten_by_more_than_the_oracle_tolerance() {
    for row in omnisynth_testkit::oracle_rows().iter().step_by(7) {
        let t = solve_c(pose(0.0, 0.0, 0.0), pose(row.gx, row.gy, row.gth));
        // SAFETY: live trajectory.
        let time = unsafe { omnisynth_trajectory_time(t.0) };
        assert!(time <= row.t_best + 1e-6, "goal {}: {time} > oracle {}", row.id, row.t_best);
    }
}

#[test]
fn family_structure_and_end_pose() {
    let t = solve_c(pose(0.0, 0.0, 0.0), pose(3.0, 1.0, 0.5));
    let lib =
        omnisynth::solve(&omnisynth::Pose::IDENTITY, &omnisynth::Pose::new(3.0, 1.0, 0.5)).unwrap();
    // SAFETY: live trajectory; buffers sized as passed.
    unsafe {
        let fam = CStr::from_ptr(omnisynth_trajectory_family(t.0)).to_str().unwrap();
        assert_eq!(fam, lib.family().name());
        let n = omnisynth_trajectory_segment_count(t.0);
        let mut buf = vec![b'x' as c_char; n + 1];
        assert_eq!(
            omnisynth_trajectory_structure(t.0, buf.as_mut_ptr(), n),
            OMNISYNTH_ERR_BUFFER_TOO_SMALL
        );
        assert_eq!(buf[0], b'x' as c_char, "nothing is written on failure");
        assert_eq!(omnisynth_trajectory_structure(t.0, buf.as_mut_ptr(), n + 1), OMNISYNTH_OK);
        assert_eq!(CStr::from_ptr(buf.as_ptr()).to_str().unwrap(), lib.structure());
        let mut end = pose(0.0, 0.0, 0.0);
        assert_eq!(omnisynth_trajectory_end_pose(t.0, &mut end), OMNISYNTH_OK);
        assert_eq!(end, lib.end_pose().into());
    }
}

#[test]
fn table_queries_match_the_library() {
    let lib = omnisynth::table::Table::embedded();
    let table = omnisynth_table_embedded();
    assert!(!table.is_null());
    assert_eq!(table, omnisynth_table_embedded(), "one static handle");
    let mut rng = Rng(77);
    let n = 200;
    let starts: Vec<_> = (0..n)
        .map(|_| pose(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-3.0, 3.0)))
        .collect();
    // Some goals beyond the extent (exact fallback).
    let goals: Vec<_> = (0..n)
        .map(|_| pose(rng.range(-14.0, 14.0), rng.range(-14.0, 14.0), rng.range(-3.0, 3.0)))
        .collect();
    let (mut cost, mut bound, mut origin) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // SAFETY: arrays of n elements.
    unsafe {
        assert_eq!(
            omnisynth_table_cost(table, starts.as_ptr(), goals.as_ptr(), n, cost.as_mut_ptr()),
            0
        );
        assert_eq!(
            omnisynth_table_lower_bound(
                table,
                starts.as_ptr(),
                goals.as_ptr(),
                n,
                bound.as_mut_ptr()
            ),
            0
        );
        assert_eq!(
            omnisynth_table_cost(table, ptr::null(), goals.as_ptr(), n, origin.as_mut_ptr()),
            0
        );
    }
    for i in 0..n {
        let (s, g) = (starts[i].into(), goals[i].into());
        assert_eq!(cost[i], lib.cost(&s, &g).unwrap());
        assert_eq!(bound[i], lib.lower_bound(&s, &g).unwrap());
        assert_eq!(origin[i], lib.cost(&omnisynth::Pose::IDENTITY, &g).unwrap());
    }
    // The bound is admissible against the exact solver.
    for i in (0..n).step_by(10) {
        let exact = omnisynth::solve(&starts[i].into(), &goals[i].into()).unwrap().time();
        assert!(bound[i] <= exact + 1e-9, "bound {} > exact {exact}", bound[i]);
    }
}

#[test]
fn table_solve_reaches_the_goal_and_never_beats_the_exact_solver() {
    let table = omnisynth_table_embedded();
    let mut rng = Rng(4242);
    for _ in 0..30 {
        let g = pose(rng.range(-8.0, 8.0), rng.range(-8.0, 8.0), rng.range(-3.0, 3.0));
        let exact = omnisynth::solve(&omnisynth::Pose::IDENTITY, &g.into()).unwrap().time();
        let mut t = ptr::null_mut();
        // SAFETY: live table, writable out.
        assert_eq!(unsafe { omnisynth_table_solve(table, pose(0.0, 0.0, 0.0), g, &mut t) }, 0);
        let t = Owned(t);
        // SAFETY: live trajectory.
        let time = unsafe { omnisynth_trajectory_time(t.0) };
        assert!(time >= exact - 1e-9, "{time} beats the exact {exact}");
        assert!(time <= exact + 1e-6, "{time} slower than the exact {exact}");
        let (x, y, th) = integrate_independent(&segments_c(&t));
        assert!((x - g.x).abs() < 1e-6 && (y - g.y).abs() < 1e-6);
        assert!(angle_diff(th, g.theta).abs() < 1e-6);
    }
}

#[test]
fn loaded_table_agrees_with_the_embedded_one() {
    let path =
        CString::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tables/default.omt")).unwrap();
    let mut t = ptr::null_mut();
    // SAFETY: valid C string, writable out.
    assert_eq!(unsafe { omnisynth_table_load(path.as_ptr(), &mut t) }, OMNISYNTH_OK, "{}", last());
    let goals = [pose(3.0, 1.0, 0.5), pose(-5.0, 2.0, 3.0)];
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    // SAFETY: arrays of 2.
    unsafe {
        assert_eq!(omnisynth_table_cost(t, ptr::null(), goals.as_ptr(), 2, a.as_mut_ptr()), 0);
        assert_eq!(
            omnisynth_table_cost(
                omnisynth_table_embedded(),
                ptr::null(),
                goals.as_ptr(),
                2,
                b.as_mut_ptr()
            ),
            0
        );
        omnisynth_table_free(t);
    }
    assert_eq!(a, b);
}

#[test]
fn bad_inputs_give_codes_and_messages() {
    let nan = f64::NAN;
    let mut t = ptr::dangling_mut::<omnisynth_trajectory>(); // must be cleared on failure
                                                             // SAFETY: every pointer is NULL or valid, as the contracts allow.
    unsafe {
        assert_eq!(
            omnisynth_solve(pose(0.0, 0.0, 0.0), pose(nan, 0.0, 0.0), &mut t),
            OMNISYNTH_ERR_NON_FINITE
        );
        assert!(t.is_null());
        assert!(last().contains("not finite"), "{}", last());
        assert_eq!(
            omnisynth_solve(pose(0.0, f64::INFINITY, 0.0), pose(1.0, 0.0, 0.0), &mut t),
            OMNISYNTH_ERR_NON_FINITE
        );
        assert_eq!(
            omnisynth_solve(pose(0.0, 0.0, 0.0), pose(2e6, 0.0, 0.0), &mut t),
            OMNISYNTH_ERR_TOO_FAR
        );
        assert_eq!(
            omnisynth_solve(pose(0.0, 0.0, 0.0), pose(1.0, 0.0, 0.0), ptr::null_mut()),
            OMNISYNTH_ERR_NULL
        );
        assert_eq!(last(), "argument `out` is NULL");

        assert!(omnisynth_trajectory_time(ptr::null()).is_nan());
        assert_eq!(omnisynth_trajectory_segment_count(ptr::null()), 0);
        assert_eq!(
            omnisynth_trajectory_segments(ptr::null(), ptr::null_mut(), 0),
            OMNISYNTH_ERR_NULL
        );
        let mut p = pose(0.0, 0.0, 0.0);
        assert_eq!(omnisynth_trajectory_sample(ptr::null(), 0.0, &mut p), OMNISYNTH_ERR_NULL);
        assert!(omnisynth_trajectory_family(ptr::null()).is_null());
        omnisynth_trajectory_free(ptr::null_mut());

        let good = solve_c(pose(0.0, 0.0, 0.0), pose(2.0, -1.0, 1.0));
        let n = omnisynth_trajectory_segment_count(good.0);
        assert!(n >= 2);
        let mut buf = vec![-7.0; 4 * n];
        assert_eq!(
            omnisynth_trajectory_segments(good.0, buf.as_mut_ptr(), n - 1),
            OMNISYNTH_ERR_BUFFER_TOO_SMALL
        );
        assert!(buf.iter().all(|&v| v == -7.0), "nothing written on failure");
        assert!(last().contains(&format!("{n} segments")), "{}", last());
        assert_eq!(omnisynth_trajectory_segments(good.0, ptr::null_mut(), n), OMNISYNTH_ERR_NULL);
        assert_eq!(
            omnisynth_trajectory_segments(good.0, ptr::null_mut(), 0),
            OMNISYNTH_ERR_BUFFER_TOO_SMALL
        );
        assert_eq!(omnisynth_trajectory_sample(good.0, nan, &mut p), OMNISYNTH_ERR_NON_FINITE);
        assert_eq!(omnisynth_trajectory_sample(good.0, 1.0, ptr::null_mut()), OMNISYNTH_ERR_NULL);
        // Clamping at both ends.
        let mut a = pose(9.0, 9.0, 9.0);
        assert_eq!(omnisynth_trajectory_sample(good.0, -1.0, &mut a), OMNISYNTH_OK);
        assert_eq!(a, pose(0.0, 0.0, 0.0));
        assert_eq!(omnisynth_trajectory_sample(good.0, f64::INFINITY, &mut a), OMNISYNTH_OK);
        assert!((a.x - 2.0).abs() < 1e-6);

        let missing = CString::new("/nonexistent/omnisynth/table.omt").unwrap();
        let mut tab = ptr::dangling_mut::<omnisynth_table>();
        assert_eq!(omnisynth_table_load(missing.as_ptr(), &mut tab), OMNISYNTH_ERR_IO);
        assert!(tab.is_null());
        assert!(last().contains("/nonexistent/omnisynth/table.omt"), "{}", last());
        assert_eq!(omnisynth_table_load(ptr::null(), &mut tab), OMNISYNTH_ERR_NULL);
        assert_eq!(omnisynth_table_load(missing.as_ptr(), ptr::null_mut()), OMNISYNTH_ERR_NULL);
        let dir = std::env::temp_dir().join(format!("omnisynth-c-abi-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let corrupt = dir.join("corrupt.omt");
        std::fs::write(&corrupt, b"this is not a table, just some bytes of text").unwrap();
        let corrupt_c = CString::new(corrupt.to_str().unwrap()).unwrap();
        assert_eq!(omnisynth_table_load(corrupt_c.as_ptr(), &mut tab), OMNISYNTH_ERR_INVALID_TABLE);
        assert!(last().contains("corrupt.omt"), "{}", last());
        let mut bytes =
            std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tables/default.omt"))
                .unwrap();
        let mid = bytes.len() / 2;
        bytes[mid] ^= 0x55;
        std::fs::write(&corrupt, &bytes).unwrap();
        assert_eq!(omnisynth_table_load(corrupt_c.as_ptr(), &mut tab), OMNISYNTH_ERR_INVALID_TABLE);
        std::fs::remove_dir_all(&dir).unwrap();
        let not_utf8 = [0xffu8 as c_char, 0];
        assert_eq!(
            omnisynth_table_load(not_utf8.as_ptr(), &mut tab),
            OMNISYNTH_ERR_INVALID_ARGUMENT
        );

        let table = omnisynth_table_embedded();
        let goals = [pose(1.0, 0.0, 0.0), pose(nan, 0.0, 0.0), pose(0.0, 1.0, 0.0)];
        let mut out = [0.0; 3];
        assert_eq!(
            omnisynth_table_cost(table, ptr::null(), goals.as_ptr(), 3, out.as_mut_ptr()),
            OMNISYNTH_ERR_NON_FINITE
        );
        assert!(out[0] > 0.0 && out[1].is_nan() && out[2] > 0.0, "{out:?}");
        assert!(last().starts_with("pair 1:"), "{}", last());
        assert_eq!(
            omnisynth_table_cost(ptr::null(), ptr::null(), goals.as_ptr(), 3, out.as_mut_ptr()),
            OMNISYNTH_ERR_NULL
        );
        assert_eq!(
            omnisynth_table_cost(table, ptr::null(), ptr::null(), 3, out.as_mut_ptr()),
            OMNISYNTH_ERR_NULL
        );
        assert_eq!(
            omnisynth_table_lower_bound(table, ptr::null(), goals.as_ptr(), 3, ptr::null_mut()),
            OMNISYNTH_ERR_NULL
        );
        assert_eq!(
            omnisynth_table_cost(table, ptr::null(), ptr::null(), 0, ptr::null_mut()),
            OMNISYNTH_OK
        );
        assert_eq!(
            omnisynth_table_cost(table, ptr::null(), goals.as_ptr(), usize::MAX, out.as_mut_ptr()),
            OMNISYNTH_ERR_INVALID_ARGUMENT
        );
        let mut tr = ptr::null_mut();
        assert_eq!(
            omnisynth_table_solve(ptr::null(), pose(0.0, 0.0, 0.0), pose(1.0, 0.0, 0.0), &mut tr),
            OMNISYNTH_ERR_NULL
        );
        assert_eq!(
            omnisynth_table_solve(table, pose(0.0, 0.0, 0.0), pose(1.0, nan, 0.0), &mut tr),
            OMNISYNTH_ERR_NON_FINITE
        );
        assert!(tr.is_null());
        // Freeing the embedded table is a no-op; it still answers afterwards.
        omnisynth_table_free(table.cast_mut());
        omnisynth_table_free(ptr::null_mut());
        assert_eq!(
            omnisynth_table_cost(table, ptr::null(), goals.as_ptr(), 1, out.as_mut_ptr()),
            OMNISYNTH_OK
        );
    }
}

#[test]
fn version_is_the_crate_version() {
    // SAFETY: static NUL-terminated string.
    let v = unsafe { CStr::from_ptr(omnisynth_version()) };
    assert_eq!(v.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
}

/// Nearly pure rotations (issue 19: `|p| ~ 1e-10` came back a full turn too
/// slow or failed): through the C ABI, seeded goals with `|p|` log-uniform in
/// `[1e-12, 1e-2]` and any heading, and the goals of the issue, get the
/// library's times and segments bit for bit, within the bounds
/// `|θ| ≤ T ≤ |p| + |θ|` and with the time of the reversed goal (to 5e-12
/// of the goal's size, as tests/rotations.rs), ending at the goal; the
/// table's cost, bound and seeded solve are the library's as well.
#[test]
fn nearly_pure_rotations_match_the_library() {
    let lib_table = omnisynth::table::Table::embedded();
    let table = omnisynth_table_embedded();
    let mut rng = Rng(0x0019_c0de);
    let mut goals: Vec<omnisynth_pose> = (0..150)
        .map(|_| {
            let r = 10f64.powf(rng.range(-12.0, -2.0));
            let b = rng.range(-3.0, 3.0);
            pose(r * b.cos(), r * b.sin(), rng.range(-std::f64::consts::PI, std::f64::consts::PI))
        })
        .collect();
    goals.extend([
        pose(2.7337779416138433e-10, -3.0348974847766556e-10, -2.0920365965222665),
        pose(1.207047428129344e-10, 3.334426205043659e-10, 1.357405993607422),
    ]);
    let origin = pose(0.0, 0.0, 0.0);
    for g in goals {
        let q: omnisynth::Pose = g.into();
        let lib = omnisynth::solve(&omnisynth::Pose::IDENTITY, &q).unwrap();
        let t = solve_c(origin, g);
        // SAFETY: live trajectory.
        let time = unsafe { omnisynth_trajectory_time(t.0) };
        assert_eq!(time, lib.time(), "{g:?}");
        let segs = segments_c(&t);
        assert_eq!(segs, lib.segments(), "{g:?}");
        let (p, th) = (g.x.hypot(g.y), g.theta.abs());
        let tol = 5e-12 * p.max(th);
        assert!(time >= th - tol && time <= p + th + tol, "{g:?}: T = {time}");
        let back = solve_c(origin, q.inverse().into());
        // SAFETY: live trajectory.
        let back_time = unsafe { omnisynth_trajectory_time(back.0) };
        assert!((back_time - time).abs() <= tol, "{g:?}: T = {time}, reversed {back_time}");
        let (x, y, h) = omnisynth_testkit::integrate_relative(
            segs.iter().map(|s| (s.controls(), s.duration())),
        );
        let end = (x - g.x).hypot(y - g.y).max(omnisynth_testkit::angle_gap(h, g.theta).abs());
        assert!(end <= 1e-9 * p.max(th), "{g:?}: ends {end:e} away");
        let (mut cost, mut bound, mut ts) = (0.0, 0.0, ptr::null_mut());
        // SAFETY: one pose in, one value out; writable trajectory out.
        unsafe {
            assert_eq!(omnisynth_table_cost(table, ptr::null(), &g, 1, &mut cost), OMNISYNTH_OK);
            assert_eq!(
                omnisynth_table_lower_bound(table, ptr::null(), &g, 1, &mut bound),
                OMNISYNTH_OK
            );
            assert_eq!(omnisynth_table_solve(table, origin, g, &mut ts), OMNISYNTH_OK);
        }
        let ts = Owned(ts);
        let id = omnisynth::Pose::IDENTITY;
        assert_eq!(cost, lib_table.cost(&id, &q).unwrap(), "{g:?}");
        assert_eq!(bound, lib_table.lower_bound(&id, &q).unwrap(), "{g:?}");
        assert!(bound <= time + tol, "{g:?}: bound {bound} above T = {time}");
        // SAFETY: live trajectory.
        let table_time = unsafe { omnisynth_trajectory_time(ts.0) };
        assert_eq!(table_time, lib_table.solve(&id, &q).unwrap().time(), "{g:?}");
    }
}

/// The status and message of a failed call, or `None` on success.
fn outcome(rc: i32) -> Option<(i32, String)> {
    (rc != OMNISYNTH_OK).then(|| (rc, last()))
}

/// Every table entry point refuses what `omnisynth_solve` refuses, with the
/// same status and message (batches prefix the pair), among them goals
/// beyond the 1e6 limit, which `omnisynth_table_lower_bound` answered (issue
/// 28); just inside the limit they all answer.
#[test]
fn every_table_entry_point_refuses_alike() {
    let o = pose(0.0, 0.0, 0.0);
    let refused = [
        (o, pose(f64::NAN, 0.0, 0.0)),
        (o, pose(0.0, f64::INFINITY, 0.0)),
        (o, pose(0.0, 0.0, f64::NEG_INFINITY)),
        (pose(0.0, f64::NAN, 0.0), pose(1.0, 0.0, 0.0)),
        (o, pose(2e6, 0.0, 0.0)),
        (o, pose(1e6_f64.next_up(), 0.0, 0.0)),
        (o, pose(8e5, -8e5, 0.3)),
        (pose(1e6, 0.0, 0.0), pose(-1e6, 0.0, 0.0)),
        (o, pose(1e300, 1e300, 0.0)),
    ];
    let t = omnisynth_table_embedded();
    for (s, g) in refused {
        let mut traj = ptr::null_mut();
        // SAFETY: `traj` is writable.
        let want = outcome(unsafe { omnisynth_solve(s, g, &mut traj) })
            .unwrap_or_else(|| panic!("omnisynth_solve answered {s:?} -> {g:?}"));
        let starts: [*const omnisynth_pose; 2] = [&s, ptr::null()];
        type Batch = unsafe extern "C" fn(
            *const omnisynth_table,
            *const omnisynth_pose,
            *const omnisynth_pose,
            usize,
            *mut f64,
        ) -> i32;
        let calls: [(&str, Batch); 2] =
            [("cost", omnisynth_table_cost), ("lower_bound", omnisynth_table_lower_bound)];
        for start in starts {
            if start.is_null() && s != o {
                continue;
            }
            for (name, call) in calls {
                let mut v = [0.0];
                // SAFETY: a live table; one pose in, one double out.
                let rc = unsafe { call(t, start, &g, 1, v.as_mut_ptr()) };
                let (code, msg) = outcome(rc)
                    .unwrap_or_else(|| panic!("{name} answered {s:?} -> {g:?} with {}", v[0]));
                assert_eq!(code, want.0, "{name} {s:?} -> {g:?}: {msg}");
                assert_eq!(msg.strip_prefix("pair 0: "), Some(want.1.as_str()), "{name}");
                assert!(v[0].is_nan(), "{name}: {}", v[0]);
            }
        }
        // SAFETY: a live table, `traj` writable.
        let (code, msg) = outcome(unsafe { omnisynth_table_solve(t, s, g, &mut traj) })
            .unwrap_or_else(|| panic!("omnisynth_table_solve answered {g:?}"));
        assert_eq!((code, msg), want.clone(), "omnisynth_table_solve {s:?} -> {g:?}");
        assert!(traj.is_null());
        assert!(want.1.len() < 200, "{}", want.1);
    }
    let g = pose(1e6, 0.0, 0.0);
    let exact = omnisynth::solve(&o.into(), &g.into()).unwrap().time();
    let (mut c, mut b) = ([0.0], [0.0]);
    // SAFETY: as above.
    unsafe {
        assert_eq!(omnisynth_table_cost(t, ptr::null(), &g, 1, c.as_mut_ptr()), OMNISYNTH_OK);
        assert_eq!(
            omnisynth_table_lower_bound(t, ptr::null(), &g, 1, b.as_mut_ptr()),
            OMNISYNTH_OK
        );
    }
    assert_eq!(c[0], exact);
    assert!(b[0] <= exact);
}

/// No motion is a spin of duration 0 here too, as in the library, Python
/// and the CLI.
#[test]
fn the_identity_is_a_spin() {
    let t = solve_c(pose(1.0, 2.0, 0.5), pose(1.0, 2.0, 0.5));
    // SAFETY: a live trajectory; the family is a static string.
    let family = unsafe { CStr::from_ptr(omnisynth_trajectory_family(t.0)) };
    assert_eq!(family.to_str(), Ok("spin"));
    // SAFETY: live trajectory.
    assert_eq!(unsafe { omnisynth_trajectory_segment_count(t.0) }, 0);
}

/// A base given by its wheels in metres through the C ABI: the layout's rows
/// are the library's `Robot::layout` (checked through the times of seeded
/// goals, which equal the library's for that layout, and the mecanum
/// preset's), and bad wheels, robots and pointers give codes and messages.
#[test]
fn robot_layout_is_the_library_robot_layout() {
    let robot =
        omnisynth_robot { wheel_distance: 0.4, rim_speed: 1.5, forward: 0.0, wheel_radius: 0.0 };
    let q = std::f64::consts::FRAC_PI_4;
    let (a, b) = (0.2, 0.16);
    let wheels = [(a, b, -q), (a, -b, q), (-a, b, q), (-a, -b, -q)]
        .map(|(x, y, roller)| omnisynth_wheel { x, y, drive: 0.0, roller });
    let mut l = ptr::null_mut();
    // SAFETY: 4 readable wheels, writable `l`.
    assert_eq!(unsafe { omnisynth_robot_layout(robot, wheels.as_ptr(), 4, &mut l) }, OMNISYNTH_OK);
    let lib = omnisynth::Robot::new(0.4, 1.5)
        .unwrap()
        .layout(&wheels.map(|w| omnisynth::Wheel {
            x: w.x,
            y: w.y,
            drive: w.drive,
            roller: w.roller,
        }))
        .unwrap();
    let preset = omnisynth::Layout::mecanum(0.5, 0.4).unwrap();
    let mut rng = Rng(0x0c0a_1a70);
    for _ in 0..40 {
        let goal = pose(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.1, 3.1));
        let mut t = ptr::null_mut();
        // SAFETY: live layout, writable `t`.
        let rc = unsafe { omnisynth_solve_with(l, pose(0.0, 0.0, 0.0), goal, &mut t) };
        assert_eq!(rc, OMNISYNTH_OK, "{}", last());
        let t = Owned(t);
        // SAFETY: live trajectory.
        let got = unsafe { omnisynth_trajectory_time(t.0) };
        let g = omnisynth::Pose::new(goal.x, goal.y, goal.theta);
        let want = omnisynth::solve_with(&lib, &omnisynth::Pose::IDENTITY, &g).unwrap().time();
        let mec = omnisynth::solve_with(&preset, &omnisynth::Pose::IDENTITY, &g).unwrap().time();
        assert_eq!(got, want, "goal {goal:?}");
        assert!((got - mec).abs() <= 1e-9 * mec, "goal {goal:?}: {got} vs the preset's {mec}");
    }
    // SAFETY: from omnisynth_robot_layout, freed once.
    unsafe { omnisynth_layout_free(l) };

    let mut bad = ptr::null_mut();
    let mut side = wheels;
    side[2].roller = 2.0 * q;
    // SAFETY: readable wheels (or NULL with the count stated), writable `bad`.
    unsafe {
        assert_eq!(
            omnisynth_robot_layout(robot, side.as_ptr(), 4, &mut bad),
            OMNISYNTH_ERR_INVALID_ARGUMENT
        );
        assert!(last().contains("wheel 3") && last().contains("parallel to the rim"), "{}", last());
        let mut nan = wheels;
        nan[1].y = f64::NAN;
        assert_eq!(
            omnisynth_robot_layout(robot, nan.as_ptr(), 4, &mut bad),
            OMNISYNTH_ERR_INVALID_ARGUMENT
        );
        assert!(last().contains("wheel 2: y must be finite"), "{}", last());
        assert_eq!(
            omnisynth_robot_layout(robot, wheels.as_ptr(), 2, &mut bad),
            OMNISYNTH_ERR_INVALID_LAYOUT
        );
        assert_eq!(omnisynth_robot_layout(robot, ptr::null(), 4, &mut bad), OMNISYNTH_ERR_NULL);
        assert!(last().contains("wheels"), "{}", last());
        assert_eq!(
            omnisynth_robot_layout(robot, ptr::null(), 0, &mut bad),
            OMNISYNTH_ERR_INVALID_LAYOUT
        );
        assert_eq!(
            omnisynth_robot_layout(robot, ptr::null(), usize::MAX, &mut bad),
            OMNISYNTH_ERR_INVALID_LAYOUT
        );
        let tiny = omnisynth_robot { wheel_distance: -1.0, ..robot };
        assert_eq!(
            omnisynth_robot_layout(tiny, wheels.as_ptr(), 4, &mut bad),
            OMNISYNTH_ERR_INVALID_ARGUMENT
        );
        assert!(bad.is_null());
        assert_eq!(
            omnisynth_robot_layout(robot, wheels.as_ptr(), 4, ptr::null_mut()),
            OMNISYNTH_ERR_NULL
        );
    }
}
