//! Run recordings in MCAP: one file per run, written crash-safe, read back for metrics and export.
