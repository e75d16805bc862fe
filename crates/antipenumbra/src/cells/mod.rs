//! Cell/portal models and potentially visible sets. (In progress.)
