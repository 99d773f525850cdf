//! The `runup` binary: everything lives in [`runup::cli`].

fn main() -> std::process::ExitCode {
    // Rust ignores SIGPIPE, so printing into a closed pipe (`runup compare … | head`) would
    // panic in `println!`; the default action ends the process quietly, as Unix tools do.
    #[cfg(unix)]
    // SAFETY: resetting a signal's disposition before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    runup::cli::run(std::env::args_os())
}
