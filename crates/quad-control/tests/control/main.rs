//! Behaviour of the shared parts of every flight controller: the rotor
//! allocation inverts eq. (8) and keeps its priorities within the limits.

mod allocation;
