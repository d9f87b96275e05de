mod heightfield;
mod packets;
mod queries;
mod tiles;
