mod handworked;
mod random;
mod real;
mod select_cli;
