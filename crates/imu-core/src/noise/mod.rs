//! Noise characterisation of a still recording: Allan deviation, with the white-noise, bias-instability and
//! random-walk terms read off its slopes (the noise the simulation of thesis ch. 6 and the filters assume).

pub mod allan;
