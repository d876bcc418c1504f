//! Pictures made of renders, for teaching and for figures: labelled comparison sheets
//! ([`sheet`]), text in a real font ([`text`]) and turntable animations ([`animation`]).

pub mod animation;
pub mod sheet;
pub mod text;

pub use animation::{orbit, AnimationFormat, AnimationWriter, Orbit};
pub use sheet::{Labels, SheetLayout, Style};
pub use text::{Align, Rect};
