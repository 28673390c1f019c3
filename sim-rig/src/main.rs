//! `sim-rig`: the emulated suspension bench, offline or on a CAN bus.

fn main() {
    eprintln!("sim-rig: no subcommand is implemented yet");
    std::process::exit(2);
}
