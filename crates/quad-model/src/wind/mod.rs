//! Wind: constant wind, discrete 1 - cos gusts and Dryden turbulence.
