//! `touchline`: the basestation GUI, or a headless agent, simulator, station
//! or match (see `touchline --help`).

fn main() -> std::process::ExitCode {
    touchline_app::started();
    touchline_app::keep_freed_memory();
    touchline_app::cli::main()
}
