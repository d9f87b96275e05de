mod drape;
mod sampling;
mod uv;
