//! Guidance: take-off, hover, waypoints, trajectories, landing.
