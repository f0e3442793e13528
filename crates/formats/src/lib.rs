//! quadframe's formats layer: scenario files ([`scenario`]) and recorded
//! trajectories ([`replay`]), read into the physics layer's specs.

pub mod replay;
pub mod scenario;

use quadframe_base::stop;
use quadframe_sim as sim;
