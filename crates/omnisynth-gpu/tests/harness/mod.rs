//! A minimal libtest-compatible runner for tests that need a GPU adapter
//! (`harness = false`): tests that cannot run show as `ignored, <reason>` in
//! the summary, and fail instead when `CI` is set. It accepts the libtest
//! arguments cargo passes (name filters, `--exact`, `--ignored`,
//! `--include-ignored`, `--list`; `--nocapture`, `--test-threads` and the
//! like are accepted and have no effect: tests run one after another) and
//! ends with libtest's closing line
//! `test result: ok. N passed; N failed; N ignored; 0 measured; N filtered out; finished in …`.

// Shared by test crates that each use part of it.
#![allow(dead_code)]

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

/// One test.
pub struct Test {
    /// Its name (filters match it).
    pub name: &'static str,
    /// The body: passes unless it panics.
    pub run: fn(),
    /// Needs a GPU adapter.
    pub gpu: bool,
    /// Needs a GPU adapter with f64 kernels (`SHADER_F64`).
    pub f64: bool,
    /// Ignored unless asked for (`--ignored`), with the reason.
    pub ignored: Option<&'static str>,
}

impl Test {
    /// A test that runs anywhere.
    pub fn cpu(name: &'static str, run: fn()) -> Test {
        Test { name, run, gpu: false, f64: false, ignored: None }
    }
    /// A test that needs a GPU adapter.
    pub fn gpu(name: &'static str, run: fn()) -> Test {
        Test { name, run, gpu: true, f64: false, ignored: None }
    }
    /// A test that needs a GPU adapter with f64 kernels.
    pub fn gpu_f64(name: &'static str, run: fn()) -> Test {
        Test { name, run, gpu: true, f64: true, ignored: None }
    }
    /// Ignored by default, with a reason.
    pub fn ignored(mut self, why: &'static str) -> Test {
        self.ignored = Some(why);
        self
    }
}

/// Run `tests` as libtest would and exit with its status; `adapter()` says
/// why there is no GPU adapter (`Err`) or names it.
pub fn run(tests: Vec<Test>, adapter: impl Fn() -> Result<String, String>) -> ! {
    run_with_f64(tests, adapter, || Err("not asked for".to_string()))
}

/// [`run`], with `has_f64()` saying why the adapter has no f64 kernels
/// (`Err`) for the tests that need them ([`Test::gpu_f64`]): those show as
/// ignored with the reason, or fail when `CI` is set.
pub fn run_with_f64(
    tests: Vec<Test>,
    adapter: impl Fn() -> Result<String, String>,
    has_f64: impl Fn() -> Result<(), String>,
) -> ! {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |f: &str| args.iter().any(|a| a == f);
    let (exact, only_ignored, include_ignored) =
        (flag("--exact"), flag("--ignored"), flag("--include-ignored"));
    let mut filters = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if matches!(a.as_str(), "--test-threads" | "--color" | "--format" | "--skip" | "-Z") {
            it.next();
        } else if !a.starts_with('-') {
            filters.push(a.clone());
        }
    }
    let selected: Vec<&Test> = tests
        .iter()
        .filter(|t| {
            filters.is_empty()
                || filters
                    .iter()
                    .any(|f| if exact { t.name == f } else { t.name.contains(f.as_str()) })
        })
        .collect();
    let filtered_out = tests.len() - selected.len();
    if flag("--list") {
        for t in &selected {
            println!("{}: test", t.name);
        }
        println!("\n{} tests, 0 benchmarks", selected.len());
        std::process::exit(0);
    }
    let ci = std::env::var_os("CI").is_some();
    let mut gpu: Option<Result<String, String>> = None;
    let mut f64: Option<Result<(), String>> = None;
    let plural = if selected.len() == 1 { "" } else { "s" };
    println!("\nrunning {} test{plural}", selected.len());
    let t0 = Instant::now();
    let (mut passed, mut failed, mut ignored) = (0, 0, 0);
    let mut failures = Vec::new();
    for t in selected {
        if let Some(why) = t.ignored {
            if !(only_ignored || include_ignored) {
                println!("test {} ... ignored, {why}", t.name);
                ignored += 1;
                continue;
            }
        } else if only_ignored {
            println!("test {} ... ignored", t.name);
            ignored += 1;
            continue;
        }
        if t.gpu {
            if let Err(why) = gpu.get_or_insert_with(&adapter) {
                if ci {
                    println!("test {} ... FAILED", t.name);
                    failures.push(format!(
                        "{}: CI is set but there is no GPU adapter ({why}); install a Vulkan \
                         driver (e.g. mesa-vulkan-drivers for lavapipe)",
                        t.name
                    ));
                    failed += 1;
                } else {
                    println!("test {} ... ignored, no GPU adapter ({why})", t.name);
                    ignored += 1;
                }
                continue;
            }
        }
        if t.f64 {
            if let Err(why) = f64.get_or_insert_with(&has_f64) {
                if ci {
                    println!("test {} ... FAILED", t.name);
                    failures.push(format!(
                        "{}: CI is set but the adapter has no f64 kernels ({why}); lavapipe has them",
                        t.name
                    ));
                    failed += 1;
                } else {
                    println!("test {} ... ignored, no f64 kernels ({why})", t.name);
                    ignored += 1;
                }
                continue;
            }
        }
        match catch_unwind(AssertUnwindSafe(t.run)) {
            Ok(()) => {
                println!("test {} ... ok", t.name);
                passed += 1;
            }
            Err(_) => {
                println!("test {} ... FAILED", t.name);
                failures.push(format!("{}: panicked (message above)", t.name));
                failed += 1;
            }
        }
    }
    if !failures.is_empty() {
        println!("\nfailures:");
        for f in &failures {
            println!("    {f}");
        }
    }
    let status = if failed == 0 { "ok" } else { "FAILED" };
    println!(
        "\ntest result: {status}. {passed} passed; {failed} failed; {ignored} ignored; 0 measured; \
         {filtered_out} filtered out; finished in {:.2}s\n",
        t0.elapsed().as_secs_f64()
    );
    std::process::exit(if failed == 0 { 0 } else { 101 });
}
