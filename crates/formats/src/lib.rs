//! quadframe's formats layer: scenario files ([`scenario`]) and recorded
//! trajectories ([`replay`]), read into the physics layer's specs; a
//! recording ([`recording`]), which a scenario holds and a replay reads.

pub mod recording;
pub mod replay;
pub mod scenario;

use quadframe_base::stop;
use quadframe_sim as sim;
