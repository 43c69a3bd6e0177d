//! The grid layer: occupancy grids, distance transforms, and grid search for guiding paths.
//!
//! Grids are row-major slices of `rows × cols` cells; a cell is addressed as `[row, col]`.

pub mod guide;
pub mod movingai;
pub mod raster;
pub mod search;

pub use guide::{
    guiding_path, narrowest_place, narrowest_way, needed_width, GuideGrid, GuideMethod, GuideOptions, GuidePath,
    GuideSearch, Narrowest,
};
pub use raster::OccupancyGrid;
pub use search::{grid_astar, grid_dijkstra, GridPath};
