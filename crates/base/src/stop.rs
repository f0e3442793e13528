//! The stop request (Ctrl-C, SIGTERM, SIGHUP) as one flag every layer may
//! look at, so that a stopped run finishes what it has written instead of
//! dying mid-file; the handler that sets it ([`install`]); the exit code of
//! a stopped run; and the opening of paths that can block forever (a FIFO
//! with no writer, or no reader) in a way that flag can abandon.
//!
//! `open(2)` on a FIFO waits for the other end, and no signal handler that
//! only sets a flag can end that wait. So a path that is not a regular file
//! is opened, and read, on a thread of its own while the caller waits for
//! it a tenth of a second at a time, looking at the flag in between; when a
//! stop is asked for, the caller gets [`stopped`] and the thread is left
//! blocked (it ends with the process, which is about to end).

use std::fs::{File, OpenOptions};
use std::io::{self, Read};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, sync_channel};
use std::time::Duration;

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// How long a caller waits on a blocked open or read between looks at the
/// flag: well inside the second the README promises.
const LOOK_EVERY: Duration = Duration::from_millis(100);

/// Bytes per chunk a reading thread hands over, and chunks in flight: at
/// most 256 KiB held however large the input.
const CHUNK: usize = 64 << 10;
const CHUNKS_IN_FLIGHT: usize = 4;

/// Exit code of a run stopped by a signal (128 + SIGINT).
pub const EXIT_CODE: u8 = 130;

/// Route the stop signals to the flag. Safe to call more than once: only
/// the first call installs the handler.
pub fn install() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        // Where a handler cannot be installed the signals keep their
        // default action (the process ends), which is no worse than before.
        let _ = ctrlc::set_handler(|| REQUESTED.store(true, Ordering::SeqCst));
    });
}

/// The flag itself (set by the handler [`install`] routes the signals
/// to), for loops that poll it where a function call per look would cost
/// (the simulation's steps).
pub fn flag() -> &'static AtomicBool {
    &REQUESTED
}

/// True once a stop signal has arrived.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// The error of an open or read abandoned for a stop signal, naming `path`.
/// Not of kind `Interrupted`, which `read_to_end` and friends retry.
pub fn stopped(path: &Path) -> io::Error {
    io::Error::other(format!(
        "stopped by a signal while waiting for the other end of {} (a FIFO nothing had opened)",
        path.display()
    ))
}

/// Does opening `path` risk blocking: it exists and is neither a regular
/// file nor a folder (a FIFO, a socket, a device)?
fn may_block(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| {
        let kind = m.file_type();
        !kind.is_file() && !kind.is_dir()
    })
}

/// Wait for `receiver`'s one answer, giving up with [`stopped`] once a
/// stop is asked for.
fn wait<T>(receiver: &Receiver<io::Result<T>>, path: &Path) -> io::Result<Option<T>> {
    loop {
        if requested() {
            return Err(stopped(path));
        }
        match receiver.recv_timeout(LOOK_EVERY) {
            Ok(answer) => return answer.map(Some),
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return Ok(None),
        }
    }
}

/// Open `path` with `options`, abandoned for a stop signal where it blocks
/// (see the module's opening comment). A regular file is opened at once.
pub fn open(path: &Path, options: &OpenOptions) -> io::Result<File> {
    if !may_block(path) {
        return options.open(path);
    }
    let (sender, receiver) = sync_channel(1);
    let (owned, options) = (path.to_path_buf(), options.clone());
    std::thread::Builder::new()
        .name("open".to_string())
        .spawn(move || {
            let _ = sender.send(options.open(owned));
        })?;
    wait(&receiver, path)?.ok_or_else(|| io::Error::other("the opening thread ended"))
}

/// An input opened by [`open_input`]: a regular file read directly, or
/// anything else read on a thread the caller can abandon.
pub enum Input {
    /// A regular file (never blocks).
    File(File),
    /// A FIFO or device, read on its own thread.
    Pumped(Pump),
}

/// The caller's end of a reading thread.
pub struct Pump {
    path: PathBuf,
    chunks: Receiver<io::Result<Vec<u8>>>,
    chunk: Vec<u8>,
    at: usize,
    done: bool,
}

/// Open `path` for reading; its reads, and its open, end with [`stopped`]
/// once a stop is asked for, where they would block.
pub fn open_input(path: &Path) -> io::Result<Input> {
    if !may_block(path) {
        return File::open(path).map(Input::File);
    }
    let (sender, chunks) = sync_channel(CHUNKS_IN_FLIGHT);
    let owned = path.to_path_buf();
    std::thread::Builder::new()
        .name("read".to_string())
        .spawn(move || pump(&owned, &sender))?;
    Ok(Input::Pumped(Pump {
        path: path.to_path_buf(),
        chunks,
        chunk: Vec::new(),
        at: 0,
        done: false,
    }))
}

/// The reading thread: open, then hand over chunks until the end (an empty
/// chunk) or an error.
fn pump(path: &Path, sender: &SyncSender<io::Result<Vec<u8>>>) {
    let mut file = match File::open(path) {
        Ok(file) => file,
        Err(e) => {
            let _ = sender.send(Err(e));
            return;
        }
    };
    loop {
        let mut chunk = vec![0; CHUNK];
        match file.read(&mut chunk) {
            Ok(n) => {
                chunk.truncate(n);
                if sender.send(Ok(chunk)).is_err() || n == 0 {
                    return;
                }
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => {
                let _ = sender.send(Err(e));
                return;
            }
        }
    }
}

impl Read for Input {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        match self {
            Input::File(file) => file.read(buf),
            Input::Pumped(pump) => pump.read(buf),
        }
    }
}

impl Read for Pump {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        while self.at == self.chunk.len() {
            if self.done {
                return Ok(0);
            }
            match wait(&self.chunks, &self.path)? {
                Some(chunk) if !chunk.is_empty() => (self.chunk, self.at) = (chunk, 0),
                _ => self.done = true,
            }
        }
        let n = buf.len().min(self.chunk.len() - self.at);
        buf[..n].copy_from_slice(&self.chunk[self.at..self.at + n]);
        self.at += n;
        Ok(n)
    }
}

impl Input {
    /// The file's size where it is a regular file (a FIFO's is unknown).
    pub fn regular_size(&self) -> io::Result<Option<u64>> {
        match self {
            Input::File(file) => file.metadata().map(|m| Some(m.len())),
            Input::Pumped(_) => Ok(None),
        }
    }
}
