// `!(x > 0.0)` is deliberate: unlike `x <= 0.0` it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

//! The `fitfactor` command line: argument parsing and dispatch only; each command lives in
//! `src/cli/` and calls the library.

mod cli;

use clap::FromArgMatches;

fn main() {
    cli::restore_default_sigpipe();
    let matches = cli::command().get_matches();
    let args = cli::Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    fitfactor::platform::keep_freed_buffers();
    let code = match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            1
        }
    };
    std::process::exit(code);
}
