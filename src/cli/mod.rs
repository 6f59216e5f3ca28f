//! The `damper` command line: parse arguments, load the design, call the layers below, print.

use std::process::ExitCode;

/// Entry point of the `damper` binary.
pub fn main() -> ExitCode {
    ExitCode::SUCCESS
}
