//! `bucklebot`: steady states, onset forces and force sweeps of the bucklebot model (MODEL.md
//! section 5), the release of a bucklebot from a straight beam, and simulations of scenario files
//! (docs/SCENARIOS.md), from the command line. 𝓕 = Fℓ²/B, λ = L/ℓ; times in T_o = γℓ³/B unless
//! a physical beam says seconds.
//!
//! ```text
//! bucklebot steady   --force F --lambda L [--mode K] [--force-ratio R] [--json]
//! bucklebot critical --lambda L [--mode K] [--json]
//! bucklebot sweep    --lambda L --from A --to B --points N [--mode K]
//! bucklebot release  [--force F] [--lambda L] [--tilt A] [--duration D] [--dt DT]
//!                    [--beam-thickness-mm T --beam-length-mm ELL] [--json]
//! bucklebot simulate FILE.toml [--out DIR [--overwrite] | --resume DIR] [--quiet] [--duration D] [--seed S] [--vtk]
//! bucklebot view     DIR [--out FILE] [--max-numbers N]
//! bucklebot stability --force F --lambda L [--mode K] [--force-ratio R]
//!                    [--beam quasi-static|drag] [--json]
//! bucklebot tail-onset --lambda L [--json]
//! ```
//!
//! Exit status: 0 on success, 2 on bad input (one line on stderr), 1 when a solver fails,
//! 130 when `simulate` was interrupted (its files are kept and valid).

mod args;
mod release;
mod run;
mod simulate;
mod stability;

use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let command = match args::parse(std::env::args_os()) {
        Ok(command) => command,
        Err(args::Parsed::Exit(code)) => return code,
        Err(args::Parsed::Usage(message)) => return fail(&message, run::Failure::Usage),
    };
    match run::run(&command) {
        Ok(text) => {
            let mut stdout = std::io::stdout().lock();
            match stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()) {
                Ok(()) => ExitCode::SUCCESS,
                // A closed pipe (`bucklebot sweep ... | head`) is not an error of ours.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
                Err(e) => fail(&format!("cannot write output: {e}"), run::Failure::Solver),
            }
        }
        Err((message, kind)) => fail(&message, kind),
    }
}

/// Prints one line `bucklebot: error: ...` on stderr and returns the exit status of `kind`.
fn fail(message: &str, kind: run::Failure) -> ExitCode {
    let line = message.lines().next().unwrap_or("").trim();
    match kind {
        run::Failure::Interrupted => eprintln!("bucklebot: {line}"),
        _ => eprintln!("bucklebot: error: {line}"),
    }
    ExitCode::from(kind.status())
}
