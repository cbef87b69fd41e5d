// `!(x > 0.0)` is deliberate: unlike `x <= 0.0` it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

//! The `fitfactor` command line: argument parsing and dispatch only; each command lives in
//! `src/cli/` and calls the library.

mod cli;

use clap::Parser;

fn main() {
    let args = cli::Cli::parse();
    fitfactor::platform::keep_freed_buffers();
    if let Err(e) = cli::run(args) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
