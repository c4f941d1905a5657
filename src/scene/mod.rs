//! Scenes for the rendering experiment of §8: the Cornell box, ray casting,
//! ambient occlusion estimated with sphere and hemisphere samplers, the
//! jittered reference, the MSE convergence of Fig. 6(f), and PNG output.

pub mod ao;
pub mod cornell;
pub mod mse;
pub mod png;
pub mod raycast;
pub mod reference;
pub mod render;
pub mod vec3;

pub use cornell::{Camera, cornell_scene, from_text};
pub use mse::{MseRow, cornell_mse, image_mse};
pub use reference::reference;
pub use render::{AoImage, AoMode, CornellRecipe, render_cornell};
