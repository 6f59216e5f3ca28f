use std::process::ExitCode;

fn main() -> ExitCode {
    granular_damper::cli::main()
}
