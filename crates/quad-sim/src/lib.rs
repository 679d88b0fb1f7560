//! Closed-loop simulation of a quadrotor: the quad-model plant flown by the
//! quad-smc controller.
