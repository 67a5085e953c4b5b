//! Long batch work with the GIL released that still honours Ctrl-C: the work runs on a scoped
//! thread while the calling thread (Python's main thread, where signal handlers run) looks for
//! signals every [`SIGNAL_POLL`] of wall time and, when a handler raises, sets the work's stop
//! flag.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::Duration;

/// How often the calling thread looks for signals while the work runs.
pub const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// `work(stop)` with the GIL released, and the exception a signal handler raised while it ran
/// (`KeyboardInterrupt` for Ctrl-C), if one did: `stop` was set then, and the work is expected
/// to give up soon and leave its state as it found it.
pub fn run_interruptibly<R: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> R + Send,
) -> (R, Option<PyErr>) {
    let stop = AtomicBool::new(false);
    let mut raised = None;
    let result = py.detach(|| {
        std::thread::scope(|s| {
            let (done, finished) = channel();
            let stop = &stop;
            let worker = s.spawn(move || {
                let r = work(stop);
                let _ = done.send(());
                r
            });
            loop {
                match finished.recv_timeout(SIGNAL_POLL) {
                    Ok(()) | Err(RecvTimeoutError::Disconnected) => break,
                    Err(RecvTimeoutError::Timeout) if raised.is_none() => {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            raised = Some(e);
                            stop.store(true, Ordering::Relaxed);
                        }
                    }
                    Err(RecvTimeoutError::Timeout) => {}
                }
            }
            worker
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        })
    });
    (result, raised)
}
