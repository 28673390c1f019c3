//! The CAN bus as rigd and sim-rig see it: frames, and (later) the bus interface with its
//! SocketCAN and in-process virtual implementations.

mod frame;

pub use frame::{CanFrame, FrameError, frame_bits_worst_case};
