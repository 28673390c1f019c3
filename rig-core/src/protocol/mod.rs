//! The wire protocol: the DBC file loaded at start, and encode/decode of every message it defines.
