//! Closed-loop tests: the quad-model plant flown by the quad-smc controller.
