//! Ctrl-C and SIGTERM: the first asks the running command to save its state and stop at the next
//! point where it can; a second (half a second or more later) ends the process at once.

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the first Ctrl-C or SIGTERM.
static STOP: AtomicBool = AtomicBool::new(false);

/// Installs the handler once per process.
pub fn watch() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        // A wrapper that signals both the process and its process group (`timeout`, some job
        // schedulers) delivers one request twice within microseconds: only a second signal at
        // least half a second after the first ends the process at once.
        let first = std::sync::OnceLock::<std::time::Instant>::new();
        let handler = move || {
            let t0 = *first.get_or_init(std::time::Instant::now);
            if STOP.swap(true, Ordering::SeqCst) && t0.elapsed().as_secs_f64() >= 0.5 {
                std::process::exit(130);
            }
        };
        if let Err(e) = ctrlc::set_handler(handler) {
            eprintln!("warning: Ctrl-C will not save the run's state: {e}");
        }
    });
}

/// True once an interrupt was received.
pub fn requested() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// A command stopped by Ctrl-C or SIGTERM after its state was saved (exit status 130).
#[derive(Debug)]
pub struct Interrupted {
    /// What was saved where, and how to continue.
    pub message: String,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Interrupted {}
