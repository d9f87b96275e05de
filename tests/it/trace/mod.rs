mod heightfield;
mod queries;
mod tiles;
