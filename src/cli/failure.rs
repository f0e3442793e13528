//! Why a command failed: a run's error or a sweep's, mapped to the exit
//! code in one place (2 for bad input, 1 for a failed run, 130 for a
//! signal).

use crate::error::Error;
use crate::sweep::SweepError;

/// Why the command failed.
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    /// One run (a simulation, its pictures and files) failed.
    #[error(transparent)]
    Run(#[from] Error),
    /// A sweep could not be run or merged.
    #[error(transparent)]
    Sweep(#[from] SweepError),
}

impl Failure {
    /// True when the command ended because the reader of a pipe it wrote
    /// to (`--csv - | head`) went away: what the reader wanted it has had,
    /// so the command ends quietly, as `ripgrep` does.
    pub fn is_broken_pipe(&self) -> bool {
        let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(self);
        while let Some(e) = cause {
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            {
                return true;
            }
            cause = e.source();
        }
        false
    }

    /// Process exit code: 2 for bad input, 1 for a failed run, 130 once a
    /// stop signal has arrived.
    pub fn exit_code(&self) -> u8 {
        // Whatever failed once a stop signal arrived (a FIFO's open given
        // up, a case cut short) failed because of it.
        if crate::stop::requested() {
            return crate::stop::EXIT_CODE;
        }
        match self {
            Failure::Run(e) => e.exit_code(),
            Failure::Sweep(e) => e.exit_code(),
        }
    }
}
