mod load;
mod material;
mod mixture;
mod texture;
