//! Whether a process id names a running process.

/// Whether process `pid` is alive. Linux: `/proc/<pid>` exists. Where there
/// is no `/proc`, every process counts as alive (nothing is ever taken over).
pub fn pid_alive(pid: u32) -> bool {
    let proc = std::path::Path::new("/proc");
    if !proc.is_dir() {
        return true;
    }
    pid == std::process::id() || proc.join(pid.to_string()).exists()
}
