//! The `runup` binary: everything lives in [`runup::cli`].

fn main() -> std::process::ExitCode {
    runup::cli::run(std::env::args_os())
}
