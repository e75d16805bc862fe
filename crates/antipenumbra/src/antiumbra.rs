//! The antiumbra: points that see the whole light. (In progress.)
