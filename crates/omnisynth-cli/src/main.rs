//! `omnisynth`: exact time-optimal trajectories for a three-omniwheel (kiwi) robot,
//! from the command line. See `omnisynth --help`.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
