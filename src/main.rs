//! The quadframe binary: parse the flags, run, map errors to exit codes.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // On a headless machine libwayland, loaded by Mesa's Vulkan driver,
        // prints "XDG_RUNTIME_DIR is invalid or not set" twice on stderr;
        // any existing folder quiets it (no Wayland socket is found there,
        // and none is needed offscreen).
        // SAFETY: no other thread exists yet to read the environment.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
    let args = quadframe::cli::Args::parse();
    match quadframe::cli::run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is_broken_pipe() => ExitCode::SUCCESS,
        Err(e) => {
            let code = e.exit_code();
            quadframe::note!("error: {:#}", anyhow::Error::new(e));
            ExitCode::from(code)
        }
    }
}
