//! The view from a point beyond the last hole (paper, figure 18). (In progress.)
