fn main() -> std::process::ExitCode {
    quiet_mesa_runtime_dir();
    clean_up_on_interrupt();
    atelier::cli::main()
}

/// On SIGINT or SIGTERM, removes the temporary files of writes in progress, then exits as the
/// signal would have (130 or 143): an interrupted render leaves the previous image as it was
/// and no `.NAME.tmp-PID` beside it. The handler is a thread woken by the signal, so it may
/// take the lock of the registry of temporary files.
fn clean_up_on_interrupt() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
            // Without the handler an interrupt still stops the process, as before.
            return;
        };
        std::thread::spawn(move || {
            if let Some(signal) = signals.forever().next() {
                atelier::files::remove_temporary_files();
                std::process::exit(128 + signal);
            }
        });
    }
}

/// Mesa's Vulkan drivers (lavapipe among them) print "XDG_RUNTIME_DIR is invalid or not set"
/// at every start where it is unset (containers, CI), which reads like an Atelier error. A
/// private runtime folder silences it.
fn quiet_mesa_runtime_dir() {
    #[cfg(unix)]
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        use std::os::unix::fs::PermissionsExt;
        let user = std::env::var("USER").unwrap_or_else(|_| "user".to_string());
        let dir = std::env::temp_dir().join(format!("atelier-runtime-{user}"));
        if std::fs::create_dir_all(&dir).is_ok()
            && std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).is_ok()
        {
            // SAFETY: called first thing in `main`, before any other thread exists.
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        }
    }
}
