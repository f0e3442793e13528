//! The Crazyflie's stabilizer loop.
