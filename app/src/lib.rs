//! The Touchline application: the CLI, the eframe basestation, and the
//! real-time loops of the headless station, agent and simulator.
//!
//! - [`cli`]: the command line, one file per subcommand.
//! - [`gui`]: the eframe basestation and its panels and tools.
//! - [`station`]: the station on the team network, its view, log and load test.
//! - [`remote`]: team control and the headless cursor.
//! - [`referee`]: the MSL RefBox and SPL GameController, both sides.
//! - [`runtime`]: the agent, simulator, monitor and embedded-match loops.
//! - [`log`]: the log player.
//! - [`setup`], [`tools`], [`fuzzing`]: the configuration, the tools' shared
//!   assets, and the fuzz entry points.

pub mod cli;
pub mod fuzzing;
pub mod gui;
pub mod log;
pub mod referee;
pub mod remote;
pub mod runtime;
pub mod setup;
pub mod station;
pub mod tools;

/// When the process started, as near as the application can tell: the
/// start-up figures (the window's first frame) count from here.
pub fn started() -> std::time::Instant {
    static STARTED: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    *STARTED.get_or_init(std::time::Instant::now)
}

/// Keeps large freed blocks in the heap rather than handing them back to
/// the kernel (glibc's default past 128 KiB, adjusted upwards as it goes):
/// the window's tessellated meshes are megabytes, made and freed every
/// frame, and each fresh mapping costs page faults and zeroed pages on the
/// next (measured: the "Match" layout's frame CPU p99 5.0 ms with glibc's
/// defaults, 3.4 ms with these). Called once at start.
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        /// Blocks up to this size come from the heap, never a mapping of
        /// their own: glibc's largest on 64-bit (32 MiB).
        const MMAP_THRESHOLD: libc::c_int = 32 << 20;
        /// Free memory at the top of the heap kept for reuse before it is trimmed.
        const TRIM_THRESHOLD: libc::c_int = 512 << 20;
        // SAFETY: mallopt only sets allocator parameters; it is called
        // before the threads that allocate start. A refusal (0) leaves
        // glibc's defaults, which only cost time.
        unsafe {
            libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD);
            libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD);
        }
    }
}
