//! Sensor noise.
