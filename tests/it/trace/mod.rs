mod heightfield;
mod packets;
mod parallel;
mod queries;
mod tiles;
